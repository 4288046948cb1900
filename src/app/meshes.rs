//! Mesh data for the topography and the granular surface, built from a solver state.
//!
//! World coordinates: x is the Cartesian horizontal abscissa, y the elevation (up) and z the
//! cross-slope Y. The bed vertex of cell (i, j) is the bed point on the normal through the
//! reference-plane point X: (X − B̃ sinθ, X tanθ + B̃ cosθ, Y); the surface vertex is the
//! free-surface point on the same normal, with B̃ + H (eqs. 5, 30). Vertices sit at cell
//! centres; large grids are sampled every `stride` cells so that a mesh has at most about
//! `MAX_VERTS_PER_SIDE`² vertices. A 1D scene is drawn as a thin strip across Y.
//!
//! The functions here are plain Rust (no Bevy types) so that they are tested on their own;
//! `app::view` turns [`MeshData`] into Bevy meshes.

use super::colormap::{self, Map};
use crate::solver::Solver;
use crate::solver::diagnostics::{ThresholdClass, threshold_class};

/// Largest number of vertices along one side of a drawn mesh.
pub const MAX_VERTS_PER_SIDE: usize = 400;

/// Vertices per side in a window on a software renderer (the View panel can switch back).
pub const REDUCED_VERTS_PER_SIDE: usize = 256;

/// Triangle-list mesh data.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    /// Linear RGBA.
    pub colors: Vec<[f32; 4]>,
    pub indices: Vec<u32>,
}

/// A field drawn on the granular surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Field {
    Thickness,
    Jacobian,
    Correction,
    Speed,
    Threshold,
}

impl Field {
    pub const ALL: [Field; 5] = [
        Field::Thickness,
        Field::Jacobian,
        Field::Correction,
        Field::Speed,
        Field::Threshold,
    ];

    /// Name and units for the colour bar.
    pub fn label(self) -> &'static str {
        match self {
            Field::Thickness => "thickness H [m]",
            Field::Jacobian => "Jacobian J [-]",
            Field::Correction => "correction C [-]",
            Field::Speed => "speed |U| [m/s]",
            Field::Threshold => "threshold of motion",
        }
    }

    /// Name as given on the command line.
    pub fn parse(s: &str) -> Option<Field> {
        Some(match s {
            "thickness" => Field::Thickness,
            "jacobian" => Field::Jacobian,
            "correction" => Field::Correction,
            "speed" => Field::Speed,
            "threshold" => Field::Threshold,
            _ => return None,
        })
    }

    fn map(self) -> Map {
        match self {
            Field::Jacobian | Field::Correction => Map::Diverging,
            _ => Map::Sequential,
        }
    }

    /// The value of the field at cell `k` (threshold: the class index).
    pub fn value(self, s: &Solver, k: usize) -> f64 {
        match self {
            Field::Thickness => s.state.h[k],
            Field::Jacobian => s.jacobian[k],
            Field::Correction => s.correction[k],
            Field::Speed => s.state.speed(k),
            Field::Threshold => 0.0,
        }
    }
}

/// A colour range: `lo` maps to 0, `hi` to 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub lo: f64,
    pub hi: f64,
}

