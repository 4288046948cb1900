//! The general-topography scheme of `solver::general` as the sweep driver runs it
//! (`solver::sweep`), as RPθ's is: its padded rows (`G` ghost cells a side, the bed geometry
//! padded once per solver), and the faces and cells of a row computed by branch-free loops
//! over contiguous arrays that the compiler vectorises.
//!
//! What keeps a loop scalar here, found with `-Cllvm-args=-pass-remarks-missed=loop-vectorize`
//! and the profile: outputs passed as an array of `&mut` or inside a struct (no `noalias`, so
//! a run-time overlap check per output and input stream, too many to be worth it), a value
//! read both at a cell and at its neighbour (LLVM carries it across iterations), `&&`/`||`
//! (branches), and too many streams in one loop: the cell update therefore runs in four
//! passes over the row, with its intermediate values in the band's scratch.
//!
//! The arithmetic is that of `general::reference` (the plain face-by-face kernel, kept as
//! the reference: `Solver::set_reference_kernel`) operation for operation, so the two give the
//! same results bit for bit; `tests/topography.rs` checks it on curved beds.

use super::{
    Kernel, driving_slope, eta_seen, j_part, round_off_allowance, topo_norm, wall_ghost_bed,
    wet_bound,
};
use crate::physics::correction::{Local, Rule};
use crate::physics::readings::Jacobian;
use crate::physics::topography::{Topography, curvature_acceleration, pressure_factor};
use crate::solver::H_DRY;
use crate::solver::flux::{Side, hydrostatic_hll, minmod};
use crate::solver::grid::{Boundaries, Boundary, Grid, map};
use crate::solver::hold::{self, Cone, FaceSlope, Wall};
use crate::solver::stage::{NEED_ALL, NEED_NOTHING, NEED_SPEED, Needs, Stage, Stats};
use crate::solver::sweep::{
    FaceRow, G, RING, RestCells, RowOut, Rows, Span, Stencil, pad_row, slot, wet_span,
};

/// The bed geometry padded like the rows (rows −2..ny + 2, `G` ghost cells a side, mapped
/// through the boundaries), computed once per solver rather than copied every stage.
#[derive(Clone, Debug, Default)]
pub(crate) struct PaddedTopo {
    /// What it was built for: grid size, boundaries, and which geometry (its storage).
    key: Option<(usize, usize, Boundaries, usize)>,
    w: usize,
    two_d: bool,
    b: Vec<f64>,
    sx: Vec<f64>,
    sy: Vec<f64>,
    c: Vec<f64>,
    bx: Vec<f64>,
    by: Vec<f64>,
}

/// One row of [`PaddedTopo`].
#[derive(Clone, Copy)]
struct TopoRow<'a> {
    b: &'a [f64],
    sx: &'a [f64],
    sy: &'a [f64],
    c: &'a [f64],
    bx: &'a [f64],
    by: &'a [f64],
}

impl PaddedTopo {
    /// Builds the padded geometry unless it is already that of this grid, boundaries and
    /// geometry.
    pub(crate) fn ensure(&mut self, grid: &Grid, bc: Boundaries, t: &Topography) {
        let key = Some((grid.nx, grid.ny, bc, t.c.as_ptr() as usize));
        if self.key == key {
            return;
        }
        let (nx, ny) = (grid.nx, grid.ny);
        let two_d = grid.is_2d();
        let w = nx + 2 * G;
        let rows = ny + 4;
        let f = |src: &[f64], zero: bool| {
            let mut out = vec![0.0; w * rows];
            if zero {
                return out;
            }
            for rr in 0..rows {
                let r = rr as isize - 2;
                let (jj, _) = if two_d {
                    map(ny, bc.y_min, bc.y_max, r)
                } else {
                    (0, false)
                };
                for p in 0..w {
                    let (ii, _) = map(nx, bc.x_min, bc.x_max, p as isize - G as isize);
                    out[rr * w + p] = src[jj * nx + ii];
                }
            }
            out
        };
        let mut b = f(&t.b, false);
        let (bx, by) = (f(&t.bx, false), f(&t.by, !two_d));
        // The bed beyond an upslope wall is continued (`wall_ghost_bed`): in X in every
        // padded row (Y ghost rows included), in Y in the columns of the cells.
        for rr in 0..rows {
            for (wall, high) in [(bc.x_min, false), (bc.x_max, true)] {
                if wall != Boundary::Wall {
                    continue;
                }
                let e = rr * w + if high { nx - 1 + G } else { G };
                for m in 1..=G {
                    let p = if high { e + m } else { e - m };
                    if let Some(v) = wall_ghost_bed(b[e], bx[e], m, grid.dx, high) {
                        b[p] = v;
                    }
                }
            }
        }
        if two_d {
            for (wall, high) in [(bc.y_min, false), (bc.y_max, true)] {
                if wall != Boundary::Wall {
                    continue;
                }
                let re = if high { ny - 1 + 2 } else { 2 };
                for p in G..nx + G {
                    let e = re * w + p;
                    for m in 1..=2 {
                        let q = if high { e + m * w } else { e - m * w };
                        if let Some(v) = wall_ghost_bed(b[e], by[e], m, grid.dy, high) {
                            b[q] = v;
                        }
                    }
                }
            }
        }
        *self = PaddedTopo {
            key,
            w,
            two_d,
            b,
            sx: f(&t.sx, false),
            sy: f(&t.sy, !two_d),
            c: f(&t.c, false),
            bx,
            by,
        };
    }

