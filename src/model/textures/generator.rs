//! The texture generator: periodic value noise for bark (albedo and a tangent-space normal map
//! from the same height field) and a drawn leaf blade with alpha. Deterministic, so anyone can
//! rebuild `assets/` and check it.

use image::{Rgb, RgbImage, Rgba, RgbaImage};

use super::{ALL_BARK_KINDS, ALL_LEAF_SHAPES, BARK_SIZE_PX, LEAF_SIZE_PX, bark_file_names, leaf_file_name};
use crate::model::preset::{BarkKind, LeafShape};
use crate::model::seed::mix64;

mod bark_kinds;
mod blades;
mod cells;
mod needles;
mod outline;
mod raster;

/// Value noise on a lattice that wraps every `period` cells in x and y, so the texture tiles.
fn periodic_noise(x: f32, y: f32, period: (u32, u32), salt: u64) -> f32 {
    let (xi, yi) = (x.floor(), y.floor());
    let (fx, fy) = (x - xi, y - yi);
    let lattice = |i: i64, j: i64| {
        let i = i.rem_euclid(period.0 as i64) as u64;
        let j = j.rem_euclid(period.1 as i64) as u64;
        (mix64(salt ^ (i << 32 | j)) >> 40) as f32 / (1u64 << 24) as f32
    };
    let smooth = |t: f32| t * t * (3.0 - 2.0 * t);
    let (sx, sy) = (smooth(fx), smooth(fy));
    let (i, j) = (xi as i64, yi as i64);
    let top = lattice(i, j) + (lattice(i + 1, j) - lattice(i, j)) * sx;
    let bottom = lattice(i, j + 1) + (lattice(i + 1, j + 1) - lattice(i, j + 1)) * sx;
    top + (bottom - top) * sy
}

/// Bark height in [0, 1] at texel (x, y): plates split by furrows running along v.
fn bark_height(x: u32, y: u32) -> f32 {
    let (w, h) = BARK_SIZE_PX;
    let (u, v) = (x as f32 / w as f32, y as f32 / h as f32);
    // Furrows: a ridge function of noise stretched along v (few cells along, many around).
    let warp = 0.08 * periodic_noise(u * 4.0, v * 8.0, (4, 8), 0xA11);
    let plates = periodic_noise((u + warp) * 10.0, v * 3.0, (10, 3), 0xB44C);
    let furrow = 1.0 - (2.0 * plates - 1.0).abs();
    let mut detail = 0.0;
    let mut amp = 0.5;
    for octave in 0..4u32 {
        let cells = (16u32 << octave, 16u32 << octave);
        detail += amp * periodic_noise(u * cells.0 as f32, v * cells.1 as f32, cells, 0xDE7 + octave as u64);
        amp *= 0.5;
    }
    (0.75 * furrow.powf(0.5) + 0.25 * detail).clamp(0.0, 1.0)
}

/// The bark albedo image.
pub(crate) fn bark_albedo() -> RgbImage {
    let (w, h) = BARK_SIZE_PX;
    RgbImage::from_fn(w, h, |x, y| {
        let t = bark_height(x, y);
        let speck = periodic_noise(x as f32 * 0.5, y as f32 * 0.5, (w / 2, h / 2), 0x5EC) * 0.15;
        let dark = [34.0, 26.0, 21.0];
        let light = [150.0, 132.0, 110.0];
        let c = |k: usize| (dark[k] + (light[k] - dark[k]) * (t * t * 0.9 + speck)).clamp(0.0, 255.0) as u8;
        Rgb([c(0), c(1), c(2)])
    })
}

