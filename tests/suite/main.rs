//! Sylva's integration tests, in one binary: one link of the crate instead of one per file,
//! and every test in one parallel run. Each module is one area; `support` holds the fixtures.
//! (`tests/heap.rs` stays a binary of its own: it installs a global allocator.)

mod support;

mod budget;
mod cli;
mod determinism;
mod editor;
mod editor_scenes;
mod export;
mod extremes;
mod impostor;
mod invariants;
mod layers;
mod layouts;
mod mesh;
mod preset_docs;
mod preset_schema;
mod presets;
mod quantize;
mod render;
mod sky;
mod species;
mod stand_tiles;
mod stands;
mod stands_render;
mod wind;