    /// Row `r` (−2..ny + 2; in 1D every r is the row).
    #[inline(always)]
    fn row(&self, r: isize) -> TopoRow<'_> {
        let rr = if self.two_d { (r + 2) as usize } else { 2 };
        let s = rr * self.w..(rr + 1) * self.w;
        TopoRow {
            b: &self.b[s.clone()],
            sx: &self.sx[s.clone()],
            sy: &self.sy[s.clone()],
            c: &self.c[s.clone()],
            bx: &self.bx[s.clone()],
            by: &self.by[s],
        }
    }
}

/// One row of the state mapped through the boundaries, padded with `G` ghost cells on each
/// side (padded index p is column p − G), with what the faces need of it.
#[derive(Clone, Debug, Default)]
pub(crate) struct Padded {
    /// The row it holds.
    r: isize,
    h: Vec<f64>,
    qx: Vec<f64>,
    qy: Vec<f64>,
    /// η = c H + B.
    eta: Vec<f64>,
    /// U′ (0 in dry cells).
    u: Vec<f64>,
    v: Vec<f64>,
    /// s_X H, whose X differences give J: the update reads it only at the neighbours (reading
    /// `sx` and `h` there as well as at the cell let LLVM carry them from one iteration to
    /// the next, and such a loop stays scalar).
    sxh: Vec<f64>,
    rest: Vec<bool>,
    /// Padded cells from the first to the last with H > 0.
    wet: Span,
}

/// A padded row as the sweep reads it: its state and its bed geometry.
#[derive(Clone, Copy)]
pub(crate) struct RowView<'a> {
    h: &'a [f64],
    qx: &'a [f64],
    qy: &'a [f64],
    eta: &'a [f64],
    u: &'a [f64],
    v: &'a [f64],
    sxh: &'a [f64],
    rest: &'a [bool],
    b: &'a [f64],
    sx: &'a [f64],
    sy: &'a [f64],
    c: &'a [f64],
    bx: &'a [f64],
    by: &'a [f64],
}

impl RestCells for RowView<'_> {
    #[inline(always)]
    fn at_rest(&self, p: usize) -> bool {
        self.rest[p]
    }

    #[inline(always)]
    fn h(&self, p: usize) -> f64 {
        self.h[p]
    }
}

/// The ring's rows as views.
#[inline(always)]
fn views<'a>(rows: &'a [Padded; RING], topo: &'a PaddedTopo) -> [RowView<'a>; RING] {
    std::array::from_fn(|s| {
        let d = &rows[s];
        let t = topo.row(d.r);
        RowView {
            h: &d.h,
            qx: &d.qx,
            qy: &d.qy,
            eta: &d.eta,
            u: &d.u,
            v: &d.v,
            sxh: &d.sxh,
            rest: &d.rest,
            b: t.b,
            sx: t.sx,
            sy: t.sy,
            c: t.c,
            bx: t.bx,
            by: t.by,
        }
    })
}

impl Padded {
    /// Fills the row from row `r` of the kernel's input (any integer: mapped through the Y
    /// boundary; ghosts through the X boundary, walls reversing the normal momentum).
    #[inline(always)]
    fn gather<const TWO_D: bool>(&mut self, k: &Kernel, r: isize, topo: &PaddedTopo) {
        let g = k.stage.grid;
        let nx = g.nx;
        let (jj, flip_y) = if TWO_D {
            map(g.ny, k.stage.bc.y_min, k.stage.bc.y_max, r)
        } else {
            (0, false)
        };
        self.r = r;
        let span = jj * nx..(jj + 1) * nx;
        let s = k.stage.input;
        let w = nx + 2 * G;
        let (lo, hi) = (k.stage.bc.x_min, k.stage.bc.x_max);
        pad_row(&s.h[span.clone()], &mut self.h, lo, hi, false);
        pad_row(&s.qx[span.clone()], &mut self.qx, lo, hi, true);
        if TWO_D {
            pad_row(&s.qy[span], &mut self.qy, lo, hi, false);
        } else {
            self.qy.clear();
            self.qy.resize(w, 0.0);
        }
        for a in [&mut self.eta, &mut self.u, &mut self.v, &mut self.sxh] {
            a.resize(w, 0.0);
        }
        self.rest.resize(w, false);
        let t = topo.row(r);
        let (h, b, c, qx, qy) = (
            &self.h[..w],
            &t.b[..w],
            &t.c[..w],
            &self.qx[..w],
            &mut self.qy[..w],
        );
        let (eta, u, v, rest) = (
            &mut self.eta[..w],
            &mut self.u[..w],
            &mut self.v[..w],
            &mut self.rest[..w],
        );
        let (sx, sxh) = (&t.sx[..w], &mut self.sxh[..w]);
        for p in 0..w {
            sxh[p] = sx[p] * h[p];
            if flip_y {
                qy[p] = -qy[p];
            }
            eta[p] = c[p] * h[p] + b[p];
            let inv = 1.0 / h[p];
            let wet = h[p] > H_DRY;
            u[p] = if wet { qx[p] * inv } else { 0.0 };
            v[p] = if wet { qy[p] * inv } else { 0.0 };
            rest[p] = qx[p] == 0.0 && qy[p] == 0.0;
        }
        self.wet = wet_span(h);
    }
}

