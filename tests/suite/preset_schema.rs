//! The option schema (declared once with `options!`) agrees with what serde reads and writes
//! (names, defaults, variants) and with `validate` (ranges, in each field's own precision).

use serde_json::Value;
use sylva::model::options::{Field, Kind, Stage, Unit};
use sylva::model::preset::{Preset, apply_override, schema, validate};

/// Every field reachable from `Preset` as (dotted path, field), parents before their fields.
fn all_fields() -> Vec<(String, &'static Field)> {
    fn walk(prefix: &str, fields: &'static [Field], out: &mut Vec<(String, &'static Field)>) {
        assert!(!fields.is_empty(), "a section under `{prefix}` has no fields");
        for f in fields {
            let path = if prefix.is_empty() {
                f.name.to_string()
            } else {
                format!("{prefix}.{}", f.name)
            };
            out.push((path.clone(), f));
            if let Some(s) = f.section() {
                walk(&path, s.fields, out);
            }
        }
    }
    let mut out = Vec::new();
    walk("", schema().fields, &mut out);
    out
}

/// Fields that are not sections.
fn leaf_fields() -> Vec<(String, &'static Field)> {
    all_fields()
        .into_iter()
        .filter(|(_, f)| f.section().is_none())
        .collect()
}

fn defaults() -> Value {
    serde_json::to_value(Preset::default()).unwrap()
}

/// The value at a dotted path of a serialised preset.
fn at<'a>(tree: &'a Value, path: &str) -> Option<&'a Value> {
    tree.pointer(&format!("/{}", path.replace('.', "/")))
}

/// The element kind and length of a triple.
fn triple(kind: Kind) -> Option<(Kind, usize)> {
    match kind {
        Kind::F32x3 => Some((Kind::F32, 3)),
        Kind::F64x3 => Some((Kind::F64, 3)),
        _ => None,
    }
}

/// Whether `v` lies in `lo..=hi`, compared in the field's own precision as the validator does.
fn inside(kind: Kind, v: f64, (lo, hi): (f64, f64)) -> bool {
    if matches!(kind, Kind::F32) {
        let v = v as f32;
        v >= lo as f32 && v <= hi as f32
    } else {
        v >= lo && v <= hi
    }
}

/// The nearest values of the kind just below `lo` and just above `hi`, as override text, where
/// the type can hold them.
fn just_outside(kind: Kind, (lo, hi): (f64, f64)) -> Vec<String> {
    match kind {
        Kind::F32 => vec![
            format!("{}", (lo as f32).next_down()),
            format!("{}", (hi as f32).next_up()),
        ],
        // serde_json (without float_roundtrip) may round the last bit away: step a little more.
        Kind::F64 => vec![
            format!("{}", lo - lo.abs().max(1e-300) * 1e-12),
            format!("{}", hi + hi.abs().max(1e-300) * 1e-12),
        ],
        Kind::U32 | Kind::U64 => {
            let max = if matches!(kind, Kind::U32) {
                u32::MAX as u64
            } else {
                u64::MAX
            };
            let (lo, hi) = (lo as u64, hi as u64);
            let mut out = Vec::new();
            if lo > 0 {
                out.push((lo - 1).to_string());
            }
            if hi < max {
                out.push((hi + 1).to_string());
            }
            out
        }
        other => panic!("not numeric: {other:?}"),
    }
}

/// The two bounds, as override text.
fn bounds(kind: Kind, (lo, hi): (f64, f64)) -> [String; 2] {
    if kind.is_integer() {
        [(lo as u64).to_string(), (hi as u64).to_string()]
    } else {
        [format!("{lo}"), format!("{hi}")]
    }
}

/// The problems `validate` reports for exactly `problem_path` after `assignment`, leaving out
/// those that compare with another field (they name it in `expected`), and the value stored.
fn range_problems(assignment: &str, problem_path: &str, others: &[String]) -> (Vec<String>, f64) {
    let p = apply_override(&Preset::default(), assignment).unwrap_or_else(|e| panic!("{assignment}: {e}"));
    let (set_path, _) = assignment.split_once('=').unwrap();
    let stored = at(&serde_json::to_value(&p).unwrap(), set_path).and_then(Value::as_f64);
    let stored = stored.unwrap_or_else(|| panic!("{assignment}: no number stored"));
    let problems = validate(&p)
        .into_iter()
        .filter(|pr| pr.path == problem_path)
        .filter(|pr| {
            !others
                .iter()
                .any(|o| o != problem_path && pr.expected.contains(o.as_str()))
        })
        .map(|pr| pr.to_string())
        .collect();
    (problems, stored)
}

