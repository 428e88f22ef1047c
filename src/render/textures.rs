//! The material textures on the GPU: the same PNGs the export embeds, with a mip chain made
//! here (box filter, premultiplied so cut-away texels do not bleed their colour into the edge;
//! leaf mips rescale alpha to keep their alpha-tested coverage).

use crate::model::preset::{BarkKind, LeafShape};
use crate::model::textures::alpha_coverage::{coverage, keep_coverage};
use crate::model::textures::{bark_pngs, leaf_albedo_png};
use image::RgbaImage;

/// The project's own PNG, decoded (the texture tests prove every one decodes).
fn decode(png: &[u8]) -> RgbaImage {
    image::load_from_memory(png)
        .expect("the project's own PNG decodes")
        .to_rgba8()
}

/// A bark kind's albedo (sRGB) and normal map (linear), with box-filtered mips.
pub(super) fn upload_bark(device: &wgpu::Device, queue: &wgpu::Queue, kind: BarkKind) -> [wgpu::TextureView; 2] {
    let (albedo, normal) = bark_pngs(kind);
    [
        upload(
            device,
            queue,
            "bark albedo",
            &decode(albedo),
            wgpu::TextureFormat::Rgba8UnormSrgb,
            Alpha::Coverage(None),
        ),
        upload(
            device,
            queue,
            "bark normal",
            &decode(normal),
            wgpu::TextureFormat::Rgba8Unorm,
            Alpha::Coverage(None),
        ),
    ]
}

/// A leaf shape's albedo (sRGB) whose mips keep the full image's alpha-tested coverage at
/// `alpha_cutoff` (so thin needles and narrow blades do not vanish in the distance).
pub(super) fn upload_leaf(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    shape: LeafShape,
    alpha_cutoff: f32,
) -> wgpu::TextureView {
    let image = decode(leaf_albedo_png(shape));
    upload(
        device,
        queue,
        "leaf albedo",
        &image,
        wgpu::TextureFormat::Rgba8UnormSrgb,
        Alpha::Coverage(Some(alpha_cutoff)),
    )
}

/// An impostor's atlas: its albedo (sRGB; colour weighted by coverage in the mips, which keep
/// the alpha-tested coverage at the MASK cutoff ½ as leaf mips do) and its normals (linear; the
/// alpha is the leaf share, data like the normal, so all four channels are averaged alike: the
/// cut-away texels already hold their neighbours' values).
pub(super) fn upload_impostor(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    albedo: &RgbaImage,
    normal: &RgbaImage,
) -> [wgpu::TextureView; 2] {
    [
        upload(
            device,
            queue,
            "impostor albedo",
            albedo,
            wgpu::TextureFormat::Rgba8UnormSrgb,
            Alpha::Coverage(Some(0.5)),
        ),
        upload(
            device,
            queue,
            "impostor normal",
            normal,
            wgpu::TextureFormat::Rgba8Unorm,
            Alpha::Data,
        ),
    ]
}

/// What a texture's alpha holds, which decides how its mips are filtered.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Alpha {
    /// Coverage: colour is weighted by it; with a cutoff, each mip keeps the base level's
    /// alpha-tested coverage at that cutoff.
    Coverage(Option<f32>),
    /// Data of its own: all four channels are averaged alike.
    Data,
}

/// Halves an image with a 2×2 box filter, weighting colour by alpha when it is coverage (so
/// cut-away texels lend the edge no colour) and, for sRGB images, averaging in linear light.
fn half(img: &RgbaImage, srgb: bool, alpha: Alpha) -> RgbaImage {
    let decode = |c: u8| {
        let c = c as f32 / 255.0;
        if !srgb {
            c
        } else if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    let encode = |c: f32| {
        let c = c.clamp(0.0, 1.0);
        let e = if !srgb {
            c
        } else if c <= 0.0031308 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        };
        (e * 255.0).round() as u8
    };
    let (w, h) = ((img.width() / 2).max(1), (img.height() / 2).max(1));
    RgbaImage::from_fn(w, h, |x, y| {
        let (mut sum, mut sum_weight) = ([0.0f32; 4], 0.0f32);
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let p = img.get_pixel((2 * x + dx).min(img.width() - 1), (2 * y + dy).min(img.height() - 1));
            let a = p[3] as f32 / 255.0;
            let a_weight = if alpha == Alpha::Data { 1.0 } else { a };
            for c in 0..3 {
                sum[c] += decode(p[c]) * a_weight;
            }
            sum[3] += a;
            sum_weight += a_weight;
        }
        let colour = |c: usize| {
            if sum_weight > 0.0 {
                encode(sum[c] / sum_weight)
            } else {
                0
            }
        };
        image::Rgba([colour(0), colour(1), colour(2), (sum[3] / 4.0 * 255.0).round() as u8])
    })
}

