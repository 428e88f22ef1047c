//! Presets: one species per RON file, with `format_version`, loaded with field-path errors,
//! overridden with `--set path=value`, validated against documented ranges, saved atomically.

mod options;
mod overrides;

pub use crate::model::environment::{EnvironmentKind, EnvironmentOptions, MarkerOptions, ShadowOptions};
pub use crate::model::options::FieldProblem;
pub use options::*;
pub use overrides::apply_override;

use crate::model::options::{OptionSection, Section, Stage};

use std::path::{Path, PathBuf};

use crate::model::atomic_write::write_atomically;

use thiserror::Error;

/// Why a preset could not be loaded, changed or saved. File paths come last in messages.
#[derive(Debug, Error)]
pub enum PresetError {
    /// The file could not be read or written.
    #[error("{action} failed: {source}: {path}")]
    Io {
        /// What was being done ("read", "write", "rename").
        action: &'static str,
        /// The OS error.
        source: std::io::Error,
        /// The file.
        path: PathBuf,
    },
    /// The path names a folder or nothing at all.
    #[error("no preset file there{hint}: {path}")]
    NotAFile {
        /// What to try instead (a folder's presets, or the same name with .ron), or empty.
        hint: String,
        /// The path given.
        path: PathBuf,
    },
    /// Malformed RON, an unknown field or a wrong type.
    #[error("{location}: {field}{message}: {path}")]
    Parse {
        /// `line:column` in the file.
        location: String,
        /// Field path ("environment.shadow.q_max: "), or empty when unknown.
        field: String,
        /// What was wrong.
        message: String,
        /// The file.
        path: PathBuf,
    },
    /// Values outside their documented ranges (all of them, not just the first).
    #[error("{}: {path}", problems.iter().map(|p| p.to_string()).collect::<Vec<_>>().join("; "))]
    Invalid {
        /// Every problem found.
        problems: Vec<FieldProblem>,
        /// The file (or `"<preset>"` when built in memory).
        path: PathBuf,
    },
    /// A `--set path=value` override that does not fit the preset.
    #[error("--set {assignment}: {message}")]
    Override {
        /// The override as given.
        assignment: String,
        /// What was wrong.
        message: String,
    },
    /// The preset could not be written as RON.
    #[error("could not serialise preset: {0}")]
    Serialise(String),
}

/// The schema of every option, rooted at the preset: sections, fields, kinds, ranges, stages,
/// defaults and docs, as [`options!`](crate::model::options) declared them.
pub fn schema() -> &'static Section {
    static SCHEMA: Section = <Preset as OptionSection>::SECTION;
    &SCHEMA
}

/// Why a format-1 preset is refused, and how to convert it by hand.
const FORMAT_1_GONE: &str = "preset format 1 (per-voxel shadow) is no longer read; in format 2 \
     environment.shadow's q_max and shadow_b became shade_depth_m = q_max × voxel_size_m and \
     shade_half_depth_m = voxel_size_m / log2(shadow_b), and the pyramid's rim counts half (raise \
     shadow_a by about 1.5× for the same shade); change those and set format_version: 2";

/// The `format_version` a preset text declares at its top level, found by a scan that skips
/// comments, strings and nested sections (so a comment naming it does not count); `None` when
/// it has none.
fn format_version_of(text: &str) -> Option<u32> {
    let b = text.as_bytes();
    let (mut i, mut depth) = (0, 0i32);
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                    i += 1;
                }
                i += 1;
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
            }
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth -= 1,
            _ if depth == 1 && b[i..].starts_with(b"format_version") => {
                let rest = text[i + "format_version".len()..]
                    .trim_start()
                    .strip_prefix(':')?
                    .trim_start();
                let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
                return digits.parse().ok();
            }
            _ => {}
        }
        i += 1;
    }
    None
}

/// Every out-of-range value in `p`, by field path (empty when the preset is valid).
pub fn validate(p: &Preset) -> Vec<FieldProblem> {
    let mut problems = Vec::new();
    p.check_fields("", &mut problems);
    problems
}

impl Preset {
    /// Only the fields of `stage` (the rest at their defaults): two presets with equal keys
    /// give the same plant at that stage (`Growth`: the same skeleton; `Mesh`: the same mesh
    /// of a given skeleton).
    pub fn stage_key(&self, stage: Stage) -> Preset {
        let mut key = Preset::default();
        key.copy_stage(self, stage);
        key
    }

