// One stage of the RPθ scheme on the GPU (src/gpu/rp.rs): the discrete equations of
// `solver::rp` operation for operation, in f32, laid out one thread per face and one per
// cell instead of the CPU's rows:
//
//   x_faces  thread (f, j), f in 0..=nx: the X face between columns f − 1 and f of row j
//   y_faces  thread (i, fj), fj in 0..=ny: the Y face between rows fj − 1 and fj, column i
//   cells    thread (i, j): residual from the four faces, the update, friction, J and C
//   heun     thread (i, j): Heun's average with the rest rule (`solver::heun`)
//
// Both kinds of face are one function, `face`, as on the CPU (`sweep::FaceRow`): it reads
// its stencil (LL, L, R, RR along its normal, and the rows or columns beside it for the
// tangential differences) by steps along its normal and across (`at`) through `cell`, which maps any index through the
// boundaries as the CPU's padded rows do (`grid::map`, `sweep::pad_row`, the wall ghosts
// `rp::sweep::wall_ghosts` and `Kernel::continue_y_wall`). A face writes what it gives its
// two cells (`rp::sweep::FaceOut`) and, for the centred rest criterion, whether it is held
// and its rest terms (`solver::hold::rest_terms`); the hold test is `solver::hold`'s.

struct Params {
    nx: u32,
    ny: u32,
    two_d: u32,
    second: u32,
    // 0 open, 1 wall, 2 periodic (`grid::Boundary`).
    bc_xlo: u32,
    bc_xhi: u32,
    bc_ylo: u32,
    bc_yhi: u32,
    centred: u32,
    wet_side: u32,
    coulomb: u32,
    // Table 1 as flags (`correction::Rule`): 1 always J, 2 conditional, 4 needs slow flow,
    // 8 needs the pathological slope, 16 star (|J_B̃| otherwise), 32 J₊ instead of |J|.
    rule: u32,
    gn: f32,
    g: f32,
    sin: f32,
    tan: f32,
    inv_dxh: f32,
    inv_dy: f32,
    inv_2dxh: f32,
    inv_2dx: f32,
    inv_2dy: f32,
    inv_dx: f32,
    tan_dxh: f32,
    dt: f32,
    speed_max: f32,
    mu_c: f32,
    h_dry: f32,
    round_off: f32,
    neg_round_off: f32,
    beta: f32,
    l: f32,
    gamma: f32,
    tan_d1: f32,
    tan_d2: f32,
    tan_d3: f32,
    _pad: f32,
}

@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> bed: array<f32>;
@group(0) @binding(2) var<storage, read> h_in: array<f32>;
@group(0) @binding(3) var<storage, read> qx_in: array<f32>;
@group(0) @binding(4) var<storage, read> qy_in: array<f32>;
// Per face: mass, to_low, to_high, tang, held (0/1), rest_low, rest_high, unused.
@group(0) @binding(5) var<storage, read_write> xf: array<f32>;
@group(0) @binding(6) var<storage, read_write> yf: array<f32>;
@group(0) @binding(7) var<storage, read_write> h_out: array<f32>;
@group(0) @binding(8) var<storage, read_write> qx_out: array<f32>;
@group(0) @binding(9) var<storage, read_write> qy_out: array<f32>;
@group(0) @binding(10) var<storage, read_write> j_out: array<f32>;
@group(0) @binding(11) var<storage, read_write> c_out: array<f32>;
@group(0) @binding(12) var<storage, read_write> moving: array<u32>;
@group(0) @binding(13) var<storage, read_write> flags: array<atomic<u32>>;

const OPEN: u32 = 0u;
const WALL: u32 = 1u;

// `grid::map`: index i of n cells through the sides lo, hi: (index, mirrored).
fn map_index(n: i32, lo: u32, hi: u32, i: i32) -> vec2<i32> {
    if (i >= 0 && i < n) {
        return vec2<i32>(i, 0);
    }
    let low = i < 0;
    var side = hi;
    if (low) {
        side = lo;
    }
    if (side == OPEN) {
        if (low) {
            return vec2<i32>(0, 0);
        }
        return vec2<i32>(n - 1, 0);
    }
    if (side == WALL) {
        var m = 2 * n - 1 - i;
        if (low) {
            m = -1 - i;
        }
        return vec2<i32>(clamp(m, 0, n - 1), 1);
    }
    // Periodic: rem_euclid.
    return vec2<i32>(((i % n) + n) % n, 0);
}

