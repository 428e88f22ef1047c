//! Sylva: procedural plants from a self-organising growth engine (Pałubicki et al. 2009).
//!
//! Pipeline: a [`Preset`](model::preset::Preset) (RON) → [`grow`](model::growth::grow) →
//! [`Skeleton`](model::skeleton::Skeleton) → [`build_plant_mesh`](model::mesh::plant::build_plant_mesh)
//! → [`export_plant`](model::export::export_plant) (glTF) or the `render` preview. Every stage
//! is a plain function from data to data; the same preset and seed give the same bytes, for any
//! thread count.
//!
//! Conventions, stated once: Y up, right-handed, metres, radians (degrees only in the UI) — the
//! glTF conventions. Names carry space and unit (`base_plant_m`, `voxel_size_m`). Plant space has
//! its origin at the trunk base on the ground; a plant's world offset is f64.
//!
//! # The public API
//!
//! What a program using Sylva as a library needs; everything else is `pub(crate)`.
//!
//! - [`model::preset`]: load, validate, override (`--set`) and save presets; [`model::preset::schema`]
//!   describes every option (kind, range, default, unit, what a change invalidates), declared
//!   once in [`model::options`].
//! - [`model::growth`]: [`grow`](model::growth::grow) a preset, or step a
//!   [`Grower`](model::growth::Grower) one iteration at a time; the benchmark tree.
//! - [`model::scene`]: scenes of many plants ([`Scene::load`](model::scene::Scene::load), placed
//!   and scattered, with obstacles) grown together in one environment
//!   ([`grow_scene`](model::scene::grow_scene), [`StandGrower`](model::growth::stand::StandGrower)),
//!   their crowns measured, exported as one glTF ([`export_scene`](model::export::export_scene)).
//! - [`model::environment`]: the environments' options, growth volumes
//!   ([`volume`](model::environment::volume)) and painting them ([`ray`](model::environment::ray),
//!   [`brush`](model::environment::brush)).
//! - [`model::skeleton`], [`model::seed`]: the grown arena of internodes; seeds.
//! - [`model::mesh`]: the plant's mesh and level-of-detail chain, and the mesher's building
//!   blocks (axes, tubes, leaves); surface distance between meshes.
//! - [`model::allometry`]: forester's figures of a grown plant — stem diameter at breast height,
//!   crown base, leaf count and area, crown projection, leaf area index.
//! - [`model::lod`]: views, the export's level chain and the pruning maths (Cook et al. 2007).
//! - [`model::export`]: glTF 2.0 export, one call from skeleton to file.
//! - [`model::sky`]: the Preetham sky on the CPU; [`model::image_diff`]: CIELAB image
//!   comparison; [`model::heap`]: the counting allocator the binary installs.
//! - `render` (feature `render`): the wgpu renderer, offscreen rendering to images, and the
//!   error-budget fit that picks the cheapest detail for a view.
//! - `app` (feature `gui`): the editor, and its egui-free state for driving it headless.
//! - [`cli`]: the `sylva` command line, parsed once and run.
//!
//! # Layers
//!
//! `model` (pure: no GPU, no GUI) ← `render` ← `app` ← `cli`: each uses only those to its left.
//! Cargo features are the layers (none: model and CLI; `render`; `gui`, the default), and
//! `tests/suite/layers.rs` fails when a lower layer names a higher one or modules form a cycle.
//! ARCHITECTURE.md is the map.

#[cfg(feature = "gui")]
pub mod app;
pub mod cli;
pub mod model;
#[cfg(feature = "render")]
pub mod render;
