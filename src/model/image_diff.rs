//! How different two renders of the same view look: CIELAB ΔE (CIE76) per pixel, and the plant's
//! coverage — the pixels where a render differs from the same view without the plant — with the
//! silhouette difference (pixels covered in one render only, over pixels covered in either).

use image::RgbaImage;

/// A colour in CIELAB (D65 white).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lab {
    /// Lightness, 0–100.
    pub l: f32,
    /// Green–red.
    pub a: f32,
    /// Blue–yellow.
    pub b: f32,
}

/// ΔE at or above which a pixel counts as covered by the plant (about two just-noticeable
/// differences: the background's own noise stays below it).
pub const COVERAGE_DELTA_E: f32 = 4.6;

/// Side of the blocks of [`ImageDiff::block_delta_e`] (px).
pub const BLOCK_PX: u32 = 4;

fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb8(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// CIELAB of an 8-bit sRGB colour.
pub fn srgb8_to_lab(rgb: [u8; 3]) -> Lab {
    let (r, g, b) = (srgb_to_linear(rgb[0]), srgb_to_linear(rgb[1]), srgb_to_linear(rgb[2]));
    // sRGB (D65) to XYZ, normalised by the D65 white.
    let x = (0.412_456_4 * r + 0.357_576_1 * g + 0.180_437_5 * b) / 0.950_47;
    let y = 0.212_672_9 * r + 0.715_152_2 * g + 0.072_175 * b;
    let z = (0.019_333_9 * r + 0.119_192 * g + 0.950_304_1 * b) / 1.088_83;
    let f = |t: f32| {
        const D: f32 = 6.0 / 29.0;
        if t > D * D * D {
            t.cbrt()
        } else {
            t / (3.0 * D * D) + 4.0 / 29.0
        }
    };
    let (fx, fy, fz) = (f(x), f(y), f(z));
    Lab {
        l: 116.0 * fy - 16.0,
        a: 500.0 * (fx - fy),
        b: 200.0 * (fy - fz),
    }
}

/// CIE76 colour difference.
pub fn delta_e(p: Lab, q: Lab) -> f32 {
    ((p.l - q.l).powi(2) + (p.a - q.a).powi(2) + (p.b - q.b).powi(2)).sqrt()
}

/// How a render differs from a reference render of the same view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDiff {
    /// Mean ΔE over the pixels covered in either render (the plant's area, not the sky's).
    pub mean_delta_e: f32,
    /// 95th percentile ΔE over the same pixels.
    pub p95_delta_e: f32,
    /// Mean ΔE of [`BLOCK_PX`]² blocks (colours averaged in linear light first) over blocks the
    /// plant touches in either image: appearance once single leaves are below what the eye
    /// resolves, where per-pixel ΔE still counts every leaf that moved.
    pub block_delta_e: f32,
    /// Fraction of the image the plant covers in the reference.
    pub coverage_reference: f32,
    /// Fraction of the image the plant covers in the render.
    pub coverage: f32,
    /// Pixels covered in exactly one of the two, over pixels covered in either (0 = the same
    /// silhouette, 1 = disjoint).
    pub silhouette_difference: f32,
}

/// Compares `image` with `reference`; `background` is the same view without the plant and
/// decides which pixels the plant covers. All three must have the same size.
pub fn compare(image: &RgbaImage, reference: &RgbaImage, background: &RgbaImage) -> Result<ImageDiff, String> {
    if image.dimensions() != reference.dimensions() || background.dimensions() != reference.dimensions() {
        return Err(format!(
            "images differ in size: {:?}, {:?} and background {:?}",
            image.dimensions(),
            reference.dimensions(),
            background.dimensions()
        ));
    }
    let lab = |p: &image::Rgba<u8>| srgb8_to_lab([p[0], p[1], p[2]]);
    let (mut covered_ref, mut covered, mut either, mut one) = (0usize, 0usize, 0usize, 0usize);
    let mut errors = Vec::new();
    for ((p, q), bg) in image.pixels().zip(reference.pixels()).zip(background.pixels()) {
        let (lp, lq, lb) = (lab(p), lab(q), lab(bg));
        let in_image = delta_e(lp, lb) >= COVERAGE_DELTA_E;
        let in_ref = delta_e(lq, lb) >= COVERAGE_DELTA_E;
        covered += in_image as usize;
        covered_ref += in_ref as usize;
        if in_image || in_ref {
            either += 1;
            one += (in_image != in_ref) as usize;
            errors.push(delta_e(lp, lq));
        }
    }
    let n = (image.width() as usize * image.height() as usize).max(1) as f32;
    errors.sort_by(f32::total_cmp);
    let mean = if errors.is_empty() {
        0.0
    } else {
        errors.iter().sum::<f32>() / errors.len() as f32
    };
    let p95 = errors
        .get(((errors.len().saturating_sub(1)) as f32 * 0.95).round() as usize)
        .copied()
        .unwrap_or(0.0);
    Ok(ImageDiff {
        mean_delta_e: mean,
        p95_delta_e: p95,
        block_delta_e: block_delta_e(image, reference, background),
        coverage_reference: covered_ref as f32 / n,
        coverage: covered as f32 / n,
        silhouette_difference: if either == 0 { 0.0 } else { one as f32 / either as f32 },
    })
}

