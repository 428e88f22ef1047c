//! wgpu preview renderer.
