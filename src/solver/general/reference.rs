//! The general-topography scheme of `solver::general` written face by face: each face
//! computed from the cells around it, fetched through the boundaries one by one, then each
//! row updated from its faces. The plain reference of the sweep (`general::sweep`), which
//! must give the same results bit for bit (`Solver::set_reference_kernel`,
//! `tests/topography.rs`).

use rayon::prelude::*;

use super::{
    Kernel, cell_bound, driving_slope, eta_seen, j_part, round_off_allowance, topo_norm,
    wall_ghost_bed,
};
use crate::physics::correction::Local;
use crate::physics::readings::Jacobian;
use crate::physics::topography::{curvature_acceleration, pressure_factor};
use crate::solver::H_DRY;
use crate::solver::flux::{Side, hydrostatic_hll, minmod};
use crate::solver::grid::{Boundary, map};
use crate::solver::hold::{self, Cone, FaceSlope, Wall};
use crate::solver::stage::{Out, Stats};
use crate::solver::sweep::{RowOut, Span, rest_outside, wet_span};

/// What a face gives its cells, per unit horizontal area: [mass flux (L −, R +), normal
/// momentum to L, to R, tangential flux (L −, R +), isotropic pressure to L, to R].
pub(crate) type FaceOut = [f64; 6];

#[derive(Clone, Copy, Debug)]
struct GCell {
    h: f64,
    qx: f64,
    qy: f64,
    b: f64,
    sx: f64,
    sy: f64,
    c: f64,
    /// ∇B.
    bx: f64,
    by: f64,
}

impl GCell {
    #[inline]
    fn eta(&self) -> f64 {
        self.c * self.h + self.b
    }
    #[inline]
    fn vel(&self) -> (f64, f64) {
        if self.h > H_DRY {
            let inv = 1.0 / self.h;
            (self.qx * inv, self.qy * inv)
        } else {
            (0.0, 0.0)
        }
    }
    #[inline]
    fn at_rest(&self) -> bool {
        self.qx == 0.0 && self.qy == 0.0
    }
}

/// A cell's two reconstructed face states along one direction and half its in-cell sources.
#[derive(Clone, Copy, Debug)]
struct Recon {
    /// (H, η, u_n, u_t) at the low and high faces.
    minus: (f64, f64, f64, f64),
    plus: (f64, f64, f64, f64),
    half_source: f64,
    half_iso: f64,
}

