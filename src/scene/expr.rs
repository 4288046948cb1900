//! Formulas in scene files: a small arithmetic language for beds and initial masses.
//!
//! Grammar (usual precedence, `^` right-associative; comparisons give 1 or 0):
//!
//! ```text
//! expr  := sum (("<" | "<=" | ">" | ">=" | "==" | "!=") sum)?
//! sum   := prod (("+" | "-") prod)*
//! prod  := unary (("*" | "/") unary)*
//! unary := "-" unary | power
//! power := atom ("^" unary)?
//! atom  := number | name | name "(" expr ("," expr)* ")" | "(" expr ")"
//! ```
//!
//! Functions: `sin cos tan asin acos atan atan2 sqrt abs exp ln min max pow rad deg
//! floor ceil if(cond, a, b) clamp(v, lo, hi)`. Constants: `pi`, `e`. Trigonometric
//! functions take radians; `rad(45)` converts degrees.

/// A compiled formula.
#[derive(Clone, Debug)]
pub struct Expr {
    root: Node,
    source: String,
}

#[derive(Clone, Debug)]
enum Node {
    Num(f64),
    Var(usize),
    Neg(Box<Node>),
    Bin(Op, Box<Node>, Box<Node>),
    Call(Func, Vec<Node>),
}

#[derive(Clone, Copy, Debug)]
enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

#[derive(Clone, Copy, Debug)]
enum Func {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Atan2,
    Sqrt,
    Abs,
    Exp,
    Ln,
    Min,
    Max,
    Pow,
    Rad,
    Deg,
    Floor,
    Ceil,
    If,
    Clamp,
}

impl Func {
    fn lookup(name: &str) -> Option<(Func, usize)> {
        Some(match name {
            "sin" => (Func::Sin, 1),
            "cos" => (Func::Cos, 1),
            "tan" => (Func::Tan, 1),
            "asin" => (Func::Asin, 1),
            "acos" => (Func::Acos, 1),
            "atan" => (Func::Atan, 1),
            "atan2" => (Func::Atan2, 2),
            "sqrt" => (Func::Sqrt, 1),
            "abs" => (Func::Abs, 1),
            "exp" => (Func::Exp, 1),
            "ln" => (Func::Ln, 1),
            "min" => (Func::Min, 0),
            "max" => (Func::Max, 0),
            "pow" => (Func::Pow, 2),
            "rad" => (Func::Rad, 1),
            "deg" => (Func::Deg, 1),
            "floor" => (Func::Floor, 1),
            "ceil" => (Func::Ceil, 1),
            "if" => (Func::If, 3),
            "clamp" => (Func::Clamp, 3),
            _ => return None,
        })
    }
}

/// A formula that does not parse: `column` counts characters from 1.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("column {column} of the formula: {message}")]
pub struct ExprError {
    pub column: usize,
    pub message: String,
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Sym(&'static str),
    End,
}

struct Parser<'a> {
    toks: Vec<(Tok, usize)>,
    pos: usize,
    vars: &'a [&'a str],
    /// Nesting of `-`, `^` and parentheses so far (bounded by [`MAX_DEPTH`]).
    depth: usize,
}

/// The deepest nesting of parentheses, signs and powers a formula may have (deeper ones
/// would overflow the stack of the recursive parser).
pub const MAX_DEPTH: usize = 200;

/// The most tokens a formula may have (its tree is evaluated recursively).
pub const MAX_TOKENS: usize = 10_000;

fn tokenize(src: &str) -> Result<Vec<(Tok, usize)>, ExprError> {
    let chars: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let col = i + 1;
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut k = i + 1;
                if k < chars.len() && (chars[k] == '+' || chars[k] == '-') {
                    k += 1;
                }
                if k < chars.len() && chars[k].is_ascii_digit() {
                    i = k;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let text: String = chars[start..i].iter().collect();
            let v = text.parse::<f64>().map_err(|_| ExprError {
                column: col,
                message: format!("'{text}' is not a number"),
            })?;
            out.push((Tok::Num(v), col));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push((Tok::Name(chars[start..i].iter().collect()), col));
        } else {
            let two: String = chars[i..(i + 2).min(chars.len())].iter().collect();
            let sym = match two.as_str() {
                "<=" => Some("<="),
                ">=" => Some(">="),
                "==" => Some("=="),
                "!=" => Some("!="),
                _ => None,
            };
            if let Some(s) = sym {
                out.push((Tok::Sym(s), col));
                i += 2;
                continue;
            }
            let s = match c {
                '+' => "+",
                '-' => "-",
                '*' => "*",
                '/' => "/",
                '^' => "^",
                '(' => "(",
                ')' => ")",
                ',' => ",",
                '<' => "<",
                '>' => ">",
                _ => {
                    return Err(ExprError {
                        column: col,
                        message: format!("unexpected character '{c}'"),
                    });
                }
            };
            out.push((Tok::Sym(s), col));
            i += 1;
        }
    }
    out.push((Tok::End, chars.len() + 1));
    Ok(out)
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(v) => format!("number {v}"),
        Tok::Name(n) => format!("'{n}'"),
        Tok::Sym(s) => format!("'{s}'"),
        Tok::End => "the end of the formula".into(),
    }
}