fn bed_at(i: i32, j: i32) -> f32 {
    return bed[u32(j) * p.nx + u32(i)];
}

// B̃ at column i (−2..nx + 1) of the in-domain row jj, with the X wall ghosts
// (`rp::sweep::wall_ghosts`): beyond a wall whose potential rises the bed continues
// linearly, elsewhere the potential is mirrored.
fn bed_row(i: i32, jj: i32) -> f32 {
    let nx = i32(p.nx);
    let drop = p.tan_dxh;
    if (i < 0 && p.bc_xlo == WALL) {
        let e = bed_at(0, jj);
        let db = bed_at(min(1, nx - 1), jj) - e;
        let m = f32(-i);
        if (db + drop < 0.0) {
            return e - m * db;
        }
        return bed_at(-i - 1, jj) + (2.0 * m - 1.0) * drop;
    }
    if (i >= nx && p.bc_xhi == WALL) {
        let e = bed_at(nx - 1, jj);
        let db = e - bed_at(max(nx - 2, 0), jj);
        let m = f32(i - nx + 1);
        if (db + drop > 0.0) {
            return e + m * db;
        }
        return bed_at(nx - (i - nx + 1), jj) - (2.0 * m - 1.0) * drop;
    }
    let ii = map_index(nx, p.bc_xlo, p.bc_xhi, i);
    return bed_at(ii.x, jj);
}

// Whether the potential rises beyond the low (side 0) or high (side 1) X wall of row jj.
fn rises_x(side: u32, jj: i32) -> bool {
    let nx = i32(p.nx);
    if (side == 0u) {
        return bed_at(min(1, nx - 1), jj) - bed_at(0, jj) + p.tan_dxh < 0.0;
    }
    return bed_at(nx - 1, jj) - bed_at(max(nx - 2, 0), jj) + p.tan_dxh > 0.0;
}

struct Cell {
    h: f32,
    b: f32,
    z: f32,
    qx: f32,
    qy: f32,
    u: f32,
    v: f32,
    rest: bool,
}

// Cell (i, r), any indices, mapped through the boundaries as a padded row of the CPU sweep.
fn cell(i: i32, r: i32) -> Cell {
    let nx = i32(p.nx);
    let ny = i32(p.ny);
    var jj = vec2<i32>(0, 0);
    if (p.two_d != 0u) {
        jj = map_index(ny, p.bc_ylo, p.bc_yhi, r);
    }
    let ii = map_index(nx, p.bc_xlo, p.bc_xhi, i);
    let k = u32(jj.x) * p.nx + u32(ii.x);
    var c: Cell;
    c.h = h_in[k];
    c.qx = qx_in[k];
    if (ii.y != 0) {
        c.qx = -c.qx;
    }
    c.qy = 0.0;
    if (p.two_d != 0u) {
        c.qy = qy_in[k];
        if (jj.y != 0) {
            c.qy = -c.qy;
        }
    }
    c.b = bed_row(i, jj.x);
    // `Kernel::continue_y_wall`: beyond a Y wall where B̃ rises, the bed continues it.
    if (p.two_d != 0u && i >= 0 && i < nx) {
        var edge = -1;
        var inner = 0;
        var m = 0;
        if (r < 0 && p.bc_ylo == WALL) {
            edge = 0;
            inner = min(1, ny - 1);
            m = -r;
        } else if (r >= ny && p.bc_yhi == WALL) {
            edge = ny - 1;
            inner = max(ny - 2, 0);
            m = r - ny + 1;
        }
        if (edge >= 0) {
            let db = bed_at(i, edge) - bed_at(i, inner);
            if (db > 0.0) {
                c.b = bed_at(i, edge) + f32(m) * db;
            }
        }
    }
    c.z = c.h + c.b;
    let inv = 1.0 / c.h;
    let wet = c.h > p.h_dry;
    c.u = select(0.0, c.qx * inv, wet);
    c.v = select(0.0, c.qy * inv, wet);
    c.rest = c.qx == 0.0 && c.qy == 0.0;
    return c;
}

