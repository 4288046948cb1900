//! What the user chose and asked for: [`Controls`] (the field drawn, its colour range, the
//! mesh detail, the plotted section, the scene to open and the compare mode) and the
//! [`Requests`] of the panels and the keyboard. Plain state, no systems: the panels
//! ([`super::ui`]) and the keys ([`super::interaction`]) write it, the view
//! ([`super::view`]) and the interaction read it.

use bevy::prelude::Resource;

use super::meshes::{self, Field, Range};

/// What the user chose in the panels, beyond the simulation itself.
#[derive(Clone, Debug, PartialEq, Resource)]
pub struct Controls {
    pub field: Field,
    pub auto_range: bool,
    pub range: Range,
    /// Y of the plotted section.
    pub section_y: f64,
    /// The scene file to open.
    pub scene_path: String,
    /// Compare mode: a second run with these `--set` overrides.
    pub compare: bool,
    pub compare_with: String,
    /// Cells, applied on reset (`N` or `NxM`).
    pub cells: String,
    pub show_plots: bool,
    /// Most vertices per side of the drawn meshes (`meshes::MAX_VERTS_PER_SIDE`, or
    /// `meshes::REDUCED_VERTS_PER_SIDE` in a window on a software renderer).
    pub mesh_side: usize,
}

impl Default for Controls {
    fn default() -> Self {
        Controls {
            field: Field::Thickness,
            auto_range: true,
            range: Range { lo: 0.0, hi: 1.0 },
            section_y: 0.0,
            scene_path: String::new(),
            compare: false,
            compare_with: "correction=NC".into(),
            cells: String::new(),
            show_plots: true,
            mesh_side: meshes::MAX_VERTS_PER_SIDE,
        }
    }
}

impl Controls {
    /// The overrides of the compared run, in compare mode (`--set` prefixes dropped).
    pub fn compare_overrides(&self) -> Option<Vec<String>> {
        self.compare.then(|| {
            self.compare_with
                .split_whitespace()
                .map(|s| s.trim_start_matches("--set").to_string())
                .filter(|s| !s.is_empty())
                .collect()
        })
    }
}

/// Requests that need the Bevy world.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Requests {
    pub open_scene: bool,
    pub screenshot: bool,
    pub save_state: bool,
    pub fit_view: bool,
}

/// Requests from the UI and the keyboard, handled in `Update`.
#[derive(Resource, Default)]
pub struct PendingRequests(pub Requests);