impl Parser<'_> {
    fn peek(&self) -> &Tok {
        &self.toks[self.pos].0
    }
    fn col(&self) -> usize {
        self.toks[self.pos].1
    }
    fn eat(&mut self, s: &str) -> bool {
        if matches!(self.peek(), Tok::Sym(t) if *t == s) {
            self.pos += 1;
            true
        } else {
            false
        }
    }
    fn expect(&mut self, s: &str) -> Result<(), ExprError> {
        if self.eat(s) {
            Ok(())
        } else {
            Err(self.error(&format!("'{s}'")))
        }
    }
    fn error(&self, expected: &str) -> ExprError {
        ExprError {
            column: self.col(),
            message: format!("expected {expected}, found {}", describe(self.peek())),
        }
    }

    fn expr(&mut self) -> Result<Node, ExprError> {
        let lhs = self.sum()?;
        let op = match self.peek() {
            Tok::Sym("<") => Op::Lt,
            Tok::Sym("<=") => Op::Le,
            Tok::Sym(">") => Op::Gt,
            Tok::Sym(">=") => Op::Ge,
            Tok::Sym("==") => Op::Eq,
            Tok::Sym("!=") => Op::Ne,
            _ => return Ok(lhs),
        };
        self.pos += 1;
        let rhs = self.sum()?;
        Ok(Node::Bin(op, Box::new(lhs), Box::new(rhs)))
    }
    fn sum(&mut self) -> Result<Node, ExprError> {
        self.chain([("+", Op::Add), ("-", Op::Sub)], Self::prod)
    }
    fn prod(&mut self) -> Result<Node, ExprError> {
        self.chain([("*", Op::Mul), ("/", Op::Div)], Self::unary)
    }
    /// `next (op next)*`, left-associative, for the two operators `ops` of one precedence.
    fn chain(
        &mut self,
        ops: [(&str, Op); 2],
        next: fn(&mut Self) -> Result<Node, ExprError>,
    ) -> Result<Node, ExprError> {
        let mut lhs = next(self)?;
        while let Some(op) = ops.iter().find(|(s, _)| self.eat(s)).map(|&(_, op)| op) {
            lhs = Node::Bin(op, Box::new(lhs), Box::new(next(self)?));
        }
        Ok(lhs)
    }
    fn unary(&mut self) -> Result<Node, ExprError> {
        if self.depth >= MAX_DEPTH {
            return Err(ExprError {
                column: self.col(),
                message: format!(
                    "the formula nests parentheses, signs or powers deeper than {MAX_DEPTH} levels"
                ),
            });
        }
        self.depth += 1;
        let node = self.unary_inner();
        self.depth -= 1;
        node
    }
    fn unary_inner(&mut self) -> Result<Node, ExprError> {
        if self.eat("-") {
            return Ok(Node::Neg(Box::new(self.unary()?)));
        }
        let base = self.atom()?;
        if self.eat("^") {
            return Ok(Node::Bin(Op::Pow, Box::new(base), Box::new(self.unary()?)));
        }
        Ok(base)
    }
    fn atom(&mut self) -> Result<Node, ExprError> {
        let col = self.col();
        match self.peek().clone() {
            Tok::Num(v) => {
                self.pos += 1;
                Ok(Node::Num(v))
            }
            Tok::Sym("(") => {
                self.pos += 1;
                let e = self.expr()?;
                self.expect(")")?;
                Ok(e)
            }
            Tok::Name(name) => {
                self.pos += 1;
                if self.eat("(") {
                    let Some((func, arity)) = Func::lookup(&name) else {
                        return Err(ExprError {
                            column: col,
                            message: format!("unknown function '{name}'"),
                        });
                    };
                    let mut args = vec![self.expr()?];
                    while self.eat(",") {
                        args.push(self.expr()?);
                    }
                    self.expect(")")?;
                    let ok = if arity == 0 {
                        !args.is_empty()
                    } else {
                        args.len() == arity
                    };
                    if !ok {
                        return Err(ExprError {
                            column: col,
                            message: format!(
                                "'{name}' takes {arity} arguments, got {}",
                                args.len()
                            ),
                        });
                    }
                    return Ok(Node::Call(func, args));
                }
                if let Some(k) = self.vars.iter().position(|v| *v == name) {
                    return Ok(Node::Var(k));
                }
                match name.as_str() {
                    "pi" => Ok(Node::Num(std::f64::consts::PI)),
                    "e" => Ok(Node::Num(std::f64::consts::E)),
                    _ => Err(ExprError {
                        column: col,
                        message: format!(
                            "unknown name '{name}' (variables here: {})",
                            self.vars.join(", ")
                        ),
                    }),
                }
            }
            _ => Err(self.error("a number, a variable, a function or '('")),
        }
    }
}

