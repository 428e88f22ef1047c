//! A quick look at a skeleton without a GPU: front (x–y) and side (z–y) orthographic views drawn
//! as lines as thick as the branches, written to PNG. For eyeballing presets and tests.

use std::path::Path;

use glam::Vec2;
use image::{Rgb, RgbImage};

use crate::model::skeleton::Skeleton;

/// Draws `skel` into a `2·size × size` PNG at `path` (written atomically).
pub fn write_sketch(skel: &Skeleton, path: &Path, size: u32) -> Result<(), String> {
    let img = draw(skel, size);
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| format!("could not encode PNG: {e}"))?;
    crate::model::atomic_write::write_atomically(path, &bytes)
        .map_err(|(what, e)| format!("{what} failed: {e}: {}", path.display()))
}

/// Renders the two views.
pub fn draw(skel: &Skeleton, size: u32) -> RgbImage {
    let mut img = RgbImage::from_pixel(2 * size, size, Rgb([246, 244, 238]));
    let (mut lo, mut hi) = (glam::Vec3::splat(f32::INFINITY), glam::Vec3::splat(f32::NEG_INFINITY));
    for n in &skel.internodes {
        lo = lo.min(n.base_plant_m).min(n.tip_plant_m());
        hi = hi.max(n.base_plant_m).max(n.tip_plant_m());
    }
    if skel.is_empty() {
        return img;
    }
    let extent = (hi - lo).max_element().max(1e-3);
    let margin = 0.05 * size as f32;
    let scale = (size as f32 - 2.0 * margin) / extent;
    let ground_px = size as f32 - margin - (0.0 - lo.y) * scale;
    for x in 0..2 * size {
        let y = ground_px.round() as i64;
        if (0..size as i64).contains(&y) {
            img.put_pixel(x, y as u32, Rgb([150, 170, 120]));
        }
    }
    let centre = 0.5 * (lo + hi);
    for (view, offset) in [(0usize, 0.0f32), (1, size as f32)] {
        let to_px = |p: glam::Vec3| {
            let h = if view == 0 { p.x - centre.x } else { p.z - centre.z };
            Vec2::new(
                offset + 0.5 * size as f32 + h * scale,
                size as f32 - margin - (p.y - lo.y) * scale,
            )
        };
        for n in &skel.internodes {
            let shade = (40 + 30 * n.axis_order.min(5) as u32) as u8;
            let colour = Rgb([shade + 40, shade + 20, shade]);
            let r_px = (n.radius_m * scale).max(0.5);
            line(&mut img, to_px(n.base_plant_m), to_px(n.tip_plant_m()), r_px, colour);
        }
    }
    img
}

fn line(img: &mut RgbImage, a: Vec2, b: Vec2, r: f32, c: Rgb<u8>) {
    let steps = ((b - a).length() / 0.5).ceil().max(1.0) as usize;
    let ri = r.ceil() as i64;
    for k in 0..=steps {
        let p = a.lerp(b, k as f32 / steps as f32);
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if ((dx * dx + dy * dy) as f32) <= r * r + 0.25 {
                    let (x, y) = (p.x as i64 + dx, p.y as i64 + dy);
                    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
                        img.put_pixel(x as u32, y as u32, c);
                    }
                }
            }
        }
    }
}
