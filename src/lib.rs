//! Sylva: procedural plants from a self-organising growth engine (Pałubicki et al. 2009).
//!
//! Pipeline: `Preset` (RON) → [`model::growth::grow`] → [`model::skeleton::Skeleton`] → mesh →
//! export / render. Every stage is a plain function from data to data; the same preset and seed
//! give the same bytes.
//!
//! Conventions, stated once: Y up, right-handed, metres, radians (degrees only in the UI) — the
//! glTF conventions. Names carry space and unit (`base_plant_m`, `voxel_size_m`). Plant space has
//! its origin at the trunk base on the ground; a plant's world offset is f64.
//!
//! Layers are Cargo features: with no features the crate is the model and the CLI; `render` adds
//! the wgpu renderer and `gui` (default) the editor. `model` never names wgpu or egui.

#[cfg(feature = "gui")]
pub mod app;
pub mod cli;
pub mod model;
#[cfg(feature = "render")]
pub mod render;
