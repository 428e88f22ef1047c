//! The WGSL sources, loaded from one place. `common.wgsl` (frame uniform, sky model, tone map)
//! is prepended to each pass's file because WGSL has no include.

/// Shared declarations and functions.
pub const COMMON_WGSL: &str = include_str!("../../shaders/common.wgsl");
/// The sky pass.
pub const SKY_WGSL: &str = include_str!("../../shaders/sky.wgsl");
/// Bark, leaves, ground and their shadow passes.
pub const PLANT_WGSL: &str = include_str!("../../shaders/plant.wgsl");

/// Every file under `shaders/`, by file name, for tests that check none is left out.
pub const FILES: [(&str, &str); 3] = [
    ("common.wgsl", COMMON_WGSL),
    ("sky.wgsl", SKY_WGSL),
    ("plant.wgsl", PLANT_WGSL),
];

/// The modules the renderer compiles: (label, full source).
pub fn modules() -> [(&'static str, String); 2] {
    [
        ("sky", format!("{COMMON_WGSL}\n{SKY_WGSL}")),
        ("plant", format!("{COMMON_WGSL}\n{PLANT_WGSL}")),
    ]
}