impl Kernel<'_> {
    #[inline(always)]
    fn cell<const TWO_D: bool>(&self, i: isize, j: isize) -> GCell {
        let g = self.stage.grid;
        let (ii, wx) = map(g.nx, self.stage.bc.x_min, self.stage.bc.x_max, i);
        let (jj, wy) = if TWO_D {
            map(g.ny, self.stage.bc.y_min, self.stage.bc.y_max, j)
        } else {
            (0, false)
        };
        let k = jj * g.nx + ii;
        let (s, t) = (self.stage.input, self.topo);
        let mut c = GCell {
            h: s.h[k],
            qx: s.qx[k],
            qy: if TWO_D { s.qy[k] } else { 0.0 },
            b: t.b[k],
            sx: t.sx[k],
            sy: if TWO_D { t.sy[k] } else { 0.0 },
            c: t.c[k],
            bx: t.bx[k],
            by: if TWO_D { t.by[k] } else { 0.0 },
        };
        // The bed beyond an upslope wall is continued (`wall_ghost_bed`), in X first (so in
        // the corners too), in Y where the X index is a cell's.
        let (nx, ny) = (g.nx as isize, g.ny as isize);
        if wx {
            let (high, m) = if i >= nx {
                (true, i - nx + 1)
            } else {
                (false, -i)
            };
            let ke = jj * g.nx + if high { g.nx - 1 } else { 0 };
            if let Some(v) = wall_ghost_bed(t.b[ke], t.bx[ke], m as usize, g.dx, high) {
                c.b = v;
            }
        } else if wy {
            let (high, m) = if j >= ny {
                (true, j - ny + 1)
            } else {
                (false, -j)
            };
            let ke = if high { (g.ny - 1) * g.nx } else { 0 } + ii;
            if let Some(v) = wall_ghost_bed(t.b[ke], t.by[ke], m as usize, g.dy, high) {
                c.b = v;
            }
        }
        if wx {
            c.qx = -c.qx;
        }
        if wy {
            c.qy = -c.qy;
        }
        c
    }

    /// The neighbour of (i, j) at offset `o` along the direction (X when `along_x`).
    #[inline(always)]
    fn nb<const TWO_D: bool>(&self, along_x: bool, i: isize, j: isize, o: isize) -> GCell {
        if along_x {
            self.cell::<TWO_D>(i + o, j)
        } else {
            self.cell::<TWO_D>(i, j + o)
        }
    }

    #[inline(always)]
    fn recon(&self, m: GCell, c: GCell, p: GCell, along_x: bool, d: f64) -> Recon {
        let (u, v) = c.vel();
        let (un, ut) = if along_x { (u, v) } else { (v, u) };
        if !self.stage.second || c.h <= H_DRY {
            let s = (c.h, c.eta(), un, ut);
            return Recon {
                minus: s,
                plus: s,
                half_source: 0.0,
                half_iso: 0.0,
            };
        }
        let (um, vm) = m.vel();
        let (up, vp) = p.vel();
        let (unm, utm, unp, utp) = if along_x {
            (um, vm, up, vp)
        } else {
            (vm, um, vp, up)
        };
        let sh = minmod(c.h - m.h, p.h - c.h);
        let se = minmod(c.eta() - m.eta(), p.eta() - c.eta());
        let sun = minmod(un - unm, unp - un);
        let sut = minmod(ut - utm, utp - ut);
        // α = (1 − s_n²)/c² = 1 + (∂_t B)², as at the faces.
        let bt = if along_x { c.by } else { c.bx };
        let alpha = 1.0 + bt * bt;
        let iso = -0.5 * self.stage.ph.g * c.h * se * (1.0 / d);
        Recon {
            minus: (
                c.h - 0.5 * sh,
                c.eta() - 0.5 * se,
                un - 0.5 * sun,
                ut - 0.5 * sut,
            ),
            plus: (
                c.h + 0.5 * sh,
                c.eta() + 0.5 * se,
                un + 0.5 * sun,
                ut + 0.5 * sut,
            ),
            half_source: alpha * iso,
            half_iso: iso,
        }
    }

    /// Centred tangential differences at (i, j): (∂_t η, J's tangential part ∂_t(s_t H), or
    /// s_t ∂_t H under `Jacobian::Paper`).
    #[inline]
    fn tangential<const TWO_D: bool>(&self, along_x: bool, i: isize, j: isize) -> (f64, f64) {
        if !TWO_D {
            return (0.0, 0.0);
        }
        let (a, b) = (
            self.nb::<TWO_D>(!along_x, i, j, 1),
            self.nb::<TWO_D>(!along_x, i, j, -1),
        );
        let c = self.cell::<TWO_D>(i, j);
        let e = c.eta();
        let paper = self.stage.ph.readings.jacobian == Jacobian::Paper;
        let d = if along_x {
            self.stage.grid.dy
        } else {
            self.stage.grid.dx
        };
        let st = |c: &GCell| if along_x { c.sy } else { c.sx };
        (
            (eta_seen(a.eta(), a.h, e) - eta_seen(b.eta(), b.h, e)) * (0.5 / d),
            j_part(paper, st(&c), (st(&b), b.h), (st(&a), a.h)) * (0.5 / d),
        )
    }

    /// The face between cell `l` = (i, j) and its neighbour at +1 along the direction.
    /// Returns what it gives (see [`FaceOut`]) and its mass flux × face length.
    #[inline(always)]
    fn face<const TWO_D: bool>(
        &self,
        along_x: bool,
        i: isize,
        j: isize,
        wall: bool,
        [lm, cl, cr, rp]: [GCell; 4],
    ) -> (FaceOut, f64) {
        if cl.h <= 0.0 && cr.h <= 0.0 {
            return ([0.0; 6], 0.0);
        }
        let (d, len) = if along_x {
            (
                self.stage.grid.dx,
                if TWO_D { self.stage.grid.dy } else { 1.0 },
            )
        } else {
            (self.stage.grid.dy, self.stage.grid.dx)
        };
        let sn = |c: &GCell| if along_x { c.sx } else { c.sy };
        // The face's normal from the mean bed gradient ∇B of its two cells, so that s_f and
        // c_f are those of one unit normal, and α_f = (1 − s_n,f²)/c_f² = 1 + (∂_t B)_f²
        // (exactly 1 in 1D).
        let pick = |c: &GCell| if along_x { (c.bx, c.by) } else { (c.by, c.bx) };
        let ((bnl, btl), (bnr, btr)) = (pick(&cl), pick(&cr));
        let gn_b = 0.5 * (bnl + bnr);
        let gt_b = 0.5 * (btl + btr);
        let inv_cf = (1.0 + gn_b * gn_b + gt_b * gt_b).sqrt();
        let c_f = 1.0 / inv_cf;
        let inv_d = 1.0 / d;
        let (sn_f, st_f) = (gn_b * c_f, gt_b * c_f);
        let alpha = 1.0 + gt_b * gt_b;
        let inv_ad = inv_d / alpha;
        if cl.at_rest() && cr.at_rest() {
            // A wall holds unless its ghost's bed rises (continued beyond an upslope wall).
            let side = Wall::of(wall, cl.b != cr.b);
            let held = {
                let (el, hl) = self.tangential::<TWO_D>(along_x, i, j);
                let (i2, j2) = if along_x { (i + 1, j) } else { (i, j + 1) };
                let (er, hr) = self.tangential::<TWO_D>(along_x, i2, j2);
                let g_n = (cr.eta() - cl.eta()) * inv_d;
                let g_t = 0.5 * (el + er);
                let slope = driving_slope(c_f, sn_f, st_f, g_n, g_t);
                let paper = self.stage.ph.readings.jacobian == Jacobian::Paper;
                let s_at = 0.5 * (sn(&cl) + sn(&cr));
                let jac = 1.0
                    - j_part(paper, s_at, (sn(&cl), cl.h), (sn(&cr), cr.h)) * inv_d
                    - 0.5 * (hl + hr);
                let cone = Cone::at(&self.stage, 0.5 * (cl.h + cr.h));
                let g = self.stage.grid;
                let inv_dt = if !TWO_D {
                    0.0
                } else if along_x {
                    1.0 / g.dy
                } else {
                    1.0 / g.dx
                };
                let face = FaceSlope {
                    slope,
                    j: jac,
                    j_b: 1.0,
                };
                let allowance = round_off_allowance(cl.eta(), cr.eta(), inv_d, inv_dt);
                hold::curved_face_held(&cone, side, face, allowance)
            };
            if held {
                return ([0.0; 6], 0.0);
            }
        }
        let lrec = self.recon(lm, cl, cr, along_x, d);
        let rrec = self.recon(cl, cr, rp, along_x, d);
        let side = |c: &GCell, (h, eta, un, ut): (f64, f64, f64, f64)| Side {
            h: c.c * h * inv_cf,
            z: (eta - c.c * h) * inv_cf,
            un,
            ut,
        };
        let fl = hydrostatic_hll(
            side(&cl, lrec.plus),
            side(&cr, rrec.minus),
            self.stage.ph.g * c_f * alpha,
        );
        // A wall whose ghost continues the bed passes no mass and no tangential momentum.
        let (mass, tang) = if wall && cl.b != cr.b {
            (0.0, 0.0)
        } else {
            (fl.mass, fl.tang)
        };
        (
            [
                mass * inv_d,
                -fl.mom_l * inv_d + lrec.half_source,
                fl.mom_r * inv_d + rrec.half_source,
                tang * inv_d,
                -fl.pres_l * inv_ad + lrec.half_iso,
                fl.pres_r * inv_ad + rrec.half_iso,
            ],
            mass * len,
        )
    }

    /// The X faces of row j that touch its cells `cells` (faces cells.lo..=cells.hi; the
    /// others have two dry sides); returns the outflow rate through X sides.
    fn x_faces<const TWO_D: bool>(&self, j: usize, cells: Span, out: &mut [FaceOut]) -> f64 {
        let nx = self.stage.grid.nx;
        let jj = j as isize;
        let mut outflow = 0.0;
        if cells.is_empty() {
            return 0.0;
        }
        // A window of four cells slides along the row: each is fetched once.
        let f0 = cells.lo as isize;
        let mut w = [
            self.cell::<TWO_D>(f0 - 2, jj),
            self.cell::<TWO_D>(f0 - 1, jj),
            self.cell::<TWO_D>(f0, jj),
            self.cell::<TWO_D>(f0 + 1, jj),
        ];
        for (f, o) in out.iter_mut().enumerate().take(cells.hi + 1).skip(cells.lo) {
            let wall = (f == 0 && self.stage.bc.x_min == Boundary::Wall)
                || (f == nx && self.stage.bc.x_max == Boundary::Wall);
            if f > cells.lo {
                w = [w[1], w[2], w[3], self.cell::<TWO_D>(f as isize + 1, jj)];
            }
            let (v, q) = self.face::<TWO_D>(true, f as isize - 1, jj, wall, w);
            *o = v;
            if f == 0 {
                outflow -= q;
            } else if f == nx {
                outflow += q;
            }
        }
        outflow
    }

    /// Y faces between rows fj − 1 and fj in columns `cols` (the others have two dry
    /// sides and are neither computed nor read); returns the outflow rate through Y sides.
    fn y_faces(&self, fj: usize, cols: Span, out: &mut [FaceOut]) -> f64 {
        let ny = self.stage.grid.ny;
        let wall = (fj == 0 && self.stage.bc.y_min == Boundary::Wall)
            || (fj == ny && self.stage.bc.y_max == Boundary::Wall);
        let mut outflow = 0.0;
        let (jl, second) = (fj as isize - 1, self.stage.second);
        for (i, o) in out.iter_mut().enumerate().take(cols.hi).skip(cols.lo) {
            let ii = i as isize;
            let (cl, cr) = (self.cell::<true>(ii, jl), self.cell::<true>(ii, jl + 1));
            let w = if second {
                [
                    self.cell::<true>(ii, jl - 1),
                    cl,
                    cr,
                    self.cell::<true>(ii, jl + 2),
                ]
            } else {
                [cl, cl, cr, cr]
            };
            let (v, q) = self.face::<true>(false, ii, jl, wall, w);
            *o = v;
            if fj == 0 {
                outflow -= q;
            } else if fj == ny {
                outflow += q;
            }
        }
        outflow
    }

    /// The update of row j from its faces, with the friction projection.
    #[allow(clippy::too_many_arguments)]
    fn update_row<const TWO_D: bool>(
        &self,
        j: usize,
        cells: Span,
        // The X faces of this row (nx + 1).
        xf: &[FaceOut],
        yf: &[FaceOut],
        oh: &mut [f64],
        oqx: &mut [f64],
        oqy: &mut [f64],
        oj: &mut [f64],
        oc: &mut [f64],
        om: &mut [u8],
    ) -> Stats {
        let (nx, dt, g) = (self.stage.grid.nx, self.stage.dt, self.stage.ph.g);
        let (inv_2dx, inv_2dy) = (0.5 / self.stage.grid.dx, 0.5 / self.stage.grid.dy);
        let jj = j as isize;
        let xrow = xf;
        let mut st = Stats::default();
        // Cells that stay dry: J = 1 (no thickness around).
        rest_outside::<TWO_D>(
            cells,
            [&mut *oh, &mut *oqx, &mut *oqy, &mut *oj, &mut *oc],
            om,
            |i| self.stage.input.h[j * nx + i],
            |_| 1.0,
        );
        if cells.is_empty() {
            return st;
        }
        // The cells i − 1, i, i + 1 of the row, slid along it.
        let i0 = cells.lo as isize;
        let (mut xm, mut c) = (self.cell::<TWO_D>(i0 - 1, jj), self.cell::<TWO_D>(i0, jj));
        for i in cells.lo..cells.hi {
            let ii = i as isize;
            let k = j * nx + i;
            let xp = self.cell::<TWO_D>(ii + 1, jj);
            let (lo, hi) = (xrow[i], xrow[i + 1]);
            // This cell is the right side of its low face and the left side of its high face.
            let mut rm = lo[0] - hi[0];
            let mut rx = lo[2] + hi[1];
            let mut ry = lo[3] - hi[3];
            let pix = lo[5] + hi[4];
            if TWO_D {
                let (ylo, yhi) = (yf[j * nx + i], yf[(j + 1) * nx + i]);
                rm += ylo[0] - yhi[0];
                ry += ylo[2] + yhi[1];
                rx += ylo[3] - yhi[3];
                let piy = ylo[5] + yhi[4];
                let off = -c.sx * c.sy / (c.c * c.c);
                rx += off * piy;
                ry += off * pix;
            }
            let mut hn = c.h + dt * c.c * rm;
            if hn < 0.0 {
                if hn > -1e-13 * c.h.max(1e-3) {
                    hn = 0.0;
                } else {
                    st.negative = true;
                }
            }
            let (u0, v0) = c.vel();
            let mut qxs = c.qx + dt * c.c * rx;
            let mut qys = if TWO_D { c.qy + dt * c.c * ry } else { 0.0 };
            let t = self.topo;
            if TWO_D && c.h > H_DRY {
                let (ax, ay) = curvature_acceleration(
                    (c.sx, c.sy),
                    c.c,
                    (t.hxx[k], t.hxy[k], t.hyy[k]),
                    (u0, v0),
                );
                qxs += dt * c.h * ax;
                qys += dt * c.h * ay;
            }
            // Centred J = 1 − ∇·(sH) (1 − s·∇H under `Jacobian::Paper`) and driving slope
            // √(Gᵗ(𝓘 − ssᵗ)G)/c at the cell.
            let paper = self.stage.ph.readings.jacobian == Jacobian::Paper;
            let mut jac = 1.0 - j_part(paper, c.sx, (xm.sx, xm.h), (xp.sx, xp.h)) * inv_2dx;
            let gx = (xp.eta() - xm.eta()) * inv_2dx;
            let mut gy = 0.0;
            if TWO_D {
                let (yp, ym) = (
                    self.cell::<TWO_D>(ii, jj + 1),
                    self.cell::<TWO_D>(ii, jj - 1),
                );
                jac -= j_part(paper, c.sy, (ym.sy, ym.h), (yp.sy, yp.h)) * inv_2dy;
                gy = (yp.eta() - ym.eta()) * inv_2dy;
            }
            let (mut qx, mut qy) = (0.0, 0.0);
            let mut corr = 1.0;
            if hn > H_DRY {
                let speed_old = if c.h > H_DRY {
                    topo_norm(c.c, c.sx, c.sy, c.qx, c.qy) * (1.0 / c.h)
                } else {
                    0.0
                };
                let (mu, rate) = self.stage.coulomb_mu.map_or_else(
                    || self.stage.ph.friction.mu_and_rate(hn, speed_old, g),
                    |m| (m, 0.0),
                );
                corr = self.stage.ph.rule().factor(&Local {
                    j: jac,
                    j_b: 1.0,
                    slope: driving_slope(c.c, c.sx, c.sy, gx, gy),
                    mu,
                    speed: speed_old,
                    speed_max: self.stage.speed_max,
                });
                let curv = if self.stage.ph.curvature {
                    pressure_factor(t.quadratic(k, u0, v0), g, c.c)
                } else {
                    1.0
                };
                let qn = topo_norm(c.c, c.sx, c.sy, qxs, qys);
                // Linearly implicit where friction grows with speed (`solver::rp`).
                let cap = dt * (mu - rate * speed_old) * corr * g * c.c * hn * curv;
                if qn > cap {
                    let f = (1.0 - cap / qn) / (1.0 + dt * corr * g * c.c * curv * rate);
                    qx = qxs * f;
                    qy = qys * f;
                }
            }
            oh[i] = hn;
            oqx[i] = qx;
            if TWO_D {
                oqy[i] = qy;
            }
            oj[i] = jac;
            oc[i] = corr;
            // Moving: momentum, or a thickness that changed (mass crossed a face).
            om[i] = (qx != 0.0 || qy != 0.0 || hn != c.h) as u8;
            let (a, s) = cell_bound(self.stage.grid, &self.stage.ph, t, k, hn, qx, qy);
            st.amax = st.amax.max(a);
            st.speed_max = st.speed_max.max(s);
            (xm, c) = (c, xp);
        }
        st
    }

    /// Per row, the cells that can change in this stage: those with a wet cell (H > 0)
    /// among themselves and their four neighbours. Every face outside them has two dry
    /// sides and exchanges nothing.
    fn active_cells(&self) -> Vec<Span> {
        let (nx, ny) = (self.stage.grid.nx, self.stage.grid.ny);
        let h = &self.stage.input.h;
        let wet: Vec<Span> = h.par_chunks(nx).map(wet_span).collect();
        let periodic_x = self.stage.bc.x_min == Boundary::Periodic;
        (0..ny as isize)
            .map(|j| {
                let mut w = wet[j as usize];
                if self.stage.grid.is_2d() {
                    for o in [-1, 1] {
                        let (jj, _) = map(ny, self.stage.bc.y_min, self.stage.bc.y_max, j + o);
                        w = w.hull(wet[jj]);
                    }
                }
                if w.is_empty() {
                    Span::EMPTY
                } else if periodic_x {
                    // A wet cell at one end reaches the other end's cell.
                    Span { lo: 0, hi: nx }
                } else {
                    Span {
                        lo: w.lo.saturating_sub(1),
                        hi: (w.hi + 1).min(nx),
                    }
                }
            })
            .collect()
    }

    /// Runs the stage over the whole grid; `xf`, `yf` are face buffers kept between stages.
    pub(crate) fn run(&self, out: Out<'_>, xf: &mut Vec<FaceOut>, yf: &mut Vec<FaceOut>) -> Stats {
        let (nx, ny) = (self.stage.grid.nx, self.stage.grid.ny);
        let active = self.active_cells();
        if !self.stage.grid.is_2d() {
            xf.resize(nx + 1, [0.0; 6]);
            let outflow = self.x_faces::<false>(0, active[0], xf);
            let o = RowOut::whole_1d(out);
            let st = self.update_row::<false>(
                0,
                active[0],
                xf,
                &[],
                o.h,
                o.qx,
                o.qy,
                o.j,
                o.c,
                o.moving,
            );
            return Stats {
                outflow_rate: outflow,
                ..st
            };
        }
        yf.resize((ny + 1) * nx, [0.0; 6]);
        let y_out: f64 = yf
            .par_chunks_mut(nx)
            .enumerate()
            .map(|(fj, row)| {
                let below = if fj > 0 { active[fj - 1] } else { Span::EMPTY };
                let above = if fj < ny { active[fj] } else { Span::EMPTY };
                self.y_faces(fj, below.hull(above), row)
            })
            .sum();
        let yf: &[FaceOut] = yf;
        // The X faces of a row are computed next to its update, into a buffer per thread.
        let st = RowOut::par_chunks(out, nx)
            .enumerate()
            .map_init(
                || vec![[0.0; 6]; nx + 1],
                |xrow, (j, o)| {
                    let x_out = self.x_faces::<true>(j, active[j], xrow);
                    let RowOut {
                        h,
                        qx,
                        qy,
                        j: jv,
                        c: cv,
                        moving: mv,
                    } = o;
                    let st = self.update_row::<true>(j, active[j], xrow, yf, h, qx, qy, jv, cv, mv);
                    Stats {
                        outflow_rate: st.outflow_rate + x_out,
                        ..st
                    }
                },
            )
            .reduce(Stats::default, Stats::merge);
        Stats {
            outflow_rate: st.outflow_rate + y_out,
            ..st
        }
    }
}
