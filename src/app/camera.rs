//! The orbit of the main camera ([`Orbit`]: focus, distance and direction), the named views
//! of the captures ([`View`]) and the marker of the main camera. Plain data: the mouse
//! ([`super::interaction`]) moves the orbit, the view ([`super::view`]) places the camera.

use bevy::prelude::*;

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
    /// What the window opens on: the material framed (the bed where nothing is wet), seen
    /// as in [`View::Closeup`] for a 2D scene and from the side, along its profile, for a
    /// 1D one ([`View::resolve`]).
    Opening,
}

impl View {
    pub const ALL: [View; 5] = [
        View::Overview,
        View::Side,
        View::Top,
        View::Closeup,
        View::Opening,
    ];

    pub fn parse(s: &str) -> Option<View> {
        View::ALL.into_iter().find(|v| v.name() == s)
    }

    pub fn name(self) -> &'static str {
        match self {
            View::Overview => "overview",
            View::Side => "side",
            View::Top => "top",
            View::Closeup => "closeup",
            View::Opening => "opening",
        }
    }

    /// The names, for messages: `overview, side, top, closeup or opening`.
    pub fn names() -> String {
        let n: Vec<&str> = View::ALL.iter().map(|v| v.name()).collect();
        format!("{} or {}", n[..n.len() - 1].join(", "), n[n.len() - 1])
    }

    /// Whether this view frames the material rather than the whole domain.
    pub fn frames_material(self) -> bool {
        matches!(self, View::Closeup | View::Opening)
    }

    /// The view itself, [`View::Opening`] made concrete: [`View::Closeup`] for a 2D scene,
    /// the side direction (framing the material) for a 1D one, whose profile it shows.
    pub fn resolve(self, two_d: bool) -> View {
        match self {
            View::Opening if two_d => View::Closeup,
            View::Opening => View::Side,
            v => v,
        }
    }

    /// Sets the viewing direction of `orbit` (after it has been fitted); [`View::Opening`]
    /// needs [`View::resolve`] first (alone it looks as the overview does).
    pub fn apply(self, orbit: &mut Orbit) {
        let (yaw, pitch) = match self {
            View::Overview | View::Closeup | View::Opening => (-0.6, 0.52),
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