#[test]
fn every_field_is_found_by_path_and_documented() {
    let fields = all_fields();
    assert!(fields.len() > 50, "only {} fields found", fields.len());
    for (path, f) in &fields {
        let found = schema()
            .field(path)
            .unwrap_or_else(|| panic!("field({path}) not found"));
        assert_eq!(found.name, f.name, "field({path}) found another field");
        assert!(!f.doc().is_empty(), "{path}: no doc");
    }
    for s in schema().all_sections() {
        assert!(!s.doc().is_empty(), "section {}: no doc", s.name);
    }
    for missing in [
        "",
        "nope",
        "growth.nope",
        "seed.x",
        "growth.iterations.x",
        "environment..kind",
    ] {
        assert!(schema().field(missing).is_none(), "{missing}");
    }
}

#[test]
fn schema_paths_are_serde_paths_both_ways() {
    let tree = defaults();
    let fields = all_fields();
    for (path, _) in &fields {
        assert!(at(&tree, path).is_some(), "{path}: not in the serialised preset");
    }
    // Every key serde writes is a field of the schema.
    fn keys(prefix: &str, v: &Value, fields: &[(String, &Field)]) {
        let Value::Object(map) = v else { return };
        for (k, child) in map {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            let (_, f) = fields
                .iter()
                .find(|(p, _)| *p == path)
                .unwrap_or_else(|| panic!("serde writes `{path}`, which the schema does not list"));
            if f.section().is_some() {
                keys(&path, child, fields);
            }
        }
    }
    keys("", &tree, &fields);
}

#[test]
fn numeric_fields_have_ranges_holding_their_defaults() {
    let tree = defaults();
    let mut checked = 0;
    for (path, f) in leaf_fields() {
        let default = at(&tree, &path).unwrap();
        if f.kind.is_number() {
            let range = f.range.unwrap_or_else(|| panic!("{path}: no range declared"));
            assert!(range.0 <= range.1, "{path}: empty range {range:?}");
            let v = default.as_f64().unwrap();
            assert!(inside(f.kind, v, range), "{path}: default {v} outside {range:?}");
            checked += 1;
        } else if let (Some((elem, _)), Some(range)) = (triple(f.kind), f.range) {
            for v in default.as_array().unwrap() {
                let v = v.as_f64().unwrap();
                assert!(inside(elem, v, range), "{path}: default element {v} outside {range:?}");
            }
        }
    }
    assert!(checked > 40, "only {checked} numeric fields");
}

#[test]
fn the_documented_default_written_in_a_file_gives_the_default() {
    for (path, f) in leaf_fields() {
        // `(a: (b: (c: DEFAULT)))`: the docs' default text, as a preset file would hold it.
        let mut text = f.default_text();
        for segment in path.rsplit('.') {
            text = format!("({segment}: {text})");
        }
        let p = Preset::from_ron_str(&text, std::path::Path::new("<doc default>"))
            .unwrap_or_else(|e| panic!("{path}: `{text}` does not read: {e}"));
        assert_eq!(p, Preset::default(), "{path}: `{text}` is not the default");
    }
}

#[test]
fn validator_enforces_exactly_the_declared_ranges() {
    let paths: Vec<String> = all_fields().into_iter().map(|(p, _)| p).collect();
    let mut rejected = 0;
    for (path, f) in leaf_fields() {
        let Some(range) = f.range else { continue };
        // Scalars, and each element of a triple (its range holds for every element).
        let (elem, targets): (Kind, Vec<(String, String)>) = if f.kind.is_number() {
            (f.kind, vec![(path.clone(), path.clone())])
        } else if let Some((elem, len)) = triple(f.kind) {
            let t = (0..len)
                .map(|k| (format!("{path}.{k}"), format!("{path}[{k}]")))
                .collect();
            (elem, t)
        } else {
            continue;
        };
        assert!(range.0.is_finite() && range.1.is_finite(), "{path}: range {range:?}");
        for (set_path, problem_path) in &targets {
            for value in bounds(elem, range) {
                let assignment = format!("{set_path}={value}");
                let (problems, _) = range_problems(&assignment, problem_path, &paths);
                assert!(
                    problems.is_empty(),
                    "{assignment} is inside the declared range {range:?}, yet: {problems:?}"
                );
            }
            for value in just_outside(elem, range) {
                let assignment = format!("{set_path}={value}");
                let (problems, stored) = range_problems(&assignment, problem_path, &paths);
                assert!(
                    !inside(elem, stored, range),
                    "{assignment} stored {stored}, inside {range:?}"
                );
                assert!(
                    !problems.is_empty(),
                    "{assignment} is outside the declared range {range:?}, yet validate names no problem at {problem_path}"
                );
                rejected += 1;
            }
            if elem.is_integer() && range.0 == 0.0 {
                // Below an unsigned 0: the override itself refuses it (or, failing that, validate).
                let assignment = format!("{set_path}=-1");
                if let Ok(p) = apply_override(&Preset::default(), &assignment) {
                    let named = validate(&p).iter().any(|pr| pr.path == *problem_path);
                    assert!(named, "{assignment} was accepted and passes validation");
                }
            }
        }
    }
    assert!(rejected > 80, "only {rejected} out-of-range values tried");
}