impl Expr {
    /// Compiles `source` with the variables `vars` (in the order `eval` takes them).
    pub fn parse(source: &str, vars: &[&str]) -> Result<Expr, ExprError> {
        let toks = tokenize(source)?;
        if toks.len() > MAX_TOKENS {
            return Err(ExprError {
                column: toks[MAX_TOKENS].1,
                message: format!("expected a formula of at most {MAX_TOKENS} tokens"),
            });
        }
        let mut p = Parser {
            toks,
            pos: 0,
            vars,
            depth: 0,
        };
        let root = p.expr()?;
        if *p.peek() != Tok::End {
            return Err(p.error("an operator or the end of the formula"));
        }
        Ok(Expr {
            root,
            source: source.to_string(),
        })
    }

    /// The text the formula was compiled from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Evaluates the formula with `vals` for the variables.
    pub fn eval(&self, vals: &[f64]) -> f64 {
        eval(&self.root, vals)
    }
}

fn eval(n: &Node, v: &[f64]) -> f64 {
    match n {
        Node::Num(x) => *x,
        Node::Var(k) => v[*k],
        Node::Neg(a) => -eval(a, v),
        Node::Bin(op, a, b) => {
            let (a, b) = (eval(a, v), eval(b, v));
            let t = |c: bool| if c { 1.0 } else { 0.0 };
            match op {
                Op::Add => a + b,
                Op::Sub => a - b,
                Op::Mul => a * b,
                Op::Div => a / b,
                Op::Pow => a.powf(b),
                Op::Lt => t(a < b),
                Op::Le => t(a <= b),
                Op::Gt => t(a > b),
                Op::Ge => t(a >= b),
                Op::Eq => t(a == b),
                Op::Ne => t(a != b),
            }
        }
        Node::Call(f, args) => {
            let a = |k: usize| eval(&args[k], v);
            match f {
                Func::Sin => a(0).sin(),
                Func::Cos => a(0).cos(),
                Func::Tan => a(0).tan(),
                Func::Asin => a(0).asin(),
                Func::Acos => a(0).acos(),
                Func::Atan => a(0).atan(),
                Func::Atan2 => a(0).atan2(a(1)),
                Func::Sqrt => a(0).sqrt(),
                Func::Abs => a(0).abs(),
                Func::Exp => a(0).exp(),
                Func::Ln => a(0).ln(),
                Func::Min => args
                    .iter()
                    .map(|x| eval(x, v))
                    .fold(f64::INFINITY, f64::min),
                Func::Max => args
                    .iter()
                    .map(|x| eval(x, v))
                    .fold(f64::NEG_INFINITY, f64::max),
                Func::Pow => a(0).powf(a(1)),
                Func::Rad => a(0).to_radians(),
                Func::Deg => a(0).to_degrees(),
                Func::Floor => a(0).floor(),
                Func::Ceil => a(0).ceil(),
                Func::If => {
                    if a(0) != 0.0 {
                        a(1)
                    } else {
                        a(2)
                    }
                }
                Func::Clamp => a(0).clamp(a(1), a(2)),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluates_the_papers_formulas() {
        let e = Expr::parse("max(-5*(X-59)*(X-61), 0)", &["X", "Y"]).unwrap();
        assert_eq!(e.eval(&[60.0, 0.0]), 5.0);
        assert_eq!(e.eval(&[62.0, 0.0]), 0.0);
        let e = Expr::parse("max(min(6.5 + 3*(x - 6.5), 8.0), max(x, 0))", &["x"]).unwrap();
        assert_eq!(e.eval(&[7.5]), 8.0);
        let e = Expr::parse("tan(rad(45))*x + 2^3^0 - -1", &["x"]).unwrap();
        assert!((e.eval(&[2.0]) - 5.0).abs() < 1e-12); // 2 + 2^(3^0) + 1
        let e = Expr::parse("if(x >= 1, 10, 20) + clamp(x, 0, 0.5)", &["x"]).unwrap();
        assert_eq!(e.eval(&[1.0]), 10.5);
        assert_eq!(e.eval(&[0.2]), 20.2);
    }

    #[test]
    fn errors_name_the_column() {
        let err = Expr::parse("max(x, ", &["x"]).unwrap_err();
        assert_eq!(err.column, 8);
        assert!(err.message.contains("expected"), "{err}");
        let err = Expr::parse("2 * z", &["x", "y"]).unwrap_err();
        assert_eq!(err.column, 5);
        assert!(err.message.contains("unknown name 'z'"), "{err}");
        let err = Expr::parse("foo(1)", &["x"]).unwrap_err();
        assert!(err.message.contains("unknown function"), "{err}");
        let err = Expr::parse("1 $ 2", &[]).unwrap_err();
        assert_eq!(err.column, 3);
    }
}
