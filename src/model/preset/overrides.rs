//! `--set path.to.field=VALUE` overrides.
//!
//! The preset goes through a generic JSON tree: the path walks object keys (and list indices),
//! the value is parsed as JSON (numbers, booleans, `null`, lists, objects such as a whole volume
//! `{"shapes": [{"Sphere": {"centre_m": [0, 2, 0], "radius_m": 1}}]}`), `None` means `null`, and
//! anything else is taken as a string (enum variants such as `SpaceColonisation`). The tree is read
//! back with field-path errors, so an override is checked exactly as a file would be.

use serde_json::Value;

use super::PresetError;
use super::options::Preset;

/// Returns `preset` with one `path=value` assignment applied (ranges not yet validated).
pub fn apply_override(preset: &Preset, assignment: &str) -> Result<Preset, PresetError> {
    let err = |message: String| PresetError::Override {
        assignment: assignment.to_string(),
        message,
    };
    let (path, raw) = assignment
        .split_once('=')
        .ok_or_else(|| err("expected path.to.field=VALUE".into()))?;
    let path = path.trim();
    if path.is_empty() {
        return Err(err("empty field path".into()));
    }
    let mut tree = serde_json::to_value(preset).map_err(|e| err(e.to_string()))?;
    let mut slot = &mut tree;
    let mut walked = String::new();
    for key in path.split('.') {
        let here = if walked.is_empty() {
            "the preset".to_string()
        } else {
            format!("`{walked}`")
        };
        slot = match slot {
            Value::Object(map) => {
                if !map.contains_key(key) {
                    let known: Vec<&str> = map.keys().map(String::as_str).collect();
                    return Err(err(format!(
                        "no field `{key}` in {here} (fields: {})",
                        known.join(", ")
                    )));
                }
                map.get_mut(key).expect("checked above")
            }
            Value::Array(list) => {
                let len = list.len();
                let i: usize = key
                    .parse()
                    .map_err(|_| err(format!("{here} is a list: expected an index, got `{key}`")))?;
                list.get_mut(i)
                    .ok_or_else(|| err(format!("index {i} out of range for {here} (length {len})")))?
            }
            _ => return Err(err(format!("{here} is a value, not a group: cannot select `{key}`"))),
        };
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(key);
    }
    let raw = raw.trim();
    *slot = if raw == "None" {
        Value::Null
    } else {
        serde_json::from_str(raw).unwrap_or_else(|_| Value::String(raw.to_string()))
    };
    serde_path_to_error::deserialize::<_, Preset>(tree).map_err(|e| {
        let inner = e.inner().to_string();
        err(format!("{}: {inner}", e.path()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::preset::EnvironmentKind;

    #[test]
    fn sets_numbers_enums_and_reports_paths() {
        let p = Preset::default();
        let q = apply_override(&p, "allocation.lambda_start=0.46").unwrap();
        assert_eq!(q.allocation.lambda_start, 0.46);
        let q = apply_override(&p, "environment.kind=SpaceColonisation").unwrap();
        assert_eq!(q.environment.kind, EnvironmentKind::SpaceColonisation);
        let q = apply_override(&p, "growth.iterations = 3").unwrap();
        assert_eq!(q.growth.iterations, 3);
        let e = apply_override(&p, "allocation.lamda=0.5").unwrap_err().to_string();
        assert!(e.contains("no field `lamda` in `allocation`"), "{e}");
        let e = apply_override(&p, "growth.iterations=lots").unwrap_err().to_string();
        assert!(e.contains("growth.iterations"), "{e}");
        let e = apply_override(&p, "growth").unwrap_err().to_string();
        assert!(e.contains("path.to.field=VALUE"), "{e}");
        let e = apply_override(&p, "growth.iterations.x=1").unwrap_err().to_string();
        assert!(e.contains("not a group"), "{e}");
    }
}
