//! Alpha-tested coverage: the share of an image an alpha test keeps, and alpha rescaled so a
//! filtered image keeps a given share (leaf mips, impostor atlases).

use image::RgbaImage;

/// The share of texels whose alpha, scaled by `scale`, reaches `cutoff` (0..1).
pub(crate) fn coverage(img: &RgbaImage, cutoff: f32, scale: f32) -> f32 {
    let kept = img.pixels().filter(|p| p[3] as f32 / 255.0 * scale >= cutoff).count();
    kept as f32 / (img.width() * img.height()).max(1) as f32
}

/// `img` with alpha scaled so that `coverage` at `cutoff` is as near `target` as a scale can
/// make it (Castaño 2010, "Computing alpha mipmaps"): box filtering thins alpha-tested detail
/// (each mip keeps less above the cutoff), this gives it back.
pub(crate) fn keep_coverage(img: &RgbaImage, cutoff: f32, target: f32) -> RgbaImage {
    // Coverage grows with the scale: bisect it (a coarse level may need a large scale).
    let (mut lo, mut hi) = (0.0f32, 16.0f32);
    for _ in 0..24 {
        let mid = 0.5 * (lo + hi);
        if coverage(img, cutoff, mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let scale = hi;
    let mut out = img.clone();
    for p in out.pixels_mut() {
        p[3] = (p[3] as f32 * scale).round().clamp(0.0, 255.0) as u8;
    }
    out
}