/// Uploads `img` with a full mip chain filtered as its `alpha` says.
fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    img: &RgbaImage,
    format: wgpu::TextureFormat,
    alpha: Alpha,
) -> wgpu::TextureView {
    let cutoff = match alpha {
        Alpha::Coverage(cutoff) => cutoff,
        Alpha::Data => None,
    };
    let target = cutoff.map(|c| (c, coverage(img, c, 1.0)));
    let levels = 32 - img.width().max(img.height()).leading_zeros();
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: img.width(),
            height: img.height(),
            depth_or_array_layers: 1,
        },
        mip_level_count: levels,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let mut level_img = img.clone();
    for level in 0..levels {
        // Each level is halved from the one before as filtered, not as rescaled, so scales do
        // not compound.
        let written = match target {
            Some((cutoff, share)) if level > 0 => keep_coverage(&level_img, cutoff, share),
            _ => level_img.clone(),
        };
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: level,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &written,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * level_img.width()),
                rows_per_image: Some(level_img.height()),
            },
            wgpu::Extent3d {
                width: level_img.width(),
                height: level_img.height(),
                depth_or_array_layers: 1,
            },
        );
        level_img = half(&level_img, format.is_srgb(), alpha);
    }
    texture.create_view(&wgpu::TextureViewDescriptor::default())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leaf_mips_keep_their_alpha_tested_coverage() {
        // Needles are a few texels wide: box filtering pulls their alpha below the cutoff, so a
        // plain mip chain loses many of them; rescaled mips keep the full image's share.
        for shape in [LeafShape::SpruceShoot, LeafShape::PineShoot] {
            let full = decode(leaf_albedo_png(shape));
            let target = coverage(&full, 0.5, 1.0);
            let mut level = full.clone();
            for _ in 0..4 {
                level = half(&level, true, Alpha::Coverage(None));
            }
            assert_eq!(level.dimensions(), (16, 16));
            let plain = coverage(&level, 0.5, 1.0);
            let kept = coverage(&keep_coverage(&level, 0.5, target), 0.5, 1.0);
            assert!(plain < 0.8 * target, "{shape:?}: plain mips keep {plain} of {target}");
            // One 16² texel is 0.4 % of the level: within two of the target.
            assert!(
                (kept - target).abs() < 2.0 / 256.0,
                "{shape:?}: rescaled mips keep {kept} of {target}"
            );
        }
    }

    #[test]
    fn mips_average_in_linear_light_and_ignore_cut_away_colour() {
        let checker = RgbaImage::from_fn(2, 2, |x, y| {
            let v = if (x + y) % 2 == 0 { 0 } else { 255 };
            image::Rgba([v, v, v, 255])
        });
        // Half black, half white in linear light is 0.5, which sRGB encodes as 188.
        assert_eq!(half(&checker, true, Alpha::Coverage(None)).get_pixel(0, 0)[0], 188);
        assert_eq!(half(&checker, false, Alpha::Coverage(None)).get_pixel(0, 0)[0], 128);
        // A cut-away (alpha 0) texel lends no colour, only coverage.
        let edge = RgbaImage::from_fn(2, 2, |x, _| {
            if x == 0 {
                image::Rgba([0, 200, 0, 255])
            } else {
                image::Rgba([255, 0, 255, 0])
            }
        });
        let p = *half(&edge, true, Alpha::Coverage(None)).get_pixel(0, 0);
        assert_eq!((p[0], p[1], p[2], p[3]), (0, 200, 0, 128));
    }
}
