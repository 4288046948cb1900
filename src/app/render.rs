//! Bevy entities for the meshes: the topography and the granular surface of each run (side by
//! side in compare mode), rebuilt from [`super::meshes`] when the state or the view changes.

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;

use super::camera::Orbit;
use super::meshes::{self, MeshData};
use super::sim::Simulation;
use super::ui::Controls;

/// A mesh entity of run `run`.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunMesh {
    pub run: usize,
    pub surface: bool,
}

/// What the meshes currently show.
#[derive(Resource, Default)]
pub struct Drawn {
    generation: Option<u64>,
    version: u64,
    controls: Option<Controls>,
}

/// A Bevy mesh from mesh data.
pub fn to_mesh(d: MeshData) -> Mesh {
    let mut m = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    );
    m.insert_attribute(Mesh::ATTRIBUTE_POSITION, d.positions);
    m.insert_attribute(Mesh::ATTRIBUTE_NORMAL, d.normals);
    m.insert_attribute(Mesh::ATTRIBUTE_COLOR, d.colors);
    m.insert_indices(Indices::U32(d.indices));
    m
}

/// Offset of run `k` in compare mode (side by side across Y).
pub fn run_offset(sim: &Simulation, k: usize) -> Vec3 {
    let Some(r) = sim.runs.first() else {
        return Vec3::ZERO;
    };
    let g = &r.solver.grid;
    let width = if g.is_2d() {
        g.y_max - g.y_min
    } else {
        4.0 * meshes::strip_width(&r.solver)
    };
    Vec3::new(0.0, 0.0, (k as f64 * 1.15 * width) as f32)
}

/// Frames the domain of every run.
pub fn fit(sim: &Simulation, orbit: &mut Orbit) {
    fit_with(sim, orbit, |r| meshes::bounds(&r.solver));
}

/// Frames the material of every run.
pub fn fit_mass(sim: &Simulation, orbit: &mut Orbit) {
    fit_with(sim, orbit, |r| {
        meshes::mass_bounds(&r.solver, r.loaded.scene.wet_threshold)
    });
}

fn fit_with(
    sim: &Simulation,
    orbit: &mut Orbit,
    bounds: impl Fn(&super::sim::Run) -> ([f32; 3], [f32; 3]),
) {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for (k, r) in sim.runs.iter().enumerate() {
        let (a, b) = bounds(r);
        let o = run_offset(sim, k);
        lo = lo.min(Vec3::from(a) + o);
        hi = hi.max(Vec3::from(b) + o);
    }
    if lo.x.is_finite() {
        orbit.fit(lo, hi);
    }
}

fn surface(sim: &Simulation, k: usize, c: &Controls) -> MeshData {
    let r = &sim.runs[k];
    // The automatic range of the state being drawn (as the panel computes it from the first
    // run, later in the frame): the colours never lag the colour bar.
    let range = match (c.auto_range, sim.runs.first()) {
        (true, Some(first)) => {
            meshes::auto_range(&first.solver, c.field, first.loaded.scene.wet_threshold)
        }
        _ => c.range,
    };
    meshes::surface_mesh(
        &r.solver,
        c.field,
        range,
        r.loaded.scene.wet_threshold,
        c.mesh_side,
    )
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn sync_meshes(
    mut commands: Commands,
    sim: Res<Simulation>,
    controls: Res<Controls>,
    mut drawn: ResMut<Drawn>,
    mut orbit: ResMut<Orbit>,
    mut mesh_assets: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    existing: Query<(Entity, &RunMesh, &Mesh3d)>,
) {
    let detail_changed = drawn
        .controls
        .as_ref()
        .is_some_and(|c| c.mesh_side != controls.mesh_side);
    if drawn.generation != Some(sim.generation) || detail_changed {
        for (e, _, _) in &existing {
            commands.entity(e).despawn();
        }
        let material = materials.add(StandardMaterial {
            base_color: Color::WHITE,
            perceptual_roughness: 0.85,
            double_sided: true,
            cull_mode: None,
            ..default()
        });
        for k in 0..sim.runs.len() {
            let o = run_offset(&sim, k);
            let bed = mesh_assets.add(to_mesh(meshes::bed_mesh(
                &sim.runs[k].solver,
                controls.mesh_side,
            )));
            commands.spawn((
                Mesh3d(bed),
                MeshMaterial3d(material.clone()),
                Transform::from_translation(o),
                RunMesh {
                    run: k,
                    surface: false,
                },
            ));
            let s = mesh_assets.add(to_mesh(surface(&sim, k, &controls)));
            // Lifted by a hair so that dry edges do not flicker against the bed.
            let lift = Vec3::Y * 1e-4 * orbit.radius.max(1.0);
            commands.spawn((
                Mesh3d(s),
                MeshMaterial3d(material.clone()),
                Transform::from_translation(o + lift),
                RunMesh {
                    run: k,
                    surface: true,
                },
            ));
        }
        if drawn.generation.is_none() {
            fit_mass(&sim, &mut orbit);
        }
        drawn.generation = Some(sim.generation);
        drawn.version = sim.version;
        drawn.controls = Some(controls.clone());
        return;
    }
    if drawn.version == sim.version && drawn.controls.as_ref() == Some(&*controls) {
        return;
    }
    for (_, rm, handle) in &existing {
        if rm.surface
            && rm.run < sim.runs.len()
            && let Some(mut m) = mesh_assets.get_mut(&handle.0)
        {
            *m = to_mesh(surface(&sim, rm.run, &controls));
        }
    }
    drawn.version = sim.version;
    drawn.controls = Some(controls.clone());
}