fn minmod(a: f32, b: f32) -> f32 {
    if (a * b <= 0.0) {
        return 0.0;
    }
    if (abs(a) < abs(b)) {
        return a;
    }
    return b;
}

fn norm2(a: f32, b: f32) -> f32 {
    return sqrt(a * a + b * b);
}

// One side of a face: its state (`flux::Side`) and half its in-cell source.
struct Side {
    h: f32,
    z: f32,
    un: f32,
    ut: f32,
    half_source: f32,
}

// The normal and tangential velocity of a cell for a face along X (`along_x`) or Y.
fn normal_of(c: Cell, along_x: bool) -> vec2<f32> {
    if (along_x) {
        return vec2<f32>(c.u, c.v);
    }
    return vec2<f32>(c.v, c.u);
}

fn first_order(c: Cell, along_x: bool) -> Side {
    let n = normal_of(c, along_x);
    return Side(c.h, c.b, n.x, n.y, 0.0);
}

// `rp::sweep::reconstruct`: cell c between m and q, on its high face (`high`) or low face.
fn reconstruct(m: Cell, c: Cell, q: Cell, high: bool, along_x: bool, inv_d: f32, drop: f32) -> Side {
    let nm = normal_of(m, along_x);
    let nc = normal_of(c, along_x);
    let nq = normal_of(q, along_x);
    let sh = minmod(c.h - m.h, q.h - c.h);
    let sz = minmod(c.z - m.z + drop, q.z - c.z + drop);
    let sun = minmod(nc.x - nm.x, nq.x - nc.x);
    let sut = minmod(nc.y - nm.y, nq.y - nc.y);
    var sgn = -0.5;
    if (high) {
        sgn = 0.5;
    }
    let hf = c.h + sgn * sh;
    let zf = c.z + sgn * sz;
    let unf = nc.x + sgn * sun;
    let utf = nc.y + sgn * sut;
    if (c.h <= p.h_dry) {
        return Side(c.h, c.b, nc.x, nc.y, 0.0);
    }
    return Side(hf, zf - hf, unf, utf, -0.5 * p.gn * c.h * sz * inv_d);
}

struct Flux {
    mass: f32,
    mom_l: f32,
    mom_r: f32,
    tang: f32,
}

// `flux::hydrostatic_hll`: hydrostatic reconstruction with the subcell correction and the
// weight over the step, and HLL.
fn hydrostatic_hll(l: Side, r: Side, gn: f32) -> Flux {
    let zs = max(l.z, r.z);
    let hl = max(l.h + l.z - zs, 0.0);
    let hr = max(r.h + r.z - zs, 0.0);
    let pl = 0.5 * gn * hl * hl;
    let pr = 0.5 * gn * hr * hr;
    let w_l = l.h + l.z;
    let w_r = r.h + r.z;
    let step = max(zs - min(w_l, w_r), 0.0);
    var h_low = r.h;
    var h_high = l.h;
    if (l.z <= r.z) {
        h_low = l.h;
        h_high = r.h;
    }
    let dw = w_r - w_l;
    var m = min(min(abs(dw), h_low), h_high);
    if (dw < 0.0) {
        m = -m;
    }
    let half_d = 0.25 * gn * m * min(abs(r.z - l.z), h_low);
    let face_l = pl + gn * hl * step - half_d;
    let face_r = pr + gn * hr * step + half_d;
    let wet_l = hl > 0.0;
    let wet_r = hr > 0.0;
    let cl = sqrt(gn * hl);
    let cr = sqrt(gn * hr);
    let ul = select(0.0, l.un, wet_l);
    let ur = select(0.0, r.un, wet_r);
    var sl: f32;
    var sr: f32;
    if (!wet_r) {
        sl = ul - cl;
        sr = ul + 2.0 * cl;
    } else if (!wet_l) {
        sl = ur - 2.0 * cr;
        sr = ur + cr;
    } else {
        sl = min(ul - cl, ur - cr);
        sr = max(ul + cl, ur + cr);
    }
    let fl_m = hl * ul;
    let fl_q = hl * ul * ul + pl;
    let fr_m = hr * ur;
    let fr_q = hr * ur * ur + pr;
    var mass: f32;
    var mom: f32;
    if (sl >= 0.0) {
        mass = fl_m;
        mom = fl_q;
    } else if (sr <= 0.0) {
        mass = fr_m;
        mom = fr_q;
    } else {
        let inv = 1.0 / (sr - sl);
        mass = (sr * fl_m - sl * fr_m + sl * sr * (hr - hl)) * inv;
        mom = (sr * fl_q - sl * fr_q + sl * sr * (hr * ur - hl * ul)) * inv;
    }
    var tang = mass * r.ut;
    if (mass > 0.0) {
        tang = mass * l.ut;
    }
    return Flux(mass, mom - face_l, mom - face_r, tang);
}

