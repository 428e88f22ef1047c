//! Where a frame lands: a multisampled colour and depth pair resolved into a plain texture that
//! can be copied out (PNG) or sampled (the editor's viewport).

use super::{GpuContext, RenderError};

/// Samples per pixel: with alpha to coverage this smooths leaf cut-outs as well as edges.
pub const MSAA_SAMPLES: u32 = 4;
/// Depth format of the main pass.
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Colour and depth targets for one image size.
pub struct RenderTarget {
    /// Width (px).
    pub width: u32,
    /// Height (px).
    pub height: u32,
    /// Colour format.
    pub format: wgpu::TextureFormat,
    /// Samples per pixel of the colour and depth the pass draws into.
    pub samples: u32,
    /// Multisampled colour; with one sample, a view of `resolved` itself.
    pub msaa_view: wgpu::TextureView,
    /// Multisampled depth.
    pub depth_view: wgpu::TextureView,
    /// Single-sampled result.
    pub resolved: wgpu::Texture,
    /// View of `resolved`.
    pub resolved_view: wgpu::TextureView,
}

impl RenderTarget {
    /// Targets of `width × height` px in `format` with [`MSAA_SAMPLES`]; fails with the allowed
    /// range when the size is outside what the device supports.
    pub fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
        Self::with_samples(device, width, height, format, MSAA_SAMPLES)
    }

    /// The same with `samples` per pixel (1 draws straight into the resolved texture); the
    /// renderer drawing into it must have been made with the same count.
    pub fn with_samples(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
        samples: u32,
    ) -> Result<Self, RenderError> {
        check_size(device, width, height, 4)?;
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let make = |label: &str, format: wgpu::TextureFormat, samples: u32, usage: wgpu::TextureUsages| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let samples = samples.max(1);
        let depth = make("msaa depth", DEPTH_FORMAT, samples, attachment);
        let resolved = make(
            "resolved colour",
            format,
            1,
            attachment | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let msaa_view = if samples == 1 {
            resolved.create_view(&Default::default())
        } else {
            make("msaa colour", format, samples, attachment).create_view(&Default::default())
        };
        Ok(Self {
            width,
            height,
            format,
            samples,
            msaa_view,
            depth_view: depth.create_view(&Default::default()),
            resolved_view: resolved.create_view(&Default::default()),
            resolved,
        })
    }

    /// Width over height.
    pub fn aspect(&self) -> f32 {
        self.width as f32 / self.height as f32
    }
}

/// `Ok` when a `width × height` image of `bytes_per_pixel` fits the device's textures and can be
/// read back in one buffer; else the size error with the largest side allowed.
pub(crate) fn check_size(
    device: &wgpu::Device,
    width: u32,
    height: u32,
    bytes_per_pixel: u32,
) -> Result<(), RenderError> {
    let limits = device.limits();
    let max = limits.max_texture_dimension_2d;
    let readback_bytes = (bytes_per_pixel as u64 * width as u64)
        .next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64)
        * height as u64;
    if width == 0 || height == 0 || width > max || height > max || readback_bytes > limits.max_buffer_size {
        return Err(RenderError::Size { width, height, max });
    }
    Ok(())
}

/// A single-sampled `width × height` texture of `format` to draw into and read back
/// ([`read_texture`]).
pub(crate) fn readback_target(
    device: &wgpu::Device,
    label: &str,
    width: u32,
    height: u32,
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// Copies a single-sampled texture's first mip back to memory, rows tightly packed.
pub(crate) fn read_texture(
    gpu: &GpuContext,
    texture: &wgpu::Texture,
    bytes_per_pixel: u32,
) -> Result<Vec<u8>, RenderError> {
    let (width, height) = (texture.width(), texture.height());
    let row = bytes_per_pixel * width;
    let padded_row = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: padded_row as u64 * height as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    gpu.queue.submit([encoder.finish()]);
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    gpu.wait_idle()?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let data = slice
        .get_mapped_range()
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let mut out = Vec::with_capacity((row * height) as usize);
    for y in 0..height as usize {
        let start = y * padded_row as usize;
        out.extend_from_slice(&data[start..start + row as usize]);
    }
    drop(data);
    buffer.unmap();
    Ok(out)
}