/// Cells of a face stencil in one direction: H, η, normal and tangential velocity, c, and
/// the normal and tangential components of ∇B.
#[derive(Clone, Copy)]
struct Lane<'a> {
    h: &'a [f64],
    eta: &'a [f64],
    un: &'a [f64],
    ut: &'a [f64],
    c: &'a [f64],
    bn: &'a [f64],
    bt: &'a [f64],
}

impl<'a> Lane<'a> {
    #[inline(always)]
    fn of(r: &RowView<'a>, from: usize, n: usize, along_x: bool) -> Self {
        let s = from..from + n;
        let (un, ut, bn, bt) = if along_x {
            (r.u, r.v, r.bx, r.by)
        } else {
            (r.v, r.u, r.by, r.bx)
        };
        Lane {
            h: &r.h[s.clone()],
            eta: &r.eta[s.clone()],
            un: &un[s.clone()],
            ut: &ut[s.clone()],
            c: &r.c[s.clone()],
            bn: &bn[s.clone()],
            bt: &bt[s],
        }
    }
}

/// A reconstructed face state (H, η, u_n, u_t) and half the cell's in-cell sources.
#[derive(Clone, Copy)]
struct Recon {
    h: f64,
    eta: f64,
    un: f64,
    ut: f64,
    half_source: f64,
    half_iso: f64,
}

/// `reference::Kernel::recon` of cell `q` of `c` between `m` and `p`, on its high face (`HIGH`)
/// or its low face.
#[inline(always)]
fn reconstruct<const SECOND: bool, const HIGH: bool>(
    m: &Lane,
    c: &Lane,
    p: &Lane,
    q: usize,
    g: f64,
    inv_d: f64,
) -> Recon {
    let (h, eta, un, ut) = (c.h[q], c.eta[q], c.un[q], c.ut[q]);
    let first = Recon {
        h,
        eta,
        un,
        ut,
        half_source: 0.0,
        half_iso: 0.0,
    };
    if !SECOND {
        return first;
    }
    let sh = minmod(h - m.h[q], p.h[q] - h);
    let se = minmod(eta - m.eta[q], p.eta[q] - eta);
    let sun = minmod(un - m.un[q], p.un[q] - un);
    let sut = minmod(ut - m.ut[q], p.ut[q] - ut);
    let bt = c.bt[q];
    let alpha = 1.0 + bt * bt;
    let iso = -0.5 * g * h * se * inv_d;
    let (hf, ef, unf, utf) = if HIGH {
        (h + 0.5 * sh, eta + 0.5 * se, un + 0.5 * sun, ut + 0.5 * sut)
    } else {
        (h - 0.5 * sh, eta - 0.5 * se, un - 0.5 * sun, ut - 0.5 * sut)
    };
    let dry = h <= H_DRY;
    Recon {
        h: if dry { h } else { hf },
        eta: if dry { eta } else { ef },
        un: if dry { un } else { unf },
        ut: if dry { ut } else { utf },
        half_source: if dry { 0.0 } else { alpha * iso },
        half_iso: if dry { 0.0 } else { iso },
    }
}

/// A row of faces: mass flux (raw, left to right), normal momentum to the low and high
/// cell, tangential flux (divided by d), and the isotropic pressure parts to each side.
#[derive(Clone, Debug, Default)]
pub(crate) struct Faces {
    mass: Vec<f64>,
    to_low: Vec<f64>,
    to_high: Vec<f64>,
    tang: Vec<f64>,
    iso_low: Vec<f64>,
    iso_high: Vec<f64>,
}

impl Faces {
    fn resize(&mut self, n: usize) {
        for a in [
            &mut self.mass,
            &mut self.to_low,
            &mut self.to_high,
            &mut self.tang,
            &mut self.iso_low,
            &mut self.iso_high,
        ] {
            a.resize(n, 0.0);
        }
    }

    fn clear(&mut self, f: usize) {
        self.mass[f] = 0.0;
        self.to_low[f] = 0.0;
        self.to_high[f] = 0.0;
        self.tang[f] = 0.0;
        self.iso_low[f] = 0.0;
        self.iso_high[f] = 0.0;
    }
}