// μ_start at thickness h (`FrictionLaw::mu_start`).
fn mu_start(h: f32) -> f32 {
    if (p.coulomb != 0u) {
        return p.mu_c;
    }
    return p.tan_d3 + (p.tan_d2 - p.tan_d1) / (1.0 + max(h, 0.0) / p.l);
}

// (μ_b, ∂μ_b/∂|u|) at thickness h and speed u (`FrictionLaw::mu_and_rate`, g = p.g).
fn mu_and_rate(h: f32, speed: f32) -> vec2<f32> {
    if (p.coulomb != 0u) {
        return vec2<f32>(p.mu_c, 0.0);
    }
    if (h <= 0.0 || speed == 0.0) {
        return vec2<f32>(mu_start(h), 0.0);
    }
    let froude = speed / sqrt(p.g * h);
    let dt = p.tan_d2 - p.tan_d1;
    if (froude > p.beta) {
        let hs = h * p.beta / froude;
        let mu = p.tan_d1 + dt / (1.0 + hs / p.l);
        let z = hs / p.l;
        return vec2<f32>(mu, dt * z / ((1.0 + z) * (1.0 + z) * speed));
    }
    let start = p.tan_d3 + dt / (1.0 + h / p.l);
    let stop = p.tan_d1 + dt / (1.0 + h / p.l);
    return vec2<f32>(start + pow(froude / p.beta, p.gamma) * (stop - start), 0.0);
}

// Table 1's factor C (`correction::Rule::factor`).
fn factor(j: f32, j_b: f32, slope: f32, mu: f32, speed: f32) -> f32 {
    let r = p.rule;
    let slow = speed <= 0.1 * p.speed_max;
    let pathological = (j < 1.0 && slope < mu) || (j > 1.0 && slope > mu);
    let apply_j = (r & 1u) != 0u
        || ((r & 2u) != 0u && (slow || (r & 4u) == 0u) && (pathological || (r & 8u) == 0u));
    if (apply_j) {
        if ((r & 32u) != 0u) {
            return max(j, 0.0);
        }
        return abs(j);
    }
    if ((r & 16u) != 0u) {
        return abs(j_b);
    }
    return 1.0;
}

// `hold::Cone::holds` at |U| = 0.
fn holds(mu: f32, s_n: f32, s_t: f32, j: f32, j_b: f32, allowance: f32) -> bool {
    let slope = norm2(s_n, s_t);
    let c = factor(j, j_b, slope, mu, 0.0);
    return slope <= mu * c + allowance;
}

// `hold::surface_seen`: ζ of a neighbour as a cell of surface zc sees it.
fn surface_seen(z: f32, h: f32, zc: f32, drop: f32) -> f32 {
    let level = zc + drop;
    if (h <= p.h_dry && z >= level) {
        return level;
    }
    return z;
}

// `hold::rest_terms` for a face between cells l and r with far slopes (far_l, far_r).
fn rest_terms(l: Cell, r: Cell, far_l: f32, far_r: f32, tan: f32, drop: f32, inv_d: f32) -> vec2<f32> {
    let half_gn = 0.5 * p.gn;
    let s_f = tan + (r.z - l.z) * inv_d;
    let shore_r = r.h <= p.h_dry && r.z >= l.z + drop;
    let shore_l = l.h <= p.h_dry && l.z >= r.z - drop;
    let sl = select(s_f, far_l, shore_r);
    let sr = select(s_f, far_r, shore_l);
    return vec2<f32>(-half_gn * l.h * sl, -half_gn * r.h * sr);
}

