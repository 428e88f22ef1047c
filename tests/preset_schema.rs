//! The preset schema read from the doc comments of src/model/preset/options.rs agrees with the
//! `Preset` type (serde names, defaults, enum variants) and with `validate` (documented ranges).

use serde_json::Value;
use sylva::model::preset::schema::{self, FieldInfo};
use sylva::model::preset::{Preset, apply_override, validate};

/// Every field reachable from `Preset` as (dotted path, field), parents before their fields.
fn all_fields() -> Vec<(String, &'static FieldInfo)> {
    fn walk(prefix: &str, name: &str, out: &mut Vec<(String, &'static FieldInfo)>) {
        let s = schema::struct_info(name).unwrap_or_else(|| panic!("no struct {name} in options.rs"));
        assert!(!s.fields.is_empty(), "struct {name} has no fields");
        for f in &s.fields {
            let path = if prefix.is_empty() {
                f.name.clone()
            } else {
                format!("{prefix}.{}", f.name)
            };
            out.push((path.clone(), f));
            let inner = f.ty.strip_prefix("Option<").and_then(|t| t.strip_suffix('>'));
            if let Some(child) = schema::struct_info(inner.unwrap_or(&f.ty)) {
                walk(&path, &child.name, out);
            }
        }
    }
    let mut out = Vec::new();
    walk("", "Preset", &mut out);
    out
}

/// Fields that have no struct of the file as their type.
fn leaf_fields() -> Vec<(String, &'static FieldInfo)> {
    all_fields()
        .into_iter()
        .filter(|(_, f)| schema::struct_info(&f.ty).is_none())
        .collect()
}

fn defaults() -> Value {
    serde_json::to_value(Preset::default()).unwrap()
}

/// The value at a dotted path of a serialised preset.
fn at<'a>(tree: &'a Value, path: &str) -> Option<&'a Value> {
    tree.pointer(&format!("/{}", path.replace('.', "/")))
}

const NUMERIC: [&str; 4] = ["f32", "f64", "u32", "u64"];

/// The element type and length of `[T; N]`.
fn array_of(ty: &str) -> Option<(&str, usize)> {
    let (elem, len) = ty.strip_prefix('[')?.strip_suffix(']')?.split_once(';')?;
    Some((elem.trim(), len.trim().parse().ok()?))
}

/// Whether `v` lies in `lo..=hi`, compared in the field's own precision as the validator does.
fn inside(ty: &str, v: f64, (lo, hi): (f64, f64)) -> bool {
    if ty == "f32" {
        let v = v as f32;
        v >= lo as f32 && v <= hi as f32
    } else {
        v >= lo && v <= hi
    }
}