/// The `n` faces between `l[f]` and `r[f]` (outer neighbours `ll`, `rr`), as
/// `reference::Kernel::face` computes a moving face; outputs from index `from` of `out`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn faces<const SECOND: bool>(
    n: usize,
    [ll, l, r, rr]: [Lane; 4],
    g: f64,
    inv_d: f64,
    out: &mut Faces,
    from: usize,
) {
    let Faces {
        mass,
        to_low,
        to_high,
        tang,
        iso_low,
        iso_high,
    } = out;
    face_loop::<SECOND>(
        n,
        [&ll, &l, &r, &rr],
        g,
        inv_d,
        &mut mass[from..from + n],
        &mut to_low[from..from + n],
        &mut to_high[from..from + n],
        &mut tang[from..from + n],
        &mut iso_low[from..from + n],
        &mut iso_high[from..from + n],
    );
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn face_loop<const SECOND: bool>(
    n: usize,
    [ll, l, r, rr]: [&Lane; 4],
    g: f64,
    inv_d: f64,
    // Separate `&mut` parameters, not an array of them: only parameters carry LLVM's
    // `noalias`, and without it the loop needs a run-time overlap check between every
    // output and each of the ~28 input streams, which makes LLVM keep the Y faces scalar.
    mass: &mut [f64],
    to_low: &mut [f64],
    to_high: &mut [f64],
    tang: &mut [f64],
    iso_low: &mut [f64],
    iso_high: &mut [f64],
) {
    let (mass, to_low, to_high) = (&mut mass[..n], &mut to_low[..n], &mut to_high[..n]);
    let (tang, iso_low, iso_high) = (&mut tang[..n], &mut iso_low[..n], &mut iso_high[..n]);
    for f in 0..n {
        let gn_b = 0.5 * (l.bn[f] + r.bn[f]);
        let gt_b = 0.5 * (l.bt[f] + r.bt[f]);
        let inv_cf = (1.0 + gn_b * gn_b + gt_b * gt_b).sqrt();
        let c_f = 1.0 / inv_cf;
        let alpha = 1.0 + gt_b * gt_b;
        let inv_ad = inv_d / alpha;
        let a = reconstruct::<SECOND, true>(ll, l, r, f, g, inv_d);
        let b = reconstruct::<SECOND, false>(l, r, rr, f, g, inv_d);
        let side = |c: f64, s: &Recon| Side {
            h: c * s.h * inv_cf,
            z: (s.eta - c * s.h) * inv_cf,
            un: s.un,
            ut: s.ut,
        };
        let fl = hydrostatic_hll(side(l.c[f], &a), side(r.c[f], &b), g * c_f * alpha);
        mass[f] = fl.mass;
        to_low[f] = -fl.mom_l * inv_d + a.half_source;
        to_high[f] = fl.mom_r * inv_d + b.half_source;
        tang[f] = fl.tang * inv_d;
        iso_low[f] = -fl.pres_l * inv_ad + a.half_iso;
        iso_high[f] = fl.pres_r * inv_ad + b.half_iso;
    }
}

/// The update's buffers of a row: per cell, [wave bound, speed, and H, qx, qy before
/// friction, the driving slope, the speed before the step].
pub(crate) type Work = [Vec<f64>; 7];

/// Constants of a stage.
pub(crate) struct Consts {
    g: f64,
    dt: f64,
    inv_dx: f64,
    inv_dy: f64,
    inv_2dx: f64,
    inv_2dy: f64,
    rule: Rule,
    speed_max: f64,
    curvature: bool,
    /// J = 1 − s·∇H (`Jacobian::Paper`) instead of 1 − ∇·(sH).
    paper: bool,
}

impl Kernel<'_> {
    fn sweep_consts(&self) -> Consts {
        Consts {
            g: self.stage.ph.g,
            dt: self.stage.dt,
            inv_dx: 1.0 / self.stage.grid.dx,
            inv_dy: 1.0 / self.stage.grid.dy,
            inv_2dx: 0.5 / self.stage.grid.dx,
            inv_2dy: 0.5 / self.stage.grid.dy,
            rule: self.stage.ph.rule(),
            speed_max: self.stage.speed_max,
            curvature: self.stage.ph.curvature,
            paper: self.stage.ph.readings.jacobian == Jacobian::Paper,
        }
    }

    /// Whether the face of stencil `s` (both cells at rest), a `wall` or not, is held:
    /// `reference::Kernel::face`'s static test (`hold::curved_face_held`), its tangential
    /// parts from the centred differences across the face (in Y for X faces, in X for Y
    /// faces; none for X faces in 1D).
    #[inline(always)]
    fn held<const TWO_D: bool, const ALONG_X: bool>(
        &self,
        k: &Consts,
        wall: Wall,
        s: &Stencil<RowView<'_>, ALONG_X>,
    ) -> bool {
        let ((l, pl), (r, pr)) = (s.at(0, 0), s.at(1, 0));
        let (inv_d, sn) = if ALONG_X {
            (k.inv_dx, (l.sx[pl], r.sx[pr]))
        } else {
            (k.inv_dy, (l.sy[pl], r.sy[pr]))
        };
        let pick = |row: &RowView<'_>, p: usize| {
            if ALONG_X {
                (row.bx[p], row.by[p])
            } else {
                (row.by[p], row.bx[p])
            }
        };
        // (∂_t η, J's tangential part ∂_t(s_t H) or s_t ∂_t H) at cell n, centred across.
        let tangential = |n: isize| {
            if !TWO_D && ALONG_X {
                return (0.0, 0.0);
            }
            let ((c, p), (m, pm), (a, pa)) = (s.at(n, 0), s.at(n, -1), s.at(n, 1));
            // s's tangential component, and 1/(2 d) across.
            let st = |row: &RowView<'_>, p: usize| if ALONG_X { row.sy[p] } else { row.sx[p] };
            let inv = if ALONG_X { k.inv_2dy } else { k.inv_2dx };
            let e = c.eta[p];
            (
                (eta_seen(a.eta[pa], a.h[pa], e) - eta_seen(m.eta[pm], m.h[pm], e)) * inv,
                j_part(
                    k.paper,
                    st(c, p),
                    (st(m, pm), m.h[pm]),
                    (st(a, pa), a.h[pa]),
                ) * inv,
            )
        };
        let ((bnl, btl), (bnr, btr)) = (pick(l, pl), pick(r, pr));
        let gn_b = 0.5 * (bnl + bnr);
        let gt_b = 0.5 * (btl + btr);
        let inv_cf = (1.0 + gn_b * gn_b + gt_b * gt_b).sqrt();
        let c_f = 1.0 / inv_cf;
        let (sn_f, st_f) = (gn_b * c_f, gt_b * c_f);
        let (el, hl) = tangential(0);
        let (er, hr) = tangential(1);
        let g_n = (r.eta[pr] - l.eta[pl]) * inv_d;
        let g_t = 0.5 * (el + er);
        let slope = driving_slope(c_f, sn_f, st_f, g_n, g_t);
        let s_at = 0.5 * (sn.0 + sn.1);
        let jac =
            1.0 - j_part(k.paper, s_at, (sn.0, l.h[pl]), (sn.1, r.h[pr])) * inv_d - 0.5 * (hl + hr);
        let cone = Cone::at(&self.stage, 0.5 * (l.h[pl] + r.h[pr]));
        let inv_dt = if !TWO_D {
            0.0
        } else if ALONG_X {
            k.inv_dy
        } else {
            k.inv_dx
        };
        let face = FaceSlope {
            slope,
            j: jac,
            j_b: 1.0,
        };
        let allowance = round_off_allowance(l.eta[pl], r.eta[pr], inv_d, inv_dt);
        hold::curved_face_held(&cone, wall, face, allowance)
    }
}