/// The bark normal map: central differences of the height field (wrapping), OpenGL green-up.
pub(crate) fn bark_normal() -> RgbImage {
    let (w, h) = BARK_SIZE_PX;
    let height = |x: i64, y: i64| bark_height(x.rem_euclid(w as i64) as u32, y.rem_euclid(h as i64) as u32);
    let strength = 3.0;
    RgbImage::from_fn(w, h, |x, y| {
        let (x, y) = (x as i64, y as i64);
        let dx = (height(x + 1, y) - height(x - 1, y)) * strength;
        // Image rows grow downward; green is +y up the image.
        let dy = (height(x, y - 1) - height(x, y + 1)) * strength;
        let n = glam::Vec3::new(-dx, -dy, 1.0).normalize();
        let enc = |c: f32| ((c * 0.5 + 0.5) * 255.0).round() as u8;
        Rgb([enc(n.x), enc(n.y), enc(n.z)])
    })
}

/// The leaf image: a pointed oval blade with a midrib and side veins, alpha 0 outside.
pub(crate) fn leaf_albedo() -> RgbaImage {
    let s = LEAF_SIZE_PX as f32;
    RgbaImage::from_fn(LEAF_SIZE_PX, LEAF_SIZE_PX, |x, y| {
        // Blade coordinates: t from the petiole (0, bottom) to the tip (1, top); a across.
        let t = 1.0 - (y as f32 + 0.5) / s;
        let a = ((x as f32 + 0.5) / s - 0.5) * 2.0;
        let blade_t = ((t - 0.06) / 0.92).clamp(0.0, 1.0);
        let half_width = 0.92 * (std::f32::consts::PI * blade_t).sin().powf(0.8) * (1.0 - 0.25 * blade_t);
        let inside_blade = t > 0.06 && t < 0.98 && a.abs() < half_width;
        let petiole = t <= 0.08 && a.abs() < 0.035;
        if !(inside_blade || petiole) {
            return Rgba([60, 90, 40, 0]);
        }
        let edge = if inside_blade {
            ((half_width - a.abs()) * s * 0.5).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let midrib = (1.0 - a.abs() / 0.03).max(0.0);
        let vein_phase = (t * 9.0 - a.abs() * 3.0).fract();
        let vein = if (vein_phase - 0.5).abs() < 0.06 && a.abs() > 0.05 {
            0.5
        } else {
            0.0
        };
        let mottle = periodic_noise(x as f32 / 16.0, y as f32 / 16.0, (16, 16), 0x1EAF) - 0.5;
        let base = [62.0, 118.0, 38.0];
        let lift = 0.25 * midrib + 0.12 * vein + 0.12 * mottle + 0.1 * t;
        let c = |k: usize| (base[k] * (1.0 + lift)).clamp(0.0, 255.0) as u8;
        Rgba([c(0), c(1), c(2), (255.0 * edge) as u8])
    })
}

/// Every texture as (file name in assets/, PNG bytes encoded now).
pub(crate) fn generate_all() -> Vec<(&'static str, Vec<u8>)> {
    let png = |img: image::DynamicImage| {
        let mut bytes = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
            .expect("encoding a PNG into memory cannot fail");
        bytes
    };
    let mut out = Vec::new();
    for kind in ALL_BARK_KINDS {
        let (albedo, normal) = bark_pair(kind);
        let (albedo_name, normal_name) = bark_file_names(kind);
        out.push((albedo_name, png(albedo.into())));
        out.push((normal_name, png(normal.into())));
    }
    for shape in ALL_LEAF_SHAPES {
        out.push((leaf_file_name(shape), png(leaf_image(shape).into())));
    }
    out
}

/// A bark kind's albedo and normal map.
pub(crate) fn bark_pair(kind: BarkKind) -> (RgbImage, RgbImage) {
    bark_kinds::bark_images(kind).unwrap_or_else(|| (bark_albedo(), bark_normal()))
}

/// A leaf shape's card image.
pub(crate) fn leaf_image(shape: LeafShape) -> RgbaImage {
    blades::blade_albedo(shape)
        .or_else(|| needles::shoot_albedo(shape))
        .unwrap_or_else(leaf_albedo)
}
