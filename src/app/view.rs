//! The 3D view ([`ViewPlugin`]): the main camera and where it renders (the window, or the
//! [`CaptureTarget`] image headless), the lights, and the mesh entities of every run — the
//! topography and the granular surface, side by side in compare mode — rebuilt from
//! [`super::meshes`] when the state or the [`Controls`] change; the camera follows the
//! [`Orbit`]. Everything that draws the state runs in [`ViewSync`].

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;

use super::camera::{MainCamera, Orbit, View};
use super::controls::Controls;
use super::meshes::{self, MeshData};
use super::sim::{Announce, Run, Shown, ShownRuns, Simulation};

/// Camera, lights and the meshes of every run, kept in sync with the simulation.
pub struct ViewPlugin;

impl Plugin for ViewPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<Controls>()
            .init_resource::<Orbit>()
            .init_resource::<Drawn>()
            .add_systems(Startup, setup_view)
            .configure_sets(Update, ViewSync.after(Announce))
            .add_systems(Update, (sync_meshes, apply_orbit).chain().in_set(ViewSync));
    }
}

/// The systems that draw the state: user input runs before them.
#[derive(SystemSet, Clone, Debug, PartialEq, Eq, Hash)]
pub struct ViewSync;

/// The image the cameras render into instead of a window (headless captures).
#[derive(Resource, Clone)]
pub struct CaptureTarget {
    pub image: Handle<Image>,
}

fn setup_view(
    mut commands: Commands,
    mut ambient: ResMut<GlobalAmbientLight>,
    mut controls: ResMut<Controls>,
    target: Option<Res<CaptureTarget>>,
    adapter: Option<Res<bevy::render::renderer::RenderAdapterInfo>>,
) {
    // On a software renderer (Mesa's lavapipe) multisampling costs a third of each frame
    // (measured on Test 5 in a 1400 × 900 window: 1.0 s → 0.65–0.74 s), time taken from the
    // solver on the same cores: the window drops it there. Captures keep it, so that golden
    // images do not depend on the display.
    let software = adapter.is_some_and(|a| format!("{:?}", a.device_type) == "Cpu");
    let mut camera = commands.spawn((
        Camera3d::default(),
        MainCamera,
        Orbit::default().transform(),
    ));
    if let Some(t) = target {
        // Headless: render into the capture image instead of a window.
        camera.insert(bevy::camera::RenderTarget::Image(t.image.clone().into()));
    } else if software {
        camera.insert(Msaa::Off);
        // Vertex work is most of a software frame (Test 5: 0.9 s at 480 × 320 cells, 0.5 s
        // at 240 × 160), and it takes the cores from the solver: draw every other cell.
        controls.mesh_side = meshes::REDUCED_VERTS_PER_SIDE;
    }
    commands.spawn((
        DirectionalLight {
            illuminance: 9000.0,
            shadow_maps_enabled: false,
            ..default()
        },
        Transform::from_xyz(-3.0, 10.0, 4.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    ambient.brightness = 600.0;
}

/// Moves the main camera when the orbit changed.
fn apply_orbit(orbit: Res<Orbit>, mut cams: Query<&mut Transform, With<MainCamera>>) {
    if orbit.is_changed() {
        for mut t in &mut cams {
            *t = orbit.transform();
        }
    }
}

/// A mesh entity of run `run`.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunMesh {
    pub run: usize,
    pub surface: bool,
}

/// What the meshes were made for, of what change detection does not say.
#[derive(Resource, Default)]
pub struct Drawn {
    /// The scene file of the first run the camera was last framed on ([`View::Opening`]).
    framed_scene: Option<String>,
    /// The vertices per side of the meshes (`Controls::mesh_side`).
    mesh_side: Option<usize>,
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

/// Frames the material of every run (the domain where there is none yet, as before a pour).
pub fn fit_mass(sim: &Simulation, orbit: &mut Orbit) {
    // `mass_bounds` gives the domain's bounds for a run without material.
    fit_with(sim, orbit, |r| {
        meshes::mass_bounds(&r.solver, r.loaded.scene.wet_threshold)
    });
}

/// Frames `view`: fits the material ([`View::frames_material`]) or the domain of every
/// run, then looks from the view's direction ([`View::Opening`]: from the side when every
/// run is 1D).
pub fn frame(sim: &Simulation, orbit: &mut Orbit, view: View) {
    if view.frames_material() {
        fit_mass(sim, orbit);
    } else {
        fit(sim, orbit);
    }
    let two_d = sim.runs.iter().any(|r| r.solver.grid.is_2d());
    view.resolve(two_d).apply(orbit);
}

fn fit_with(sim: &Simulation, orbit: &mut Orbit, bounds: impl Fn(&Run) -> ([f32; 3], [f32; 3])) {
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

/// Makes the mesh entities of every run again when the runs or their beds changed
/// ([`ShownRuns`]) or the mesh's detail did; otherwise redraws the free surfaces when the
/// state ([`Shown`]) or what the controls ask changed: Bevy's change detection of those
/// resources says when.
#[allow(clippy::too_many_arguments)]
fn sync_meshes(
    mut commands: Commands,
    sim: Res<Simulation>,
    (shown, shown_runs): (Res<Shown>, Res<ShownRuns>),
    controls: Res<Controls>,
    mut drawn: ResMut<Drawn>,
    mut orbit: ResMut<Orbit>,
    mut mesh_assets: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    existing: Query<(Entity, &RunMesh, &Mesh3d)>,
) {
    if shown_runs.is_changed() || drawn.mesh_side != Some(controls.mesh_side) {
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
        // A scene opened (the first, or another from the panel): the opening view.
        let file = sim.runs.first().map(|r| r.loaded.file.clone());
        if file.is_some() && drawn.framed_scene != file {
            frame(&sim, &mut orbit, View::Opening);
            drawn.framed_scene = file;
        }
        drawn.mesh_side = Some(controls.mesh_side);
        return;
    }
    if !shown.is_changed() && !controls.is_changed() {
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
}