/// The general model's kernel with its padded bed geometry: what the sweep driver runs.
pub(crate) struct Swept<'a> {
    pub k: &'a Kernel<'a>,
    pub padded: &'a PaddedTopo,
}

impl Rows for Swept<'_> {
    type Row = Padded;
    type Faces = Faces;
    type Work = Work;
    type Consts = Consts;
    type View<'a>
        = [RowView<'a>; RING]
    where
        Self: 'a;

    #[inline(always)]
    fn stage(&self) -> &Stage<'_> {
        &self.k.stage
    }

    #[inline(always)]
    fn consts(&self) -> Consts {
        self.k.sweep_consts()
    }

    #[inline(always)]
    fn gather<const TWO_D: bool>(&self, r: isize, row: &mut Padded) {
        row.gather::<TWO_D>(self.k, r, self.padded);
    }

    #[inline(always)]
    fn view<'a>(&'a self, rows: &'a [Padded; RING]) -> [RowView<'a>; RING] {
        views(rows, self.padded)
    }

    #[inline(always)]
    fn wet(row: &Padded) -> Span {
        row.wet
    }

    #[inline(always)]
    fn thickness<'a>(row: &'a Padded) -> impl Fn(usize) -> f64 + 'a {
        let h: &[f64] = &row.h;
        move |i| h[i + G]
    }

    /// J = 1 − ∇·(sH) is 1 where nothing is wet around.
    #[inline(always)]
    fn rest_jacobian<'a>(_: &'a Consts, _: &'a Padded) -> impl Fn(usize) -> f64 + 'a {
        |_| 1.0
    }

    /// The faces `at`, X or Y (`FaceRow`): fluxes (`faces`), held faces between two cells
    /// at rest cleared; returns the outflow rate through the domain's sides.
    #[inline(always)]
    fn faces<const TWO_D: bool, const SECOND: bool, const ALONG_X: bool>(
        &self,
        k: &Consts,
        at: &FaceRow<ALONG_X>,
        rows: &[RowView<'_>; RING],
        out: &mut Faces,
    ) -> f64 {
        out.resize(at.count);
        let n = at.faces.len();
        if n == 0 {
            return 0.0;
        }
        let inv_d = if ALONG_X { k.inv_dx } else { k.inv_dy };
        let lanes = at.lanes::<SECOND, _>(|r, p| Lane::of(&rows[slot(r)], p, n, ALONG_X));
        faces::<SECOND>(n, lanes, k.g, inv_d, out, at.faces.lo);
        let near = at.near(rows);
        for (f, s) in at.resting(&near) {
            let ((l, pl), (r, pr)) = (s.at(0, 0), s.at(1, 0));
            // A wall holds unless its ghost's bed rises (continued beyond an upslope wall).
            let wall = Wall::of(at.on_wall(f), l.b[pl] != r.b[pr]);
            if self.k.held::<TWO_D, ALONG_X>(k, wall, &s) {
                out.clear(f);
            }
        }
        // A wall whose ghost continues the bed passes no mass and no tangential momentum.
        for f in at.wall_faces() {
            let s = at.stencil(&near, f);
            let ((l, pl), (r, pr)) = (s.at(0, 0), s.at(1, 0));
            if l.b[pl] != r.b[pr] {
                out.mass[f] = 0.0;
                out.tang[f] = 0.0;
            }
        }
        let len = match (ALONG_X, TWO_D) {
            (true, true) => self.k.stage.grid.dy,
            (true, false) => 1.0,
            (false, _) => self.k.stage.grid.dx,
        };
        at.outflow(&out.mass, len)
    }

    /// Row `j`'s update (`reference::Kernel::update_row`) over `cells`; the other cells stay
    /// dry and at rest.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update<const TWO_D: bool, M: Fn(f64, f64) -> (f64, f64)>(
        &self,
        k: &Consts,
        j: usize,
        cells: Span,
        rows: &[RowView<'_>; RING],
        xf: &Faces,
        yf: &[Faces; 2],
        out: RowOut,
        wave: &mut Work,
        mu_of: M,
        st: &mut Stats,
    ) {
        let nx = self.k.stage.grid.nx;
        let ji = j as isize;
        let row = &rows[slot(ji)];
        let RowOut {
            h: oh,
            qx: oqx,
            qy: oqy,
            j: oj,
            c: oc,
            moving: om,
        } = out;
        let (lo, hi) = (cells.lo, cells.hi);
        let n = hi - lo;
        let (below, above) = if TWO_D {
            (&rows[slot(ji - 1)], &rows[slot(ji + 1)])
        } else {
            (row, row)
        };
        for w in wave.iter_mut() {
            w.resize(nx, 0.0);
        }
        let [wa, ws, th, tqx, tqy, tsl, tsp] = wave;
        let t = self.k.topo;
        let base = j * nx + lo;
        let ny_ = if TWO_D { n } else { 0 };
        let (low, high) = (&yf[0], &yf[1]);
        let inp = CellsIn {
            x_mass: &xf.mass[lo..lo + n + 1],
            x_to_low: &xf.to_low[lo..lo + n + 1],
            x_to_high: &xf.to_high[lo..lo + n + 1],
            x_tang: &xf.tang[lo..lo + n + 1],
            x_iso_low: &xf.iso_low[lo..lo + n + 1],
            x_iso_high: &xf.iso_high[lo..lo + n + 1],
            below_mass: sub::<TWO_D>(&low.mass, lo, ny_),
            below_to_high: sub::<TWO_D>(&low.to_high, lo, ny_),
            below_tang: sub::<TWO_D>(&low.tang, lo, ny_),
            below_iso_high: sub::<TWO_D>(&low.iso_high, lo, ny_),
            above_mass: sub::<TWO_D>(&high.mass, lo, ny_),
            above_to_low: sub::<TWO_D>(&high.to_low, lo, ny_),
            above_tang: sub::<TWO_D>(&high.tang, lo, ny_),
            above_iso_low: sub::<TWO_D>(&high.iso_low, lo, ny_),
            h: &row.h[lo..lo + n + 2 * G],
            qx: &row.qx[lo..lo + n + 2 * G],
            qy: &row.qy[lo..lo + n + 2 * G],
            sx: &row.sx[lo..lo + n + 2 * G],
            sxh: &row.sxh[lo..lo + n + 2 * G],
            sy: &row.sy[lo..lo + n + 2 * G],
            c: &row.c[lo..lo + n + 2 * G],
            bx: &row.bx[lo..lo + n + 2 * G],
            by: &row.by[lo..lo + n + 2 * G],
            eta: &row.eta[lo..lo + n + 2 * G],
            u: &row.u[lo..lo + n + 2 * G],
            v: &row.v[lo..lo + n + 2 * G],
            below_h: &below.h[lo..lo + n + 2 * G],
            below_sy: &below.sy[lo..lo + n + 2 * G],
            below_eta: &below.eta[lo..lo + n + 2 * G],
            above_h: &above.h[lo..lo + n + 2 * G],
            above_sy: &above.sy[lo..lo + n + 2 * G],
            above_eta: &above.eta[lo..lo + n + 2 * G],
            hxx: &t.hxx[base..base + n],
            hxy: &t.hxy[base..base + n],
            hyy: &t.hyy[base..base + n],
        };
        let oqy = if TWO_D { &mut oqy[lo..hi] } else { oqy };
        let (oh, oqx, oj, oc) = (
            &mut oh[lo..hi],
            &mut oqx[lo..hi],
            &mut oj[lo..hi],
            &mut oc[lo..hi],
        );
        let (om, wa_, ws_) = (&mut om[lo..hi], &mut wa[lo..hi], &mut ws[lo..hi]);
        let tmp = [
            &mut th[lo..hi],
            &mut tqx[lo..hi],
            &mut tqy[lo..hi],
            &mut tsl[lo..hi],
            &mut tsp[lo..hi],
        ];
        let negative = match self.k.stage.needs {
            Needs::BoundAndSpeed => update_cells::<TWO_D, M, NEED_ALL>(
                k, &inp, oh, oqx, oqy, oj, oc, om, wa_, ws_, tmp, mu_of,
            ),
            Needs::Speed => update_cells::<TWO_D, M, NEED_SPEED>(
                k, &inp, oh, oqx, oqy, oj, oc, om, wa_, ws_, tmp, mu_of,
            ),
            Needs::Nothing => update_cells::<TWO_D, M, NEED_NOTHING>(
                k, &inp, oh, oqx, oqy, oj, oc, om, wa_, ws_, tmp, mu_of,
            ),
        };
        st.negative |= negative;
        st.take_bounds(self.k.stage.needs, &wa[lo..hi], &ws[lo..hi]);
    }
}

