//! The WGSL sources, loaded from one place. `common.wgsl` (frame uniform, sky model, tone map)
//! is prepended to each pass's file because WGSL has no include.

/// Shared declarations and functions.
pub(crate) const COMMON_WGSL: &str = include_str!("../../shaders/common.wgsl");
/// The sky pass.
pub(crate) const SKY_WGSL: &str = include_str!("../../shaders/sky.wgsl");
/// The wind's displacement (model::wind::bend mirrored), used by the plant passes.
pub(crate) const WIND_WGSL: &str = include_str!("../../shaders/wind.wgsl");
/// Bark, leaves, ground and their shadow passes.
pub(crate) const PLANT_WGSL: &str = include_str!("../../shaders/plant.wgsl");

/// Every file under `shaders/`, by file name, for tests that check none is left out.
#[cfg(test)]
pub(crate) const FILES: [(&str, &str); 4] = [
    ("common.wgsl", COMMON_WGSL),
    ("sky.wgsl", SKY_WGSL),
    ("plant.wgsl", PLANT_WGSL),
    ("wind.wgsl", WIND_WGSL),
];

/// The wind's WGSL as the plant module has it: the Rust constants, then `wind.wgsl`.
pub(crate) fn wind_source() -> String {
    format!("{}\n{WIND_WGSL}", crate::model::wind::bend::wgsl_constants())
}

/// The modules the renderer compiles: (label, full source).
pub(crate) fn modules() -> [(&'static str, String); 2] {
    [
        ("sky", format!("{COMMON_WGSL}\n{SKY_WGSL}")),
        ("plant", format!("{COMMON_WGSL}\n{}\n{PLANT_WGSL}", wind_source())),
    ]
}

#[cfg(test)]
#[path = "shaders_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "wind_tests.rs"]
mod wind_tests;
