//! Every WGSL file parses and validates with naga, as the renderer composes it, and no file in
//! shaders/ is left out of the modules the renderer builds.

use super::{FILES, modules};

#[test]
fn every_module_validates_with_naga() {
    for (label, source) in modules() {
        let module =
            naga::front::wgsl::parse_str(&source).unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(&source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(&source)));
        assert!(!module.entry_points.is_empty(), "{label} has no entry points");
    }
}

#[test]
fn every_shader_file_is_loaded() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".wgsl"))
        .collect();
    on_disk.sort();
    let mut loaded: Vec<String> = FILES.iter().map(|(n, _)| n.to_string()).collect();
    loaded.sort();
    assert_eq!(on_disk, loaded);
    for (name, text) in FILES {
        assert_eq!(
            std::fs::read_to_string(dir.join(name)).unwrap(),
            text,
            "{name} is stale"
        );
        let used = modules().iter().any(|(_, src)| src.contains(text));
        assert!(used, "{name} is in no module");
    }
}

#[test]
fn the_frame_uniform_matches_its_wgsl_struct() {
    use crate::render::frame::{FRAME_UNIFORM_BYTES, FrameUniform};
    for (label, source) in modules() {
        let module = naga::front::wgsl::parse_str(&source).unwrap();
        let (_, frame) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some("Frame"))
            .unwrap_or_else(|| panic!("{label}: no Frame struct"));
        let naga::TypeInner::Struct { members, span } = &frame.inner else {
            panic!("{label}: Frame is not a struct");
        };
        assert_eq!(*span as u64, FRAME_UNIFORM_BYTES, "{label}: size");
        // Same members, same order, same offsets as the Rust struct.
        use std::mem::offset_of;
        let rust = [
            ("clip_from_world", offset_of!(FrameUniform, clip_from_world)),
            ("world_from_clip", offset_of!(FrameUniform, world_from_clip)),
            ("light_clip_from_world", offset_of!(FrameUniform, light_clip_from_world)),
            ("camera_pos_m", offset_of!(FrameUniform, camera_pos_m)),
            ("sun_dir", offset_of!(FrameUniform, sun_dir)),
            ("sun_lux", offset_of!(FrameUniform, sun_lux)),
            ("sky_lux", offset_of!(FrameUniform, sky_lux)),
            ("ground", offset_of!(FrameUniform, ground)),
            ("leaf_colour", offset_of!(FrameUniform, leaf_colour)),
            ("leaf_transmission", offset_of!(FrameUniform, leaf_transmission)),
            ("bark_colour", offset_of!(FrameUniform, bark_colour)),
            ("pruning", offset_of!(FrameUniform, pruning)),
            ("sky", offset_of!(FrameUniform, sky)),
            ("leaf_contrast", offset_of!(FrameUniform, leaf_contrast)),
            ("impostor", offset_of!(FrameUniform, impostor)),
            ("wind", offset_of!(FrameUniform, wind)),
            ("wind_direction", offset_of!(FrameUniform, wind_direction)),
            ("wind_origin", offset_of!(FrameUniform, wind_origin)),
        ];
        let wgsl: Vec<(&str, usize)> = members
            .iter()
            .map(|m| (m.name.as_deref().unwrap_or(""), m.offset as usize))
            .collect();
        assert_eq!(wgsl, rust, "{label}: members");
    }
}