// `rp::sweep::Faces::settle`: a face between two cells at rest, held (it exchanges nothing)
// or not (under the centred criterion no mass and the rest terms); `f` = (mass, to_low,
// to_high, tang) of its flux.
fn settle(is_held: bool, rest: vec2<f32>, f: vec4<f32>) -> vec4<f32> {
    if (is_held) {
        return vec4<f32>(0.0, 0.0, 0.0, 0.0);
    }
    if (p.centred != 0u) {
        return vec4<f32>(0.0, rest.x, rest.y, 0.0);
    }
    return f;
}

fn write_face(buf_is_x: bool, k: u32, v0: vec4<f32>, v1: vec4<f32>) {
    let o = 8u * k;
    if (buf_is_x) {
        xf[o] = v0.x;
        xf[o + 1u] = v0.y;
        xf[o + 2u] = v0.z;
        xf[o + 3u] = v0.w;
        xf[o + 4u] = v1.x;
        xf[o + 5u] = v1.y;
        xf[o + 6u] = v1.z;
    } else {
        yf[o] = v0.x;
        yf[o + 1u] = v0.y;
        yf[o + 2u] = v0.z;
        yf[o + 3u] = v0.w;
        yf[o + 4u] = v1.x;
        yf[o + 5u] = v1.y;
        yf[o + 6u] = v1.z;
    }
}

// The cell `n` steps along the normal of a face from its low cell (li, lj) and `t` across
// (`sweep::Stencil::at`): along the row for an X face, across the rows for a Y face. Every
// face is the one function `face` below, for both axes, as on the CPU.
fn at(along_x: bool, li: i32, lj: i32, n: i32, t: i32) -> Cell {
    if (along_x) {
        return cell(li + n, lj + t);
    }
    return cell(li + t, lj + n);
}

// The axes' geometry (`rp::Consts::inv_n`, `inv_2t`, `rise_n`, `normal_slope`,
// `tangential_slope`).
fn inv_n(along_x: bool) -> f32 {
    return select(p.inv_dy, p.inv_dxh, along_x);
}

fn inv_2t(along_x: bool) -> f32 {
    return select(p.inv_2dxh, p.inv_2dy, along_x);
}

fn rise_n(along_x: bool) -> f32 {
    return select(0.0, p.tan_dxh, along_x);
}

fn normal_slope(along_x: bool, dz: f32) -> f32 {
    if (along_x) {
        return p.tan + dz * p.inv_dxh;
    }
    return dz * p.inv_dy;
}

fn tangential_slope(along_x: bool, dt: f32) -> f32 {
    if (along_x) {
        return dt * p.inv_2dy;
    }
    return p.tan + dt * p.inv_2dxh;
}

// Whether a face's cells have tangential neighbours (not X faces in 1D).
fn across(along_x: bool) -> bool {
    return p.two_d != 0u || !along_x;
}

// The centred tangential difference at cell n of ζ as the cell sees it, and of B̃.
fn dt_seen(along_x: bool, li: i32, lj: i32, n: i32) -> f32 {
    if (!across(along_x)) {
        return 0.0;
    }
    let level = select(-p.tan_dxh, 0.0, along_x);
    let c = at(along_x, li, lj, n, 0);
    let a = at(along_x, li, lj, n, 1);
    let b = at(along_x, li, lj, n, -1);
    return surface_seen(a.z, a.h, c.z, level) - surface_seen(b.z, b.h, c.z, -level);
}

fn dbt(along_x: bool, li: i32, lj: i32, n: i32) -> f32 {
    if (!across(along_x)) {
        return 0.0;
    }
    return at(along_x, li, lj, n, 1).b - at(along_x, li, lj, n, -1).b;
}

// J and J_B̃ at the face between cells n and n + 1: ∂X across it on an X face, the mean of
// its two cells' centred differences on a Y face.
fn jacobians(along_x: bool, li: i32, lj: i32, n: i32) -> vec2<f32> {
    if (along_x) {
        let c0 = at(along_x, li, lj, n, 0);
        let c1 = at(along_x, li, lj, n + 1, 0);
        return vec2<f32>(1.0 - p.sin * (c1.z - c0.z) * p.inv_dx, 1.0 - p.sin * (c1.b - c0.b) * p.inv_dx);
    }
    let dz = 0.5 * (dt_seen(along_x, li, lj, n) + dt_seen(along_x, li, lj, n + 1));
    let db = 0.5 * (dbt(along_x, li, lj, n) + dbt(along_x, li, lj, n + 1));
    return vec2<f32>(1.0 - p.sin * dz * p.inv_2dx, 1.0 - p.sin * db * p.inv_2dx);
}

