//! Every WGSL file parses and validates with naga, as the renderer composes it, and no file in
//! shaders/ is left out of the modules the renderer builds.
#![cfg(feature = "render")]

use sylva::render::shaders::{FILES, modules};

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
