//! The textures in assets/ are the generator's output (so anyone can rebuild them), and they tile.
//! Regenerate with `SYLVA_BLESS=1 cargo test --release --lib textures`.

use super::generator::generate_all;
use super::{BARK_ALBEDO_PNG, BARK_NORMAL_PNG, LEAF_ALBEDO_PNG};

#[test]
fn assets_match_the_generator() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    for (name, bytes) in generate_all() {
        let path = dir.join(name);
        if std::env::var_os("SYLVA_BLESS").is_some() {
            std::fs::write(&path, &bytes).unwrap();
        }
        let on_disk = image::open(&path).unwrap_or_else(|e| panic!("{e}: {}", path.display()));
        let fresh = image::load_from_memory(&bytes).unwrap();
        assert!(
            on_disk.as_bytes() == fresh.as_bytes(),
            "{} is stale: run SYLVA_BLESS=1 cargo test --release --lib textures",
            path.display()
        );
    }
}

#[test]
fn embedded_textures_decode_with_the_expected_channels() {
    let bark = image::load_from_memory(BARK_ALBEDO_PNG).unwrap();
    assert_eq!((bark.width(), bark.height()), (256, 512));
    let normal = image::load_from_memory(BARK_NORMAL_PNG).unwrap().to_rgb8();
    // A normal map's blue channel (z) is always the largest component's side: z > 0.
    assert!(normal.pixels().all(|p| p[2] > 128));
    let leaf = image::load_from_memory(LEAF_ALBEDO_PNG).unwrap().to_rgba8();
    let opaque = leaf.pixels().filter(|p| p[3] == 255).count() as f32 / (256.0 * 256.0);
    assert!((0.3..0.8).contains(&opaque), "leaf coverage {opaque}");
    // Corners are transparent; the blade's middle is opaque.
    assert_eq!(leaf.get_pixel(0, 0)[3], 0);
    assert_eq!(leaf.get_pixel(128, 128)[3], 255);
}

#[test]
fn bark_tiles_without_a_seam() {
    let bark = image::load_from_memory(BARK_ALBEDO_PNG).unwrap().to_rgb8();
    let (w, h) = bark.dimensions();
    // Differences across the wrap are no larger than between neighbouring columns inside.
    let diff = |x0: u32, x1: u32| -> f64 {
        (0..h)
            .map(|y| (bark.get_pixel(x0, y)[1] as f64 - bark.get_pixel(x1, y)[1] as f64).abs())
            .sum::<f64>()
            / h as f64
    };
    let wrap = diff(w - 1, 0);
    let inside = (1..w).map(|x| diff(x - 1, x)).sum::<f64>() / (w - 1) as f64;
    assert!(wrap < 3.0 * inside + 1.0, "wrap {wrap} vs inside {inside}");
}