/// `a[lo..lo + n]` in 2D, nothing in 1D (where the Y faces are not used).
#[inline(always)]
fn sub<const TWO_D: bool>(a: &[f64], lo: usize, n: usize) -> &[f64] {
    if TWO_D { &a[lo..lo + n] } else { &[] }
}

/// What `update_cells` reads, from the first active cell on: the X faces (n + 1), the Y
/// faces below and above (n, 2D only), the padded cells of the row and of the rows below
/// and above, and 𝓗 of the cells; named as `rp::sweep::CellsIn` names the same things.
struct CellsIn<'a> {
    /// X faces lo..=hi of the row (`Faces`): mass flux, what the low and the high cell
    /// receive, tangential flux, and the isotropic pressure parts to each side. Cell i reads
    /// faces i (its low face, as the high side) and i + 1 (its high face, as the low side).
    x_mass: &'a [f64],
    x_to_low: &'a [f64],
    x_to_high: &'a [f64],
    x_tang: &'a [f64],
    x_iso_low: &'a [f64],
    x_iso_high: &'a [f64],
    /// The Y faces below the row (it is their high side) and above it (their low side), one
    /// per column; empty in 1D.
    below_mass: &'a [f64],
    below_to_high: &'a [f64],
    below_tang: &'a [f64],
    below_iso_high: &'a [f64],
    above_mass: &'a [f64],
    above_to_low: &'a [f64],
    above_tang: &'a [f64],
    above_iso_low: &'a [f64],
    /// The row's padded cells (padded index p = i + G) and its bed geometry.
    h: &'a [f64],
    qx: &'a [f64],
    qy: &'a [f64],
    sx: &'a [f64],
    sxh: &'a [f64],
    sy: &'a [f64],
    c: &'a [f64],
    bx: &'a [f64],
    by: &'a [f64],
    eta: &'a [f64],
    u: &'a [f64],
    v: &'a [f64],
    /// H, s_Y and η of the padded rows below and above (J's and the slope's Y differences).
    below_h: &'a [f64],
    below_sy: &'a [f64],
    below_eta: &'a [f64],
    above_h: &'a [f64],
    above_sy: &'a [f64],
    above_eta: &'a [f64],
    /// 𝓗 of the row's cells.
    hxx: &'a [f64],
    hxy: &'a [f64],
    hyy: &'a [f64],
}