// The magnitudes S_f is computed from at cell n (whose ζ is `z`), each weighted as it enters.
fn size_of(along_x: bool, li: i32, lj: i32, n: i32, z: f32) -> f32 {
    var t = 0.0;
    if (across(along_x)) {
        t = (abs(at(along_x, li, lj, n, 1).z) + abs(at(along_x, li, lj, n, -1).z)) * inv_2t(along_x);
    }
    return abs(z) * inv_n(along_x) + t;
}

// The face whose low cell is (li, lj), normal X (`along_x`) or Y: its flux (`rp::sweep::faces`),
// then between two cells at rest its hold (`Kernel::held`) and its settle, written to face `k`
// of its buffer. `wall`: the face is on a side of the domain that is a wall.
fn face(along_x: bool, li: i32, lj: i32, wall: bool, k: u32) {
    let l = at(along_x, li, lj, 0, 0);
    let r = at(along_x, li, lj, 1, 0);
    let d = inv_n(along_x);
    let rise = rise_n(along_x);
    var a: Side;
    var b: Side;
    if (p.second != 0u) {
        let ll = at(along_x, li, lj, -1, 0);
        let rr = at(along_x, li, lj, 2, 0);
        a = reconstruct(ll, l, r, true, along_x, d, rise);
        b = reconstruct(l, r, rr, false, along_x, d, rise);
    } else {
        a = first_order(l, along_x);
        b = first_order(r, along_x);
    }
    b.z = b.z + rise;
    let fl = hydrostatic_hll(a, b, p.gn);
    var mass = fl.mass;
    var to_low = -fl.mom_l * d + a.half_source;
    var to_high = fl.mom_r * d + b.half_source;
    var tang = fl.tang * d;
    var held = 0.0;
    var rest = vec2<f32>(0.0, 0.0);
    if (l.rest && r.rest && !(l.h <= 0.0 && r.h <= 0.0)) {
        // A wall holds unless the potential rises beyond it (X: `wall_ghosts`, Y:
        // `continue_y_wall`).
        var rises = l.b != r.b;
        if (along_x) {
            rises = rises_x(select(1u, 0u, li < 0), lj);
        }
        let mirrored = wall && !rises;
        let s_n = normal_slope(along_x, r.z - l.z);
        // `jacobians(…, 0)` and `size_of`, from the cells and differences already read.
        let dt_mean = 0.5 * (dt_seen(along_x, li, lj, 0) + dt_seen(along_x, li, lj, 1));
        let s_t = tangential_slope(along_x, dt_mean);
        var jf = vec2<f32>(1.0 - p.sin * (r.z - l.z) * p.inv_dx, 1.0 - p.sin * (r.b - l.b) * p.inv_dx);
        if (!along_x) {
            let db = 0.5 * (dbt(along_x, li, lj, 0) + dbt(along_x, li, lj, 1));
            jf = vec2<f32>(1.0 - p.sin * dt_mean * p.inv_2dx, 1.0 - p.sin * db * p.inv_2dx);
        }
        let size = size_of(along_x, li, lj, 0, l.z) + size_of(along_x, li, lj, 1, r.z);
        let allowance = p.round_off * (size + abs(p.tan));
        let mu = mu_start(0.5 * (l.h + r.h));
        var is_held = mirrored || holds(mu, s_n, s_t, jf.x, jf.y, allowance);
        let shoreline = (l.h <= p.h_dry && s_n <= 0.0) || (r.h <= p.h_dry && s_n >= 0.0);
        if (!is_held && shoreline) {
            // The face beyond the wet cell w, between cells n and n + 1; `outer` beyond w.
            let low_dry = r.h <= p.h_dry;
            var n = 1;
            var w = 1;
            var outer = 2;
            if (low_dry) {
                n = -1;
                w = 0;
                outer = -1;
            }
            let s = normal_slope(along_x, at(along_x, li, lj, n + 1, 0).z - at(along_x, li, lj, n, 0).z);
            let jf2 = jacobians(along_x, li, lj, n);
            let dry = at(along_x, li, lj, outer, 0).h;
            let shore = dry <= p.h_dry && select(s >= 0.0, s <= 0.0, low_dry);
            let st2 = tangential_slope(along_x, dt_seen(along_x, li, lj, w));
            is_held = shore || holds(mu, s, st2, jf2.x, jf2.y, allowance);
        }
        if (p.centred != 0u) {
            let far_l = normal_slope(along_x, l.z - at(along_x, li, lj, -1, 0).z);
            let far_r = normal_slope(along_x, at(along_x, li, lj, 2, 0).z - r.z);
            rest = rest_terms(l, r, far_l, far_r, select(0.0, p.tan, along_x), -rise, d);
        }
        let settled = settle(is_held, rest, vec4<f32>(mass, to_low, to_high, tang));
        mass = settled.x;
        to_low = settled.y;
        to_high = settled.z;
        tang = settled.w;
        held = select(0.0, 1.0, is_held);
    }
    // A wall passes no mass.
    if (wall) {
        mass = 0.0;
        tang = 0.0;
    }
    write_face(along_x, k, vec4<f32>(mass, to_low, to_high, tang), vec4<f32>(held, rest.x, rest.y, 0.0));
}

