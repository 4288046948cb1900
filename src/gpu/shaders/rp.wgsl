// One stage of the RPθ scheme on the GPU (src/gpu/rp.rs): the discrete equations of
// `solver::rp` operation for operation, in f32, laid out one thread per face and one per
// cell instead of the CPU's rows:
//
//   x_faces  thread (f, j), f in 0..=nx: the X face between columns f − 1 and f of row j
//   y_faces  thread (i, fj), fj in 0..=ny: the Y face between rows fj − 1 and fj, column i
//   cells    thread (i, j): residual from the four faces, the update, friction, J and C
//   heun     thread (i, j): Heun's average with the rest rule (`solver::heun`)
//
// Each face reads its stencil (LL, L, R, RR along its normal, and the rows or columns beside
// it for the tangential differences) through `cell`, which maps any index through the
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

// The centred Y difference of ζ at cell (i, j) as the cell sees it (X faces' s_t, over 2ΔY).
fn dzy_seen(i: i32, j: i32) -> f32 {
    if (p.two_d == 0u) {
        return 0.0;
    }
    let zc = cell(i, j).z;
    let a = cell(i, j + 1);
    let b = cell(i, j - 1);
    return surface_seen(a.z, a.h, zc, 0.0) - surface_seen(b.z, b.h, zc, 0.0);
}

@compute @workgroup_size(64, 4)
fn x_faces(@builtin(global_invocation_id) id: vec3<u32>) {
    let f = i32(id.x);
    let j = i32(id.y);
    if (id.x > p.nx || id.y >= p.ny) {
        return;
    }
    let nx = i32(p.nx);
    let l = cell(f - 1, j);
    let r = cell(f, j);
    var a: Side;
    var b: Side;
    if (p.second != 0u) {
        let ll = cell(f - 2, j);
        let rr = cell(f + 1, j);
        a = reconstruct(ll, l, r, true, true, p.inv_dxh, p.tan_dxh);
        b = reconstruct(l, r, rr, false, true, p.inv_dxh, p.tan_dxh);
    } else {
        a = first_order(l, true);
        b = first_order(r, true);
    }
    b.z = b.z + p.tan_dxh;
    let fl = hydrostatic_hll(a, b, p.gn);
    var mass = fl.mass;
    var to_low = -fl.mom_l * p.inv_dxh + a.half_source;
    var to_high = fl.mom_r * p.inv_dxh + b.half_source;
    var tang = fl.tang * p.inv_dxh;
    var held = 0.0;
    var rest = vec2<f32>(0.0, 0.0);
    if (l.rest && r.rest && !(l.h <= 0.0 && r.h <= 0.0)) {
        let low_wall = f == 0 && p.bc_xlo == WALL;
        let high_wall = f == nx && p.bc_xhi == WALL;
        var rises = rises_x(1u, j);
        if (low_wall) {
            rises = rises_x(0u, j);
        }
        let mirrored = (low_wall || high_wall) && !rises;
        let dz = r.z - l.z;
        var s_t = 0.0;
        if (p.two_d != 0u) {
            s_t = 0.5 * (dzy_seen(f - 1, j) + dzy_seen(f, j)) * p.inv_2dy;
        }
        // size(L) + size(R) as the CPU sums them: (|z_L| / d + y_L) + (|z_R| / d + y_R).
        var size_l = abs(l.z) * p.inv_dxh;
        var size_r = abs(r.z) * p.inv_dxh;
        if (p.two_d != 0u) {
            size_l = size_l + (abs(cell(f - 1, j + 1).z) + abs(cell(f - 1, j - 1).z)) * p.inv_2dy;
            size_r = size_r + (abs(cell(f, j + 1).z) + abs(cell(f, j - 1).z)) * p.inv_2dy;
        }
        let scale = size_l + size_r + abs(p.tan);
        let allowance = p.round_off * scale;
        let s_n = p.tan + dz * p.inv_dxh;
        let jf = 1.0 - p.sin * dz * p.inv_dx;
        let jb = 1.0 - p.sin * (r.b - l.b) * p.inv_dx;
        let mu = mu_start(0.5 * (l.h + r.h));
        var is_held = mirrored || holds(mu, s_n, s_t, jf, jb, allowance);
        let shoreline = (l.h <= p.h_dry && s_n <= 0.0) || (r.h <= p.h_dry && s_n >= 0.0);
        if (!is_held && shoreline) {
            // The face beyond the wet cell: between columns (a, a + 1).
            var a_col = f;
            var w_col = f;
            var low_dry = false;
            if (r.h <= p.h_dry) {
                a_col = f - 2;
                w_col = f - 1;
                low_dry = true;
            }
            let ca = cell(a_col, j);
            let cb = cell(a_col + 1, j);
            let dzf = cb.z - ca.z;
            let s = p.tan + dzf * p.inv_dxh;
            var dry = cb.h;
            if (low_dry) {
                dry = ca.h;
            }
            var shore = dry <= p.h_dry && s >= 0.0;
            if (low_dry) {
                shore = dry <= p.h_dry && s <= 0.0;
            }
            let jf2 = 1.0 - p.sin * dzf * p.inv_dx;
            let jb2 = 1.0 - p.sin * (cb.b - ca.b) * p.inv_dx;
            is_held = shore || holds(mu, s, dzy_seen(w_col, j) * p.inv_2dy, jf2, jb2, allowance);
        }
        if (p.centred != 0u) {
            let far_l = p.tan + (l.z - cell(f - 2, j).z) * p.inv_dxh;
            let far_r = p.tan + (cell(f + 1, j).z - r.z) * p.inv_dxh;
            rest = rest_terms(l, r, far_l, far_r, p.tan, -p.tan_dxh, p.inv_dxh);
        }
        let settled = settle(is_held, rest, vec4<f32>(mass, to_low, to_high, tang));
        mass = settled.x;
        to_low = settled.y;
        to_high = settled.z;
        tang = settled.w;
        held = select(0.0, 1.0, is_held);
    }
    if ((f == 0 && p.bc_xlo == WALL) || (f == nx && p.bc_xhi == WALL)) {
        mass = 0.0;
        tang = 0.0;
    }
    let k = u32(j) * (p.nx + 1u) + u32(f);
    write_face(true, k, vec4<f32>(mass, to_low, to_high, tang), vec4<f32>(held, rest.x, rest.y, 0.0));
}