#[test]
fn choices_list_every_variant_with_docs() {
    let tree = defaults();
    let mut seen = Vec::new();
    for (path, f) in leaf_fields() {
        let Kind::Choice(choice) = f.kind else { continue };
        seen.push(choice.name);
        assert!(!choice.doc().is_empty(), "enum {}: no doc", choice.name);
        assert!(choice.variants().len() > 0, "enum {}: no variants", choice.name);
        let names: Vec<&str> = choice.variants().map(|(v, _)| v).collect();
        for (variant, doc) in choice.variants() {
            assert!(!doc.is_empty(), "{}::{variant}: no doc", choice.name);
            // The variant name is its serde name: it goes in and comes back out unchanged.
            let p = apply_override(&Preset::default(), &format!("{path}={variant}"))
                .unwrap_or_else(|e| panic!("{path}={variant}: {e}"));
            let back = serde_json::to_value(&p).unwrap();
            assert_eq!(
                at(&back, &path),
                Some(&Value::String(variant.to_string())),
                "{path}={variant}"
            );
        }
        let default = at(&tree, &path).and_then(Value::as_str).unwrap();
        assert!(
            names.contains(&default),
            "{path}: default {default} not among {names:?}"
        );
        // Serde's own list of variants, from its unknown-variant error, is the schema's list.
        let e = apply_override(&Preset::default(), &format!("{path}=NoSuchVariant"))
            .expect_err("an unknown variant is refused")
            .to_string();
        let expected = e.split_once("expected").map(|(_, t)| t).unwrap_or_default();
        let serde_names: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
        assert_eq!(serde_names, names, "{path}: serde knows {e}");
    }
    let all: Vec<&str> = schema().all_choices().iter().map(|c| c.name).collect();
    assert_eq!(all, seen, "every choice is some field's type, once");
    assert!(all.len() >= 3, "choices found: {all:?}");
}

#[test]
fn units_come_from_name_suffixes() {
    let unit = |path: &str| schema().field(path).unwrap().unit();
    assert_eq!(unit("environment.shadow.voxel_size_m"), Unit::Metres);
    assert_eq!(unit("growth.origin_world_m"), Unit::Metres);
    assert_eq!(unit("direction.divergence_angle_rad"), Unit::Radians);
    assert_eq!(unit("lod.tolerance_px"), Unit::Pixels);
    assert_eq!(unit("environment.markers.density_per_m3"), Unit::PerCubicMetre);
    assert_eq!(unit("shedding.min_age_iterations"), Unit::Iterations);
    assert_eq!(unit("growth.iterations"), Unit::Iterations);
    assert_eq!(unit("allocation.lambda_start"), Unit::None);
    assert_eq!(unit("leaves.colour"), Unit::None);
    let label = |path: &str| schema().field(path).unwrap().label();
    assert_eq!(label("environment.shadow.voxel_size_m"), "voxel size");
    assert_eq!(label("growth.iterations"), "iterations");
    assert_eq!(label("shedding.min_age_iterations"), "min age");
}

#[test]
fn the_preset_declares_what_each_section_invalidates() {
    let stage = |name: &str| schema().field(name).unwrap().stage;
    for growth in [
        "seed",
        "growth",
        "environment",
        "allocation",
        "direction",
        "shedding",
        "pipe",
        "volume",
    ] {
        assert_eq!(stage(growth), Stage::Growth, "{growth}");
    }
    for mesh in ["geometry", "leaves", "lod"] {
        assert_eq!(stage(mesh), Stage::Mesh, "{mesh}");
    }
    for label in ["format_version", "name", "description"] {
        assert_eq!(stage(label), Stage::Label, "{label}");
    }
    // The keys follow: a mesh edit leaves the growth key alone, and the other way round.
    let base = Preset::default();
    let mut meshed = base.clone();
    meshed.leaves.length_m = 0.2;
    meshed.name = "renamed".into();
    assert_eq!(meshed.stage_key(Stage::Growth), base.stage_key(Stage::Growth));
    assert_ne!(meshed.stage_key(Stage::Mesh), base.stage_key(Stage::Mesh));
    let mut grown = base.clone();
    grown.allocation.alpha = 3.0;
    assert_ne!(grown.stage_key(Stage::Growth), base.stage_key(Stage::Growth));
    assert_eq!(grown.stage_key(Stage::Mesh), base.stage_key(Stage::Mesh));
    // A grown plant meshed after an edit takes the edit's mesh sections and keeps its growth.
    let remeshed = grown.with_mesh_sections_of(&meshed);
    assert_eq!(remeshed.allocation.alpha, 3.0);
    assert_eq!((remeshed.leaves.length_m, remeshed.name.as_str()), (0.2, "renamed"));
}