@compute @workgroup_size(64, 4)
fn x_faces(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x > p.nx || id.y >= p.ny) {
        return;
    }
    let f = i32(id.x);
    let nx = i32(p.nx);
    let wall = (f == 0 && p.bc_xlo == WALL) || (f == nx && p.bc_xhi == WALL);
    face(true, f - 1, i32(id.y), wall, id.y * (p.nx + 1u) + id.x);
}

@compute @workgroup_size(64, 4)
fn y_faces(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= p.nx || id.y > p.ny || p.two_d == 0u) {
        return;
    }
    let fj = i32(id.y);
    let ny = i32(p.ny);
    let wall = (fj == 0 && p.bc_ylo == WALL) || (fj == ny && p.bc_yhi == WALL);
    face(false, i32(id.x), fj - 1, wall, id.y * p.nx + id.x);
}

fn xface(k: u32) -> array<f32, 7> {
    let o = 8u * k;
    return array<f32, 7>(xf[o], xf[o + 1u], xf[o + 2u], xf[o + 3u], xf[o + 4u], xf[o + 5u], xf[o + 6u]);
}

fn yface(k: u32) -> array<f32, 7> {
    let o = 8u * k;
    return array<f32, 7>(yf[o], yf[o + 1u], yf[o + 2u], yf[o + 3u], yf[o + 4u], yf[o + 5u], yf[o + 6u]);
}

