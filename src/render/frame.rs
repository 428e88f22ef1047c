//! The per-frame uniform block, laid out as `Frame` in shaders/common.wgsl.

use bytemuck::{Pod, Zeroable};

/// Every per-frame value the shaders read; all fields are 16-byte aligned vectors and matrices,
/// so the Rust and WGSL layouts agree without padding rules.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub(crate) struct FrameUniform {
    /// Clip from world (camera).
    pub clip_from_world: [[f32; 4]; 4],
    /// World from clip (the sky pass's view rays).
    pub world_from_clip: [[f32; 4]; 4],
    /// Shadow-map clip from world.
    pub light_clip_from_world: [[f32; 4]; 4],
    /// xyz camera position (m); w exposure (display units per cd/m²).
    pub camera_pos_m: [f32; 4],
    /// xyz unit direction toward the sun; w shadow-map texel size (m).
    pub sun_dir: [f32; 4],
    /// rgb sun illuminance at normal incidence (lux); w 1 when leaves are alpha-tested (one
    /// sample per pixel).
    pub sun_lux: [f32; 4],
    /// rgb horizontal sky illuminance (lux); w 1 when the shader must encode sRGB.
    pub sky_lux: [f32; 4],
    /// rgb ground albedo; w half the ground square's side (m).
    pub ground: [f32; 4],
    /// rgb leaf base colour factor; w alpha cutoff.
    pub leaf_colour: [f32; 4],
    /// rgb diffuse transmission colour; w diffuse transmission factor.
    pub leaf_transmission: [f32; 4],
    /// rgb bark base colour factor; w shadow normal offset (texels).
    pub bark_colour: [f32; 4],
    /// x kept leaf fraction λ; y transition half-width; z leaf count; w leaf area factor k.
    pub pruning: [f32; 4],
    /// x turbidity; y twilight factor; z sun disc on (1/0); w ground grid spacing (m, 0 = none).
    pub sky: [f32; 4],
    /// Leaf contrast correction: x factor α on each leaf's departure from the mean shading (1 =
    /// off); y, z the plant's mean sun cosine on the seen side and through it; w mean `up`
    /// weight of the seen side's ambient.
    pub leaf_contrast: [f32; 4],
    /// x billboards of the impostor drawn (0 when none is); yzw unused.
    pub impostor: [f32; 4],
    /// x wind strength (0 = still); y time (s); z gust frequency (Hz); w unused
    /// ([`crate::model::wind::WindSettings::uniform`]).
    pub wind: [f32; 4],
    /// xyz unit horizontal direction the wind blows toward; w unused.
    pub wind_direction: [f32; 4],
    /// xyz: the drawn plant's trunk base (m), which the wind's main bend turns about (the origin
    /// but for a stand's plants, drawn where they stand); w unused.
    pub wind_origin: [f32; 4],
}

/// Size of the block on the GPU (bytes).
pub(crate) const FRAME_UNIFORM_BYTES: u64 = std::mem::size_of::<FrameUniform>() as u64;
