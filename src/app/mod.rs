//! The Sylva editor (feature `gui`): eframe + egui on wgpu, previewing with the same
//! [`crate::render::PlantRenderer`] as `sylva render`.
//!
//! Data flow: the UI edits [`state::EditorState::doc`] (a preset plus sky settings); the state
//! commits edits as undo steps, and when the preset asks for a plant that is not there it starts
//! growth or meshing on a named background thread (`jobs::Worker`: newest job wins, stale
//! results are dropped). Finished meshes are uploaded to the viewport, which renders the scene
//! into its own texture in a paint callback and shows it as an image.

pub(crate) mod bench;
pub(crate) mod browser;
pub(crate) mod dialogs;
pub(crate) mod editor;
pub(crate) mod history;
pub(crate) mod jobs;
pub(crate) mod paint;
pub(crate) mod panels;
pub mod plant;
pub(crate) mod preview;
pub mod scene_doc;
pub mod scene_grow;
pub(crate) mod scene_panel;
pub(crate) mod shapes;
pub mod snapshots;
pub mod state;
pub(crate) mod upload;
pub(crate) mod viewport;
pub(crate) mod volume_display;

pub use editor::{EditorApp, EditorOptions, run};
