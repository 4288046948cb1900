//! Orbit camera: left drag orbits, right (or middle) drag pans, the wheel zooms; `F` or the
//! "Fit view" button frames the whole domain. Mouse input over the egui panels is left to
//! egui.

use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll};
use bevy::prelude::*;
use bevy_egui::input::EguiWantsInput;

/// The orbit parameters of the main camera.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub focus: Vec3,
    pub radius: f32,
    /// Azimuth around the vertical axis, radians.
    pub yaw: f32,
    /// Elevation above the horizontal, radians.
    pub pitch: f32,
}

impl Default for Orbit {
    fn default() -> Self {
        Orbit {
            focus: Vec3::ZERO,
            radius: 10.0,
            yaw: -0.6,
            pitch: 0.5,
        }
    }
}

impl Orbit {
    /// Frames the box (lo, hi), keeping the viewing direction.
    pub fn fit(&mut self, lo: Vec3, hi: Vec3) {
        self.focus = 0.5 * (lo + hi);
        self.radius = (hi - lo).length().max(1e-3) * 0.9;
    }

    /// The camera transform for these parameters.
    pub fn transform(&self) -> Transform {
        let dir = Vec3::new(
            self.pitch.cos() * self.yaw.sin(),
            self.pitch.sin(),
            self.pitch.cos() * self.yaw.cos(),
        );
        Transform::from_translation(self.focus + self.radius * dir).looking_at(self.focus, Vec3::Y)
    }
}

/// A named, reproducible camera view, relative to the domain: the orbit frames the domain
/// and looks from a fixed direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// From above the downslope side, at 30° elevation.
    Overview,
    /// From the side (along +Y), nearly horizontal: the profile of a 1D scene.
    Side,
    /// From straight above.
    Top,
    /// The overview direction, framing the material rather than the whole domain.
    Closeup,
}

impl View {
    pub const ALL: [View; 4] = [View::Overview, View::Side, View::Top, View::Closeup];

    pub fn parse(s: &str) -> Option<View> {
        View::ALL.into_iter().find(|v| v.name() == s)
    }

    pub fn name(self) -> &'static str {
        match self {
            View::Overview => "overview",
            View::Side => "side",
            View::Top => "top",
            View::Closeup => "closeup",
        }
    }

    /// Sets the viewing direction of `orbit` (after it has been fitted).
    pub fn apply(self, orbit: &mut Orbit) {
        let (yaw, pitch) = match self {
            View::Overview | View::Closeup => (-0.6, 0.52),
            View::Side => (0.0, 0.05),
            View::Top => (0.0, 1.5607),
        };
        orbit.yaw = yaw;
        orbit.pitch = pitch;
    }
}

/// Marks the camera the orbit drives.
#[derive(Component)]
pub struct MainCamera;

pub(crate) fn orbit_input(
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    egui: Option<Res<EguiWantsInput>>,
    mut orbit: ResMut<Orbit>,
) {
    if egui.is_some_and(|e| e.wants_any_pointer_input()) {
        return;
    }
    let d = motion.delta;
    if buttons.pressed(MouseButton::Left) {
        orbit.yaw -= d.x * 0.005;
        orbit.pitch = (orbit.pitch + d.y * 0.005).clamp(-1.5, 1.5);
    } else if buttons.pressed(MouseButton::Right) || buttons.pressed(MouseButton::Middle) {
        let t = orbit.transform();
        let scale = orbit.radius * 0.0015;
        let pan = (-t.right() * d.x + t.up() * d.y) * scale;
        orbit.focus += pan;
    }
    if scroll.delta.y != 0.0 {
        orbit.radius = (orbit.radius * (1.0 - 0.1 * scroll.delta.y.clamp(-5.0, 5.0))).max(1e-3);
    }
}

pub(crate) fn apply_orbit(orbit: Res<Orbit>, mut cams: Query<&mut Transform, With<MainCamera>>) {
    if orbit.is_changed() {
        for mut t in &mut cams {
            *t = orbit.transform();
        }
    }
}