/// The update of `n` cells, branch-free (`reference::Kernel::update_row`, operation for
/// operation). Outputs [H, qx, qy, J, C], the moving flags, and [wave bound, speed] as far
/// as `NEED` asks (`Needs`); `tmp` holds [H, qx, qy before friction, driving slope, old
/// speed] between the passes.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn update_cells<const TWO_D: bool, M: Fn(f64, f64) -> (f64, f64), const NEED: u8>(
    k: &Consts,
    inp: &CellsIn,
    // Separate `&mut` parameters (see `face_loop`): the loop vectorises without run-time
    // overlap checks.
    oh: &mut [f64],
    oqx: &mut [f64],
    oqy: &mut [f64],
    oj: &mut [f64],
    oc: &mut [f64],
    om: &mut [u8],
    wa: &mut [f64],
    ws: &mut [f64],
    tmp: [&mut [f64]; 5],
    mu_of: M,
) -> bool {
    let n = oh.len();
    let w = n + 2 * G;
    let ny_ = if TWO_D { n } else { 0 };
    let (x_mass, x_to_low, x_to_high, x_tang, x_iso_low, x_iso_high) = (
        &inp.x_mass[..n + 1],
        &inp.x_to_low[..n + 1],
        &inp.x_to_high[..n + 1],
        &inp.x_tang[..n + 1],
        &inp.x_iso_low[..n + 1],
        &inp.x_iso_high[..n + 1],
    );
    let (below_mass, below_to_high, below_tang, below_iso_high) = (
        &inp.below_mass[..ny_],
        &inp.below_to_high[..ny_],
        &inp.below_tang[..ny_],
        &inp.below_iso_high[..ny_],
    );
    let (above_mass, above_to_low, above_tang, above_iso_low) = (
        &inp.above_mass[..ny_],
        &inp.above_to_low[..ny_],
        &inp.above_tang[..ny_],
        &inp.above_iso_low[..ny_],
    );
    let sxh0 = &inp.sxh[..w];
    let (h0, qx0, qy0, sx0, sy0, c0) = (
        &inp.h[..w],
        &inp.qx[..w],
        &inp.qy[..w],
        &inp.sx[..w],
        &inp.sy[..w],
        &inp.c[..w],
    );
    let (bx0, by0, eta0, u0s, v0s) = (
        &inp.bx[..w],
        &inp.by[..w],
        &inp.eta[..w],
        &inp.u[..w],
        &inp.v[..w],
    );
    let (below_h, below_sy, below_eta, above_h, above_sy, above_eta) = (
        &inp.below_h[..w],
        &inp.below_sy[..w],
        &inp.below_eta[..w],
        &inp.above_h[..w],
        &inp.above_sy[..w],
        &inp.above_eta[..w],
    );
    let (hxx, hxy, hyy) = (&inp.hxx[..n], &inp.hxy[..n], &inp.hyy[..n]);
    let (oqx, oj, oc, om, wa, ws) = (
        &mut oqx[..n],
        &mut oj[..n],
        &mut oc[..n],
        &mut om[..n],
        &mut wa[..n],
        &mut ws[..n],
    );
    let oqy = if TWO_D { &mut oqy[..n] } else { oqy };
    let (g, dt) = (k.g, k.dt);
    let [th, tqx, tqy, tsl, tsp] = tmp;
    let (th, tqx, tqy) = (&mut th[..n], &mut tqx[..n], &mut tqy[..n]);
    let (tsl, tsp) = (&mut tsl[..n], &mut tsp[..n]);
    let mut negative = 0u32;
    // Two passes over the row, so that each loop reads few enough streams for LLVM to
    // vectorise it: the residual and the curvature acceleration, then the friction.
    for i in 0..n {
        let p = i + G;
        let (h, qx, qy, sx, sy, c) = (h0[p], qx0[p], qy0[p], sx0[p], sy0[p], c0[p]);
        // This cell is the right side of its low face and the left side of its high face.
        let mut rm = x_mass[i] * k.inv_dx - x_mass[i + 1] * k.inv_dx;
        let mut rx = x_to_high[i] + x_to_low[i + 1];
        let mut ry = x_tang[i] - x_tang[i + 1];
        let pix = x_iso_high[i] + x_iso_low[i + 1];
        if TWO_D {
            rm += below_mass[i] * k.inv_dy - above_mass[i] * k.inv_dy;
            ry += below_to_high[i] + above_to_low[i];
            rx += below_tang[i] - above_tang[i];
            let piy = below_iso_high[i] + above_iso_low[i];
            let off = -sx * sy / (c * c);
            rx += off * piy;
            ry += off * pix;
        }
        let hn0 = h + dt * c * rm;
        let round_off = (hn0 < 0.0) & (hn0 > -1e-13 * h.max(1e-3));
        negative += ((hn0 < 0.0) & !round_off) as u32;
        let hn = if round_off { 0.0 } else { hn0 };
        let (u0, v0) = (u0s[p], v0s[p]);
        let mut qxs = qx + dt * c * rx;
        let mut qys = if TWO_D { qy + dt * c * ry } else { 0.0 };
        if TWO_D {
            let (ax, ay) = curvature_acceleration((sx, sy), c, (hxx[i], hxy[i], hyy[i]), (u0, v0));
            let wet0 = h > H_DRY;
            qxs = if wet0 { qxs + dt * h * ax } else { qxs };
            qys = if wet0 { qys + dt * h * ay } else { qys };
        }
        th[i] = hn;
        tqx[i] = qxs;
        tqy[i] = qys;
    }
    // Then J, the driving slope and the speed before the step.
    for i in 0..n {
        let p = i + G;
        let (h, qx, qy, sx, sy, c) = (h0[p], qx0[p], qy0[p], sx0[p], sy0[p], c0[p]);
        let dsh = if k.paper {
            sx * (h0[p + 1] - h0[p - 1])
        } else {
            sxh0[p + 1] - sxh0[p - 1]
        };
        let mut jac = 1.0 - dsh * k.inv_2dx;
        let gx = (eta0[p + 1] - eta0[p - 1]) * k.inv_2dx;
        let mut gy = 0.0;
        if TWO_D {
            jac -= j_part(
                k.paper,
                sy,
                (below_sy[p], below_h[p]),
                (above_sy[p], above_h[p]),
            ) * k.inv_2dy;
            gy = (above_eta[p] - below_eta[p]) * k.inv_2dy;
        }
        oj[i] = jac;
        tsl[i] = driving_slope(c, sx, sy, gx, gy);
        tsp[i] = if h > H_DRY {
            topo_norm(c, sx, sy, qx, qy) * (1.0 / h)
        } else {
            0.0
        };
    }
    // Then the friction.
    for i in 0..n {
        let p = i + G;
        let (sx, sy, c) = (sx0[p], sy0[p], c0[p]);
        let (hn, qxs, qys) = (th[i], tqx[i], tqy[i]);
        let (u0, v0) = (u0s[p], v0s[p]);
        let (jac, speed_old) = (oj[i], tsp[i]);
        let wet = hn > H_DRY;
        let (mu, rate) = mu_of(hn, speed_old);
        let corr = k.rule.factor(&Local {
            j: jac,
            j_b: 1.0,
            slope: tsl[i],
            mu,
            speed: speed_old,
            speed_max: k.speed_max,
        });
        let uhu = hxx[i] * u0 * u0 + 2.0 * hxy[i] * u0 * v0 + hyy[i] * v0 * v0;
        let curv = if k.curvature {
            pressure_factor(uhu, g, c)
        } else {
            1.0
        };
        let qn = topo_norm(c, sx, sy, qxs, qys);
        // Linearly implicit where friction grows with speed (`solver::rp`, "Friction").
        let cap = dt * (mu - rate * speed_old) * corr * g * c * hn * curv;
        let f = (1.0 - cap / qn) / (1.0 + dt * corr * g * c * curv * rate);
        let keep = wet & (qn > cap);
        let nqx = if keep { qxs * f } else { 0.0 };
        let nqy = if keep { qys * f } else { 0.0 };
        oh[i] = hn;
        oqx[i] = nqx;
        if TWO_D {
            oqy[i] = nqy;
        }
        oc[i] = if wet { corr } else { 1.0 };
        // Moving: momentum, or a thickness that changed (mass crossed a face).
        om[i] = ((nqx != 0.0) | (nqy != 0.0) | (hn != h0[p])) as u8;
    }
    if NEED == NEED_NOTHING {
        return negative > 0;
    }
    // Last, the wave bound and speed of the new state (with NEED_SPEED the bound is not
    // stored, and its square roots are not computed).
    for i in 0..n {
        let p = i + G;
        let (hn, nqx) = (oh[i], oqx[i]);
        // In 1D the momentum across is 0 (its sign does not enter the bound).
        let nqy = if TWO_D { oqy[i] } else { 0.0 };
        let wet = hn > H_DRY;
        let geo = [c0[p], sx0[p], sy0[p], bx0[p], by0[p]];
        let (a, speed) = wet_bound::<TWO_D>(g, k.inv_dx, k.inv_dy, geo, hn, nqx, nqy);
        if NEED == NEED_ALL {
            wa[i] = if wet { a } else { 0.0 };
        }
        ws[i] = if wet { speed } else { 0.0 };
    }
    negative > 0
}
