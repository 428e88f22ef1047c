//! The wgpu preview renderer (`render` feature): Preetham sky, sun shadow map, bark with normal
//! maps, alpha-tested translucent leaves pruned stochastically on the GPU, and a ground that
//! receives the shadow. wgpu only, no egui: the editor embeds the same renderer.
//!
//! Long-lived state ([`PlantRenderer`]: pipelines, material textures, shadow map, frame uniform)
//! is apart from per-plant draw data ([`PlantDrawData`]: buffers) and per-size targets
//! ([`RenderTarget`]). A frame is: [`PlantRenderer::prepare`] (uniforms), then
//! [`PlantRenderer::encode`] (shadow pass, main pass) into any colour view the caller owns.
//!
//! Light is physical: sky radiance in cd/m² from the sky model, the sun's and the sky's
//! illuminance in lux, exposure from the scene's illuminance (an incident-light meter reading,
//! EV₁₀₀ = log₂(E·100/250), with half of each stop below daylight left dark) or fixed, then the
//! ACES filmic curve (Narkowicz's fit) and sRGB.

mod bindings;
pub mod budget;
pub mod camera;
mod draw_data;
pub(crate) mod frame;
pub mod gpu;
pub mod impostor;
pub mod lighting;
pub mod offscreen;
mod pipelines;
pub mod renderer;
pub(crate) mod shaders;
pub(crate) mod shadow;
pub mod target;
mod textures;
pub mod triangle_budget;

pub use camera::OrbitCamera;
pub use draw_data::PlantDrawData;
pub use gpu::GpuContext;
pub use lighting::{Exposure, Lighting};
pub use renderer::{PlantRenderer, PreparedFrame, RenderSettings, StandFrame};
pub use target::RenderTarget;

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter at all (no GPU and no software Vulkan driver).
    #[error(
        "no GPU adapter found: install a Vulkan driver (on Debian/Ubuntu without a GPU: \
         `apt-get install mesa-vulkan-drivers libvulkan1` for the lavapipe software renderer)"
    )]
    NoAdapter,
    /// The adapter refused to make a device.
    #[error("the GPU adapter {adapter} could not make a device: {source}")]
    Device {
        /// Adapter name.
        adapter: String,
        /// wgpu's reason.
        source: wgpu::RequestDeviceError,
    },
    /// A target size outside what the adapter supports.
    #[error(
        "image size {width}×{height} px is more than this GPU can draw and read back (at most {max} px per side, and one buffer for the whole image)"
    )]
    Size {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Largest side the adapter supports.
        max: u32,
    },
    /// The sky settings are outside the model's range.
    #[error("{0}")]
    Sky(#[from] crate::model::sky::SkyError),
    /// Reading the image back from the GPU failed.
    #[error("reading the image back from the GPU failed: {0}")]
    Readback(String),
    /// wgpu reported a validation or out-of-memory error.
    #[error("the GPU reported an error: {0}")]
    Gpu(String),
    /// A renderer setting outside what it supports (names the setting and what is expected).
    #[error("{0}")]
    Setting(String),
}