/// The automatic range of `field` over the wet cells: [min, max], symmetric about 1 for
/// J and C, and never empty.
pub fn auto_range(s: &Solver, field: Field, wet: f64) -> Range {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..s.grid.cells() {
        if s.state.h[k] > wet {
            let v = field.value(s, k);
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if lo > hi {
        return Range { lo: 0.0, hi: 1.0 };
    }
    if field.map() == Map::Diverging {
        let d = (hi - 1.0).abs().max((1.0 - lo).abs()).max(1e-3);
        return Range {
            lo: 1.0 - d,
            hi: 1.0 + d,
        };
    }
    if field == Field::Thickness || field == Field::Speed {
        lo = 0.0;
    }
    if hi - lo < 1e-12 {
        hi = lo + 1.0;
    }
    Range { lo, hi }
}

/// The sampled cell indices along one side, at most about `max` of them.
fn samples(n: usize, max: usize) -> Vec<usize> {
    let stride = n.div_ceil(max).max(1);
    let mut v: Vec<usize> = (0..n).step_by(stride).collect();
    if *v.last().unwrap() != n - 1 {
        v.push(n - 1);
    }
    v
}

/// Width of the strip that shows a 1D scene.
pub fn strip_width(s: &Solver) -> f64 {
    0.04 * (s.grid.x_max - s.grid.x_min)
}

struct Layout {
    is: Vec<usize>,
    js: Vec<usize>,
    /// Z of each vertex row.
    zs: Vec<f32>,
}

fn layout(s: &Solver, max: usize) -> Layout {
    let g = &s.grid;
    let is = samples(g.nx, max);
    if g.is_2d() {
        let js = samples(g.ny, max);
        let zs = js.iter().map(|&j| g.y(j) as f32).collect();
        Layout { is, js, zs }
    } else {
        let w = strip_width(s) as f32;
        Layout {
            is,
            js: vec![0, 0],
            zs: vec![-0.5 * w, 0.5 * w],
        }
    }
}

/// World position of the point at normal distance `h` above the bed of cell (i, j), drawn at
/// depth `z` (Y in 2D, the strip's edge in 1D): eq. (5) for RPθ, eq. (30) for the general
/// model (`Solver::point`).
fn point(s: &Solver, i: usize, j: usize, h: f64, z: f32) -> [f32; 3] {
    let (x, zc, y) = s.point(i, j, h);
    let shift = (y - s.grid.y(j)) as f32;
    [x as f32, zc as f32, z + shift]
}

fn normals(pos: &[[f32; 3]], ni: usize, nj: usize) -> Vec<[f32; 3]> {
    let at = |i: usize, j: usize| pos[j * ni + i];
    let sub = |a: [f32; 3], b: [f32; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let mut out = Vec::with_capacity(pos.len());
    for j in 0..nj {
        for i in 0..ni {
            let dx = sub(at((i + 1).min(ni - 1), j), at(i.saturating_sub(1), j));
            let dz = sub(at(i, (j + 1).min(nj - 1)), at(i, j.saturating_sub(1)));
            // dz × dx points up for a surface over the (x, z) plane.
            let n = [
                dz[1] * dx[2] - dz[2] * dx[1],
                dz[2] * dx[0] - dz[0] * dx[2],
                dz[0] * dx[1] - dz[1] * dx[0],
            ];
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            out.push(if l > 0.0 {
                [n[0] / l, n[1] / l, n[2] / l]
            } else {
                [0.0, 1.0, 0.0]
            });
        }
    }
    out
}

fn grid_indices(ni: usize, nj: usize, visible: impl Fn(usize, usize) -> bool) -> Vec<u32> {
    let mut idx = Vec::new();
    for j in 0..nj - 1 {
        for i in 0..ni - 1 {
            if !visible(i, j) {
                continue;
            }
            let v = |i: usize, j: usize| (j * ni + i) as u32;
            idx.extend_from_slice(&[
                v(i, j),
                v(i, j + 1),
                v(i + 1, j),
                v(i + 1, j),
                v(i, j + 1),
                v(i + 1, j + 1),
            ]);
        }
    }
    idx
}

/// The topography, shaded grey by its Cartesian slope angle (darker where steeper) so that
/// slope breaks stand out, on top of the lighting.
pub fn bed_mesh(s: &Solver, max_side: usize) -> MeshData {
    let l = layout(s, max_side);
    let (ni, nj) = (l.is.len(), l.js.len());
    let mut positions = Vec::with_capacity(ni * nj);
    for (jn, &j) in l.js.iter().enumerate() {
        for &i in &l.is {
            positions.push(point(s, i, j, 0.0, l.zs[jn]));
        }
    }
    let normals = normals(&positions, ni, nj);
    let colors = normals
        .iter()
        .map(|n| {
            let slope = n[1].clamp(0.0, 1.0).acos() / std::f32::consts::FRAC_PI_2; // 0 flat, 1 vertical
            let g = 0.78 - 0.45 * slope;
            colormap::to_linear([g, g * 0.97, g * 0.92])
        })
        .collect();
    MeshData {
        indices: grid_indices(ni, nj, |_, _| true),
        positions,
        normals,
        colors,
    }
}

/// The granular free surface coloured by `field` over `range`; quads whose four corners are
/// all dry are not drawn.
pub fn surface_mesh(s: &Solver, field: Field, range: Range, wet: f64, max_side: usize) -> MeshData {
    let l = layout(s, max_side);
    let (ni, nj) = (l.is.len(), l.js.len());
    let g = &s.grid;
    let mut positions = Vec::with_capacity(ni * nj);
    let mut colors = Vec::with_capacity(ni * nj);
    let mut wet_v = Vec::with_capacity(ni * nj);
    for (jn, &j) in l.js.iter().enumerate() {
        for &i in &l.is {
            let k = g.idx(i, j);
            positions.push(point(s, i, j, s.state.h[k], l.zs[jn]));
            wet_v.push(s.state.h[k] > wet);
            let c = if field == Field::Threshold {
                threshold_class(s, i, j, wet)
                    .map(colormap::threshold_color)
                    .unwrap_or([0.5, 0.5, 0.5])
            } else {
                let t = (field.value(s, k) - range.lo) / (range.hi - range.lo);
                colormap::color(field.map(), t as f32)
            };
            colors.push(colormap::to_linear(c));
        }
    }
    let mut normals = normals(&positions, ni, nj);
    let at = |i: usize, j: usize| wet_v[j * ni + i];
    let mut indices = grid_indices(ni, nj, |i, j| {
        at(i, j) || at(i + 1, j) || at(i, j + 1) || at(i + 1, j + 1)
    });
    if !g.is_2d() {
        // 1D: a side wall between bed and free surface on the strip's +Y edge, so that the
        // profile reads as a filled section in a side view.
        let base = positions.len() as u32;
        let z = l.zs[1];
        for &i in &l.is {
            positions.push(point(s, i, 0, 0.0, z));
        }
        for &i in &l.is {
            positions.push(point(s, i, 0, s.state.h[i], z));
        }
        let wall: Vec<[f32; 4]> = colors[..ni].to_vec();
        colors.extend_from_slice(&wall);
        colors.extend_from_slice(&wall);
        normals.extend(std::iter::repeat_n([0.0, 0.0, 1.0], 2 * ni));
        for n in 0..ni - 1 {
            if wet_v[n] || wet_v[n + 1] {
                let (a, b) = (base + n as u32, base + n as u32 + 1);
                let (c, d) = (a + ni as u32, b + ni as u32);
                indices.extend_from_slice(&[a, b, c, c, b, d]);
            }
        }
    }
    MeshData {
        positions,
        normals,
        colors,
        indices,
    }
}

/// Counts of wet cells per threshold class (for the legend).
pub fn threshold_counts(s: &Solver, wet: f64) -> [usize; 4] {
    let mut n = [0; 4];
    for j in 0..s.grid.ny {
        for i in 0..s.grid.nx {
            if let Some(c) = threshold_class(s, i, j, wet) {
                n[ThresholdClass::ALL.iter().position(|&x| x == c).unwrap()] += 1;
            }
        }
    }
    n
}

/// Bounds of the material (wet cells, bed to free surface), padded by 60 % of its largest
/// extent on every side and clipped to the domain's [`bounds`]; the domain's bounds when
/// nothing is wet.
pub fn mass_bounds(s: &Solver, wet: f64) -> ([f32; 3], [f32; 3]) {
    let (dlo, dhi) = bounds(s);
    let g = &s.grid;
    let half = if g.is_2d() {
        0.0
    } else {
        0.5 * strip_width(s) as f32
    };
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for j in 0..g.ny {
        for i in 0..g.nx {
            let k = g.idx(i, j);
            if s.state.h[k] <= wet {
                continue;
            }
            let z = g.y(j) as f32;
            for w in [0.0, s.state.h[k]] {
                let p = point(s, i, j, w, z);
                for a in 0..3 {
                    lo[a] = lo[a].min(p[a] - if a == 2 { half } else { 0.0 });
                    hi[a] = hi[a].max(p[a] + if a == 2 { half } else { 0.0 });
                }
            }
        }
    }
    if lo[0] > hi[0] {
        return (dlo, dhi);
    }
    let pad = 0.6 * (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f32::max);
    for a in 0..3 {
        lo[a] = (lo[a] - pad).max(dlo[a]);
        hi[a] = (hi[a] + pad).min(dhi[a]);
    }
    (lo, hi)
}

/// Axis-aligned bounds (min, max) of the bed and the initial mass, for fitting the camera.
pub fn bounds(s: &Solver) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in bed_mesh(s, MAX_VERTS_PER_SIDE).positions.iter().chain(
        surface_mesh(
            s,
            Field::Thickness,
            Range { lo: 0.0, hi: 1.0 },
            0.0,
            MAX_VERTS_PER_SIDE,
        )
        .positions
        .iter(),
    ) {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The surface mesh of `field` over [0, `hi`], wet above `wet`, at the largest size.
    fn mesh(s: &Solver, field: Field, hi: f64, wet: f64) -> MeshData {
        surface_mesh(s, field, Range { lo: 0.0, hi }, wet, MAX_VERTS_PER_SIDE)
    }
    use crate::scene::LoadedScene;

    fn solver(domain: &str) -> Solver {
        LoadedScene::parse(
            &format!(
                "Scene(name: \"m\", model: ReferencePlane(theta: 30.0), domain: {domain},
                  mass: Paraboloid(center: (5.0, 0.0), amplitude: 1.0, radius: 1.0),
                  friction: Coulomb(delta0: 20.0), correction: J, cfl: 0.5, t_end: 1.0)"
            ),
            "mesh-test",
        )
        .unwrap()
        .build()
        .unwrap()
    }

    #[test]
    fn vertex_counts_and_dry_quads() {
        let s = solver("Plane(x: (0.0, 10.0), y: (-2.0, 2.0), cells: (50, 20))");
        let bed = bed_mesh(&s, MAX_VERTS_PER_SIDE);
        assert_eq!(bed.positions.len(), 50 * 20);
        assert_eq!(bed.indices.len(), 49 * 19 * 6);
        let surf = mesh(&s, Field::Thickness, 1.0, 1e-6);
        assert_eq!(surf.positions.len(), 1000);
        // Only quads touching the pile (radius 1, cells of 0.2) are drawn.
        let quads = surf.indices.len() / 6;
        assert!(quads > 50 && quads < 200, "{quads}");
        // Large grids are sampled.
        let big = solver("Plane(x: (0.0, 10.0), y: (-2.0, 2.0), cells: (1000, 30))");
        let m = bed_mesh(&big, MAX_VERTS_PER_SIDE);
        assert_eq!(
            m.positions.len(),
            samples(1000, MAX_VERTS_PER_SIDE).len() * 30
        );
        assert!(samples(1000, MAX_VERTS_PER_SIDE).len() <= MAX_VERTS_PER_SIDE + 1);
        assert_eq!(*samples(1000, MAX_VERTS_PER_SIDE).last().unwrap(), 999);
    }

    #[test]
    fn reduced_meshes_sample_every_other_cell_and_keep_the_last() {
        let s = solver("Plane(x: (0.0, 24.0), y: (-8.0, 8.0), cells: (480, 320))");
        let full = bed_mesh(&s, MAX_VERTS_PER_SIDE);
        let reduced = bed_mesh(&s, REDUCED_VERTS_PER_SIDE);
        // Full: 480 columns exceed 400, so every other one (and the last); all 320 rows.
        assert_eq!(full.positions.len(), 241 * 320);
        // Reduced: stride 2 on both sides, plus the last column and row.
        assert_eq!(reduced.positions.len(), 241 * 161);
        assert_eq!(samples(480, REDUCED_VERTS_PER_SIDE)[1], 2);
        assert_eq!(*samples(320, REDUCED_VERTS_PER_SIDE).last().unwrap(), 319);
        // The corners are the same points.
        assert_eq!(full.positions[0], reduced.positions[0]);
        assert_eq!(full.positions.last(), reduced.positions.last());
    }

    #[test]
    fn bed_normals_are_the_plane_normal_and_positions_follow_eq5() {
        let s = solver("Line(x: (0.0, 10.0), cells: 100)");
        let bed = bed_mesh(&s, MAX_VERTS_PER_SIDE);
        assert_eq!(bed.positions.len(), 200); // a strip of two rows in 1D
        let t = 30f32.to_radians();
        for n in &bed.normals {
            // The plane z = x tanθ has normal (−sinθ, cosθ, 0).
            assert!(
                (n[0] + t.sin()).abs() < 1e-5 && (n[1] - t.cos()).abs() < 1e-5 && n[2].abs() < 1e-5,
                "{n:?}"
            );
        }
        // Cell 50 at X = 5.05: the bed point is on the plane.
        let p = bed.positions[50];
        assert!((p[0] - 5.05).abs() < 1e-5 && (p[1] - 5.05 * t.tan()).abs() < 1e-5);
        // Its surface point lies H along the normal.
        let surf = mesh(&s, Field::Thickness, 1.0, 0.0);
        // The strip's two rows and the side wall (bed row and surface row).
        assert_eq!(surf.positions.len(), 400);
        assert_eq!(surf.colors.len(), 400);
        assert_eq!(surf.normals.len(), 400);
        assert_eq!(surf.positions[350], surf.positions[150]); // wall top = surface at +Y
        let h = s.state.h[50] as f32;
        let q = surf.positions[50];
        assert!(
            (q[0] - (5.05 - h * t.sin())).abs() < 1e-5
                && (q[1] - (5.05 * t.tan() + h * t.cos())).abs() < 1e-5
        );
    }

    #[test]
    fn colours_of_known_values() {
        let s = solver("Line(x: (0.0, 10.0), cells: 100)");
        // Thickness 1 at the top of the pile maps to the end of the map with range [0, 1].
        let k = (0..100)
            .max_by(|&a, &b| s.state.h[a].total_cmp(&s.state.h[b]))
            .unwrap();
        let range = Range {
            lo: 0.0,
            hi: s.state.h[k],
        };
        let m = surface_mesh(&s, Field::Thickness, range, 1e-6, MAX_VERTS_PER_SIDE);
        assert_eq!(
            m.colors[k],
            colormap::to_linear(colormap::color(Map::Sequential, 1.0))
        );
        // J near the top is close to 1: near the neutral middle of the diverging map.
        let m = mesh(&s, Field::Jacobian, 2.0, 1e-6);
        assert!((s.jacobian[k] - 1.0).abs() < 0.1, "{}", s.jacobian[k]);
        let t = (s.jacobian[k] / 2.0) as f32;
        assert_eq!(
            m.colors[k],
            colormap::to_linear(colormap::color(Map::Diverging, t))
        );
        // Before the first step nothing moves. On 30° with δ0 = 20° the top (slope ≈ 30°)
        // should move but rests (orange); the rear face, flattened by the mound, should rest.
        let m = surface_mesh(&s, Field::Threshold, range, 1e-6, MAX_VERTS_PER_SIDE);
        assert_eq!(
            m.colors[k],
            colormap::to_linear(colormap::threshold_color(
                ThresholdClass::ShouldMoveButRests
            ))
        );
        let n = threshold_counts(&s, 1e-6);
        assert_eq!(
            n.iter().sum::<usize>(),
            s.state.h.iter().filter(|&&h| h > 1e-6).count()
        );
        assert!(n[0] > 0 && n[3] > 0 && n[1] == 0 && n[2] == 0, "{n:?}");
    }
}