    /// This preset (a grown plant's) with the mesh and label sections of `edited`: what the
    /// grown skeleton is meshed and exported with after edits that need no regrowth.
    pub fn with_mesh_sections_of(&self, edited: &Preset) -> Preset {
        let mut p = self.clone();
        p.copy_stage(edited, Stage::Mesh);
        p.copy_stage(edited, Stage::Label);
        p
    }

    /// Parses RON text; `path` is only used in messages. Does not validate ranges.
    pub fn from_ron_str(text: &str, path: &Path) -> Result<Self, PresetError> {
        let parse_err = |location: String, field: String, message: String| PresetError::Parse {
            location,
            field,
            message,
            path: path.to_path_buf(),
        };
        if format_version_of(text) == Some(1) {
            return Err(parse_err("1:1".into(), "format_version: ".into(), FORMAT_1_GONE.into()));
        }
        let (location, field, message) = match parse_ron::<Preset>(text) {
            Ok(p) => return Ok(p),
            Err(e) => e,
        };
        Err(parse_err(location, field, message))
    }

    /// Reads, parses and validates a preset file.
    pub fn load(path: &Path) -> Result<Self, PresetError> {
        if path.is_dir() {
            return Err(PresetError::NotAFile {
                hint: " (a folder; a preset is a .ron file in it, such as presets/english_oak.ron)".into(),
                path: path.to_path_buf(),
            });
        }
        if !path.exists() {
            let with_ron = path.with_extension("ron");
            let hint = if path.extension().is_none() && with_ron.is_file() {
                format!(" (did you mean {}?)", with_ron.display())
            } else {
                String::new()
            };
            return Err(PresetError::NotAFile {
                hint,
                path: path.to_path_buf(),
            });
        }
        let text = std::fs::read_to_string(path).map_err(|source| PresetError::Io {
            action: "read",
            source,
            path: path.to_path_buf(),
        })?;
        let preset = Self::from_ron_str(&text, path)?;
        preset.validated(path)
    }

    /// Returns the preset if every value is in range, else every problem.
    pub fn validated(self, path: &Path) -> Result<Self, PresetError> {
        let problems = validate(&self);
        if problems.is_empty() {
            Ok(self)
        } else {
            Err(PresetError::Invalid {
                problems,
                path: path.to_path_buf(),
            })
        }
    }

    /// The preset as pretty RON.
    pub fn to_ron_string(&self) -> Result<String, PresetError> {
        let config = ron::ser::PrettyConfig::new()
            .struct_names(false)
            .indentor("    ".to_string());
        ron::ser::to_string_pretty(self, config).map_err(|e| PresetError::Serialise(e.to_string()))
    }

    /// Writes the preset to a temporary file beside `path`, then renames it over `path`: a
    /// failure never leaves a half-written file or clobbers a good one.
    pub fn save(&self, path: &Path) -> Result<(), PresetError> {
        let text = self.to_ron_string()?;
        write_atomically(path, text.as_bytes()).map_err(|(action, source)| PresetError::Io {
            action,
            source,
            path: path.to_path_buf(),
        })
    }
}

/// Parses RON text as `T`, or says where it failed: `line:column`, the field path (`"a.b: "`,
/// empty when unknown) and what was wrong. Presets and scenes read their files with it.
pub(crate) fn parse_ron<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, (String, String, String)> {
    let mut de = ron::Deserializer::from_str(text)
        .map_err(|e| (format!("{}", e.span.start), String::new(), e.code.to_string()))?;
    let result: Result<T, _> = serde_path_to_error::deserialize(&mut de);
    match result {
        Ok(p) => {
            de.end().map_err(|e| (de_position(&de), String::new(), e.to_string()))?;
            Ok(p)
        }
        Err(e) => {
            // serde_path_to_error marks segments it could not name with "?".
            let field = e.path().to_string().trim_end_matches(".?").to_string();
            let field = if field == "." || field == "?" || field.is_empty() {
                String::new()
            } else {
                format!("{field}: ")
            };
            let message = e.into_inner().to_string();
            Err((de_position(&de), field, message))
        }
    }
}

/// Line and column where the deserializer stopped, for messages.
fn de_position(de: &ron::Deserializer<'_>) -> String {
    de.span_error(ron::Error::Fmt).span.start.to_string()
}
