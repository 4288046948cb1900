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