@compute @workgroup_size(64, 4)
fn cells(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= p.nx || id.y >= p.ny) {
        return;
    }
    let i = i32(id.x);
    let j = i32(id.y);
    let two_d = p.two_d != 0u;
    let k = id.y * p.nx + id.x;
    let f0 = xface(id.y * (p.nx + 1u) + id.x);
    let f1 = xface(id.y * (p.nx + 1u) + id.x + 1u);
    var x_to_high = f0[2];
    var x_to_low = f1[1];
    var below = array<f32, 7>(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    var above = array<f32, 7>(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    if (two_d) {
        below = yface(id.y * p.nx + id.x);
        above = yface((id.y + 1u) * p.nx + id.x);
    }
    var b_to_high = below[2];
    var a_to_low = above[1];
    if (p.centred != 0u) {
        // `rp::sweep::centred_terms`: a cell with a held and an open face receives from each
        // held face what it gives at rest.
        let left = f0[4] != 0.0;
        let right = f1[4] != 0.0;
        let bl = two_d && below[4] != 0.0;
        let ab = two_d && above[4] != 0.0;
        let any = left || right || bl || ab;
        let all = left && right && (!two_d || (bl && ab));
        if (any && !all) {
            if (left) {
                x_to_high = f0[6];
            }
            if (right) {
                x_to_low = f1[5];
            }
            if (bl) {
                b_to_high = below[6];
            }
            if (ab) {
                a_to_low = above[5];
            }
        }
    }
    var rh = f0[0] * p.inv_dxh - f1[0] * p.inv_dxh;
    var rqx = x_to_high + x_to_low;
    var rqy = f0[3] - f1[3];
    if (two_d) {
        rh = rh + below[0] * p.inv_dy - above[0] * p.inv_dy;
        rqy = rqy + b_to_high + a_to_low;
        rqx = rqx + below[3] - above[3];
    }
    let c0 = cell(i, j);
    let h = c0.h;
    let qx = c0.qx;
    let qy = c0.qy;
    let hn0 = h + p.dt * rh;
    let round_off = hn0 < 0.0 && hn0 > -p.neg_round_off * max(h, 1e-3);
    if (hn0 < 0.0 && !round_off) {
        atomicOr(&flags[0], 1u);
    }
    let hn = select(hn0, 0.0, round_off);
    let qxs = qx + p.dt * rqx;
    var qys = 0.0;
    if (two_d) {
        qys = qy + p.dt * rqy;
    }
    let cm = cell(i - 1, j);
    let cp = cell(i + 1, j);
    let dzx = cp.z - cm.z;
    let dbx_c = cp.b - cm.b;
    var dj = dzx;
    if (p.wet_side != 0u) {
        let dm = cm.h <= p.h_dry;
        let dp = cp.h <= p.h_dry;
        if (!dm && dp) {
            dj = 2.0 * (c0.z - cm.z);
        } else if (dm && !dp) {
            dj = 2.0 * (cp.z - c0.z);
        } else if (dm && dp) {
            dj = dbx_c;
        }
    }
    let jac = 1.0 - p.sin * dj * p.inv_2dx;
    let wet = hn > p.h_dry;
    var speed_old = 0.0;
    if (h > p.h_dry) {
        speed_old = norm2(qx, qy) * (1.0 / h);
    }
    let mr = mu_and_rate(hn, speed_old);
    var s_y = 0.0;
    if (two_d) {
        s_y = (cell(i, j + 1).z - cell(i, j - 1).z) * p.inv_2dy;
    }
    let slope = norm2(p.tan + dzx * p.inv_2dxh, s_y);
    let c = factor(jac, 1.0 - p.sin * dbx_c * p.inv_2dx, slope, mr.x, speed_old);
    let qn = norm2(qxs, qys);
    let cap = p.dt * (mr.x - mr.y * speed_old) * c * p.gn * hn;
    let fk = (1.0 - cap / qn) / (1.0 + p.dt * c * p.gn * mr.y);
    let keep = wet && qn > cap;
    let nqx = select(0.0, qxs * fk, keep);
    let nqy = select(0.0, qys * fk, keep);
    h_out[k] = hn;
    qx_out[k] = nqx;
    if (two_d) {
        qy_out[k] = nqy;
    }
    j_out[k] = jac;
    c_out[k] = select(1.0, c, wet);
    moving[k] = select(0u, 1u, nqx != 0.0 || nqy != 0.0 || hn != h);
}

// Heun's average (`solver::heun::average_cells`): h_in/qx_in/qy_in the second stage, the
// outputs the state at the start of the step (overwritten), xf reused as nothing; the first
// stage's momentum in j_out (qx) and c_out (qy), copied there by the host.
@compute @workgroup_size(64, 4)
fn heun(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= p.nx || id.y >= p.ny) {
        return;
    }
    let k = id.y * p.nx + id.x;
    let two_d = p.two_d != 0u;
    let h2 = h_in[k];
    let qx2 = qx_in[k];
    var qy2 = 0.0;
    var qy1 = 0.0;
    var qy0 = 0.0;
    if (two_d) {
        qy2 = qy_in[k];
        qy1 = c_out[k];
        qy0 = qy_out[k];
    }
    let qx1 = j_out[k];
    var rest = qx1 == 0.0 && qx2 == 0.0;
    if (two_d) {
        rest = rest && qy1 == 0.0 && qy2 == 0.0;
    }
    rest = rest && h2 > p.h_dry;
    let h0 = h_out[k];
    let h = 0.5 * (h0 + h2);
    rest = rest || h <= p.h_dry;
    h_out[k] = h;
    let ax = 0.5 * (qx_out[k] + qx2);
    let qx = select(ax, 0.0, rest);
    qx_out[k] = qx;
    var y = 0.0;
    if (two_d) {
        let ay = 0.5 * (qy0 + qy2);
        y = select(ay, 0.0, rest);
        qy_out[k] = y;
    }
    moving[k] = select(0u, 1u, qx != 0.0 || y != 0.0 || h != h0);
}