// The centred X difference of ζ in row r at column i as the cell sees it (Y faces' s_t).
fn dzx_seen(i: i32, r: i32) -> f32 {
    let c = cell(i, r);
    let a = cell(i + 1, r);
    let b = cell(i - 1, r);
    return surface_seen(a.z, a.h, c.z, -p.tan_dxh) - surface_seen(b.z, b.h, c.z, p.tan_dxh);
}

fn dbx(i: i32, r: i32) -> f32 {
    return cell(i + 1, r).b - cell(i - 1, r).b;
}

// The magnitudes a Y face's S_f is computed from at cell (i, r), each weighted as it enters.
fn size_y(i: i32, r: i32) -> f32 {
    return abs(cell(i, r).z) * p.inv_dy + (abs(cell(i + 1, r).z) + abs(cell(i - 1, r).z)) * p.inv_2dxh;
}

@compute @workgroup_size(64, 4)
fn y_faces(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = i32(id.x);
    let fj = i32(id.y);
    if (id.x >= p.nx || id.y > p.ny || p.two_d == 0u) {
        return;
    }
    let ny = i32(p.ny);
    let jl = fj - 1;
    let jr = fj;
    let l = cell(i, jl);
    let r = cell(i, jr);
    var a: Side;
    var b: Side;
    if (p.second != 0u) {
        let ll = cell(i, jl - 1);
        let rr = cell(i, jr + 1);
        a = reconstruct(ll, l, r, true, false, p.inv_dy, 0.0);
        b = reconstruct(l, r, rr, false, false, p.inv_dy, 0.0);
    } else {
        a = first_order(l, false);
        b = first_order(r, false);
    }
    let fl = hydrostatic_hll(a, b, p.gn);
    var mass = fl.mass;
    var to_low = -fl.mom_l * p.inv_dy + a.half_source;
    var to_high = fl.mom_r * p.inv_dy + b.half_source;
    var tang = fl.tang * p.inv_dy;
    var held = 0.0;
    var rest = vec2<f32>(0.0, 0.0);
    let wall = (fj == 0 && p.bc_ylo == WALL) || (fj == ny && p.bc_yhi == WALL);
    if (l.rest && r.rest && !(l.h <= 0.0 && r.h <= 0.0)) {
        let mirrored = wall && !(l.b != r.b);
        let dz = 0.5 * (dzx_seen(i, jl) + dzx_seen(i, jr));
        let db = 0.5 * (dbx(i, jl) + dbx(i, jr));
        let s_n = (r.z - l.z) * p.inv_dy;
        let s_t = p.tan + dz * p.inv_2dxh;
        let scale = size_y(i, jl) + size_y(i, jr) + abs(p.tan);
        let allowance = p.round_off * scale;
        let jf = 1.0 - p.sin * dz * p.inv_2dx;
        let jb = 1.0 - p.sin * db * p.inv_2dx;
        let mu = mu_start(0.5 * (l.h + r.h));
        var is_held = mirrored || holds(mu, s_n, s_t, jf, jb, allowance);
        let shoreline = (l.h <= p.h_dry && s_n <= 0.0) || (r.h <= p.h_dry && s_n >= 0.0);
        if (!is_held && shoreline) {
            var w = jr;
            var fr = jr + 1;
            var s: f32;
            var shore: bool;
            if (r.h <= p.h_dry) {
                w = jl;
                fr = jl - 1;
                let c = cell(i, fr);
                s = (l.z - c.z) * p.inv_dy;
                shore = c.h <= p.h_dry && s <= 0.0;
            } else {
                let c = cell(i, fr);
                s = (c.z - r.z) * p.inv_dy;
                shore = c.h <= p.h_dry && s >= 0.0;
            }
            let dz2 = 0.5 * (dzx_seen(i, w) + dzx_seen(i, fr));
            let db2 = 0.5 * (dbx(i, w) + dbx(i, fr));
            let st2 = p.tan + dzx_seen(i, w) * p.inv_2dxh;
            let jf2 = 1.0 - p.sin * dz2 * p.inv_2dx;
            let jb2 = 1.0 - p.sin * db2 * p.inv_2dx;
            is_held = shore || holds(mu, s, st2, jf2, jb2, allowance);
        }
        if (p.centred != 0u) {
            let far_l = (l.z - cell(i, jl - 1).z) * p.inv_dy;
            let far_r = (cell(i, jr + 1).z - r.z) * p.inv_dy;
            rest = rest_terms(l, r, far_l, far_r, 0.0, 0.0, p.inv_dy);
        }
        let settled = settle(is_held, rest, vec4<f32>(mass, to_low, to_high, tang));
        mass = settled.x;
        to_low = settled.y;
        to_high = settled.z;
        tang = settled.w;
        held = select(0.0, 1.0, is_held);
    }
    if (wall) {
        mass = 0.0;
        tang = 0.0;
    }
    let k = u32(fj) * p.nx + u32(i);
    write_face(false, k, vec4<f32>(mass, to_low, to_high, tang), vec4<f32>(held, rest.x, rest.y, 0.0));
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