/// See [`ImageDiff::block_delta_e`].
fn block_delta_e(image: &RgbaImage, reference: &RgbaImage, background: &RgbaImage) -> f32 {
    let (w, h) = image.dimensions();
    let mean = |img: &RgbaImage, bx: u32, by: u32| {
        let mut sum = [0f32; 3];
        let mut n = 0.0;
        for y in by..(by + BLOCK_PX).min(h) {
            for x in bx..(bx + BLOCK_PX).min(w) {
                let p = img.get_pixel(x, y);
                for c in 0..3 {
                    sum[c] += srgb_to_linear(p[c]);
                }
                n += 1.0;
            }
        }
        srgb8_to_lab(sum.map(|s| linear_to_srgb8(s / n)))
    };
    let (mut total, mut blocks) = (0.0f32, 0usize);
    for by in (0..h).step_by(BLOCK_PX as usize) {
        for bx in (0..w).step_by(BLOCK_PX as usize) {
            let (a, r, b) = (mean(image, bx, by), mean(reference, bx, by), mean(background, bx, by));
            if delta_e(a, b) >= COVERAGE_DELTA_E || delta_e(r, b) >= COVERAGE_DELTA_E {
                total += delta_e(a, r);
                blocks += 1;
            }
        }
    }
    if blocks == 0 { 0.0 } else { total / blocks as f32 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lab_check_values() {
        // Reference values for sRGB primaries (D65, CIE 1976): white, black, red, green, blue.
        let cases = [
            ([255, 255, 255], (100.0, 0.0, 0.0)),
            ([0, 0, 0], (0.0, 0.0, 0.0)),
            ([255, 0, 0], (53.24, 80.09, 67.20)),
            ([0, 255, 0], (87.73, -86.18, 83.18)),
            ([0, 0, 255], (32.30, 79.19, -107.86)),
            ([128, 128, 128], (53.59, 0.0, 0.0)),
        ];
        for (rgb, (l, a, b)) in cases {
            let c = srgb8_to_lab(rgb);
            assert!(
                (c.l - l).abs() < 0.05 && (c.a - a).abs() < 0.1 && (c.b - b).abs() < 0.1,
                "{rgb:?}: {c:?}"
            );
        }
    }

    fn filled(w: u32, h: u32, rgb: [u8; 3]) -> RgbaImage {
        RgbaImage::from_pixel(w, h, image::Rgba([rgb[0], rgb[1], rgb[2], 255]))
    }

    #[test]
    fn identical_renders_differ_by_nothing_and_a_moved_plant_by_its_silhouette() {
        let bg = filled(10, 10, [100, 150, 220]);
        let mut plant = bg.clone();
        for x in 0..5 {
            for y in 0..10 {
                plant.put_pixel(x, y, image::Rgba([40, 90, 30, 255]));
            }
        }
        let d = compare(&plant, &plant, &bg).unwrap();
        assert_eq!(d.mean_delta_e, 0.0);
        assert_eq!(d.silhouette_difference, 0.0);
        assert!((d.coverage - 0.5).abs() < 1e-6);
        // Shifted by one column: 2 of 6 covered columns differ.
        let mut moved = bg.clone();
        for x in 1..6 {
            for y in 0..10 {
                moved.put_pixel(x, y, image::Rgba([40, 90, 30, 255]));
            }
        }
        let d = compare(&moved, &plant, &bg).unwrap();
        assert!((d.silhouette_difference - 2.0 / 6.0).abs() < 1e-6, "{d:?}");
        assert!(d.mean_delta_e > 10.0);
        // A checkerboard of leaf and sky against its half-and-half blend: every pixel differs,
        // but 4×4 blocks average to the same colour.
        let mut checker = bg.clone();
        let mut blend = bg.clone();
        let leaf = [40u8, 90, 30];
        let sky = [100u8, 150, 220];
        let mixed: [u8; 3] =
            std::array::from_fn(|c| linear_to_srgb8(0.5 * (srgb_to_linear(leaf[c]) + srgb_to_linear(sky[c]))));
        for y in 0..8 {
            for x in 0..8 {
                let p = if (x + y) % 2 == 0 { leaf } else { sky };
                checker.put_pixel(x, y, image::Rgba([p[0], p[1], p[2], 255]));
                blend.put_pixel(x, y, image::Rgba([mixed[0], mixed[1], mixed[2], 255]));
            }
        }
        let d = compare(&checker, &blend, &bg).unwrap();
        assert!(d.mean_delta_e > 5.0, "{d:?}");
        assert!(d.block_delta_e < 1.0, "{d:?}");
        // No plant at all in either: nothing covered, no error.
        let d = compare(&bg, &bg, &bg).unwrap();
        assert_eq!((d.coverage, d.mean_delta_e, d.silhouette_difference), (0.0, 0.0, 0.0));
        assert!(compare(&filled(2, 2, [0; 3]), &bg, &bg).is_err());
    }
}