/// The nearest values of type `ty` just below `lo` and just above `hi`, as override text, where
/// the type can hold them.
fn just_outside(ty: &str, (lo, hi): (f64, f64)) -> Vec<String> {
    match ty {
        "f32" => vec![
            format!("{}", (lo as f32).next_down()),
            format!("{}", (hi as f32).next_up()),
        ],
        // serde_json (without float_roundtrip) may round the last bit away: step a little more.
        "f64" => vec![
            format!("{}", lo - lo.abs().max(1e-300) * 1e-12),
            format!("{}", hi + hi.abs().max(1e-300) * 1e-12),
        ],
        "u32" | "u64" => {
            let max = if ty == "u32" { u32::MAX as u64 } else { u64::MAX };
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
        _ => panic!("not numeric: {ty}"),
    }
}

/// The two documented bounds, as override text.
fn bounds(ty: &str, (lo, hi): (f64, f64)) -> [String; 2] {
    if ty.starts_with('u') {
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
        let found = schema::field(path).unwrap_or_else(|| panic!("field({path}) not found"));
        assert!(std::ptr::eq(found, *f), "field({path}) found another field");
        assert!(!f.doc.trim().is_empty(), "{path}: no doc");
    }
    for s in schema::structs() {
        assert!(!s.doc.trim().is_empty(), "struct {}: no doc", s.name);
        let used = s.name == "Preset" || fields.iter().any(|(_, f)| f.ty == s.name);
        assert!(used, "struct {} is not reachable from Preset", s.name);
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
    fn keys(prefix: &str, v: &Value, fields: &[(String, &FieldInfo)]) {
        let Value::Object(map) = v else { return };
        for (k, child) in map {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            let f = fields.iter().find(|(p, _)| *p == path);
            let (_, f) = f.unwrap_or_else(|| {
                panic!("serde writes `{path}`, which the schema does not list (not a `pub` field of options.rs?)")
            });
            if schema::struct_info(&f.ty).is_some() {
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
        if NUMERIC.contains(&f.ty.as_str()) {
            let range = f
                .range
                .unwrap_or_else(|| panic!("{path}: no `Range lo–hi` in doc: {}", f.doc));
            assert!(range.0 <= range.1, "{path}: empty range {range:?}");
            let v = default.as_f64().unwrap();
            assert!(inside(&f.ty, v, range), "{path}: default {v} outside {range:?}");
            checked += 1;
        } else if let (Some((elem, _)), Some(range)) = (array_of(&f.ty), f.range) {
            for v in default.as_array().unwrap() {
                let v = v.as_f64().unwrap();
                assert!(inside(elem, v, range), "{path}: default element {v} outside {range:?}");
            }
        }
    }
    assert!(checked > 40, "only {checked} numeric fields");
}

#[test]
fn documented_defaults_are_the_real_defaults() {
    let tree = defaults();
    for (path, f) in leaf_fields() {
        let doc = &f.doc;
        let Some(at_word) = doc.rfind("default ").max(doc.rfind("Default ")) else {
            continue;
        };
        let text = doc[at_word + "default ".len()..].trim_end();
        let real = at(&tree, &path).unwrap();
        let number = |t: &str| {
            let t = t.trim().trim_end_matches([',', '.', ';']).replace(',', "");
            t.parse::<f64>()
                .unwrap_or_else(|_| panic!("{path}: default `{t}` is not a number"))
        };
        let same = |ty: &str, a: f64, b: f64| if ty == "f32" { a as f32 == b as f32 } else { a == b };
        if NUMERIC.contains(&f.ty.as_str()) {
            let stated = number(text.split_whitespace().next().unwrap());
            let real = real.as_f64().unwrap();
            assert!(
                same(&f.ty, stated, real),
                "{path}: doc says default {stated}, Default gives {real}"
            );
        } else if let Some((elem, len)) = array_of(&f.ty) {
            let inner = text.strip_prefix('(').and_then(|t| t.split_once(')')).map(|(t, _)| t);
            let inner = inner.unwrap_or_else(|| panic!("{path}: default `{text}` is not a tuple"));
            let stated: Vec<f64> = inner.split(',').map(number).collect();
            let real: Vec<f64> = real.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            assert_eq!(stated.len(), len, "{path}: doc default {stated:?}");
            for (a, b) in stated.iter().zip(&real) {
                assert!(
                    same(elem, *a, *b),
                    "{path}: doc says default {stated:?}, Default gives {real:?}"
                );
            }
        } else if f.ty == "bool" || schema::enum_info(&f.ty).is_some() {
            let word = text.trim_end_matches(['.', ',']);
            let real = match real {
                Value::Bool(b) => b.to_string(),
                Value::String(s) => s.clone(),
                other => panic!("{path}: unexpected {other}"),
            };
            assert_eq!(word, real, "{path}: doc says default {word}, Default gives {real}");
        }
    }
}

#[test]
fn validator_enforces_exactly_the_documented_ranges() {
    let paths: Vec<String> = all_fields().into_iter().map(|(p, _)| p).collect();
    let mut rejected = 0;
    for (path, f) in leaf_fields() {
        let Some(range) = f.range else { continue };
        // Scalars, and each element of an array whose range holds for every element.
        let (elem, targets): (&str, Vec<(String, String)>) = if NUMERIC.contains(&f.ty.as_str()) {
            (&f.ty, vec![(path.clone(), path.clone())])
        } else if let Some((elem, len)) = array_of(&f.ty) {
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
                    "{assignment} is inside the documented range {range:?}, yet: {problems:?}"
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
                    "{assignment} is outside the documented range {range:?}, yet validate names no problem at {problem_path}"
                );
                rejected += 1;
            }
            if elem.starts_with('u') && range.0 == 0.0 {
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
fn enum_fields_list_every_variant_with_docs() {
    let tree = defaults();
    let mut seen = Vec::new();
    for (path, f) in leaf_fields() {
        let Some(info) = schema::enum_info(&f.ty) else { continue };
        seen.push(info.name.clone());
        assert!(!info.doc.trim().is_empty(), "enum {}: no doc", info.name);
        assert!(!info.variants.is_empty(), "enum {}: no variants", info.name);
        let names: Vec<&str> = info.variants.iter().map(|(v, _)| v.as_str()).collect();
        for (variant, doc) in &info.variants {
            assert!(!doc.trim().is_empty(), "{}::{variant}: no doc", info.name);
            // The variant name is its serde name: it goes in and comes back out unchanged.
            let p = apply_override(&Preset::default(), &format!("{path}={variant}"))
                .unwrap_or_else(|e| panic!("{path}={variant}: {e}"));
            let back = serde_json::to_value(&p).unwrap();
            assert_eq!(
                at(&back, &path),
                Some(&Value::String(variant.clone())),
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
    let all: Vec<String> = schema::enums().iter().map(|e| e.name.clone()).collect();
    for name in &all {
        assert!(seen.contains(name), "enum {name} is no field's type");
    }
    assert!(all.len() >= 3, "enums found: {all:?}");
}

#[test]
fn units_come_from_name_suffixes() {
    use schema::Unit;
    let unit = |path: &str| schema::field(path).unwrap().unit;
    assert_eq!(unit("environment.shadow.voxel_size_m"), Unit::Metres);
    assert_eq!(unit("growth.origin_world_m"), Unit::Metres);
    assert_eq!(unit("direction.divergence_angle_rad"), Unit::Radians);
    assert_eq!(unit("lod.tolerance_px"), Unit::Pixels);
    assert_eq!(unit("environment.markers.density_per_m3"), Unit::PerCubicMetre);
    assert_eq!(unit("shedding.min_age_iterations"), Unit::Iterations);
    assert_eq!(unit("growth.iterations"), Unit::Iterations);
    assert_eq!(unit("allocation.lambda_start"), Unit::None);
    assert_eq!(unit("leaves.colour"), Unit::None);
    for (path, f) in all_fields() {
        let name = path.rsplit('.').next().unwrap();
        assert_eq!(f.unit, Unit::from_name(name), "{path}");
    }
}
