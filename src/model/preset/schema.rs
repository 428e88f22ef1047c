//! What the editor knows about every preset option (tooltip, unit, documented range, enum variants),
//! read at run time from the doc comments of `options.rs`, so the docs are the single source.
//!
//! Doc lines are joined with single spaces (a blank `///` line leaves two). A field's range is the
//! `Range lo–hi` in its doc (en dash; `−` minus, `π`, `2π` and `2⁶⁴−1` are understood).

use std::sync::LazyLock;

/// The source the schema is read from.
const OPTIONS_RS: &str = include_str!("options.rs");

/// One option struct of `options.rs`.
#[derive(Clone, Debug, PartialEq)]
pub struct StructInfo {
    /// The Rust type name, e.g. `ShadowOptions`.
    pub name: String,
    /// The struct's doc comment.
    pub doc: String,
    /// Its public fields, in source order.
    pub fields: Vec<FieldInfo>,
}

/// One public field of an option struct.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldInfo {
    /// The field name, as serde names it.
    pub name: String,
    /// The Rust type as written, e.g. `f32`, `[f32; 3]`, `Option<GrowthVolume>`.
    pub ty: String,
    /// The doc comment: meaning, unit, range and default.
    pub doc: String,
    /// The documented `Range lo–hi` (per element for arrays), or `None` when the doc gives none.
    pub range: Option<(f64, f64)>,
    /// The unit, from the name's suffix.
    pub unit: Unit,
}

/// One enum of `options.rs`.
#[derive(Clone, Debug, PartialEq)]
pub struct EnumInfo {
    /// The Rust type name, e.g. `EnvironmentKind`.
    pub name: String,
    /// The enum's doc comment.
    pub doc: String,
    /// `(variant, doc)` in source order; the variant name is also its serde name.
    pub variants: Vec<(String, String)>,
}

/// The unit of an option, chosen by its name's suffix.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Unit {
    /// `_m`: metres.
    Metres,
    /// `_rad`: radians.
    Radians,
    /// `_px`: screen pixels.
    Pixels,
    /// `_per_m3`: per cubic metre.
    PerCubicMetre,
    /// `_iterations` (or a field named `iterations`): growth iterations.
    Iterations,
    /// No unit (a ratio, a count, a weight, text...).
    None,
}

impl Unit {
    /// The unit for a field name.
    pub fn from_name(name: &str) -> Unit {
        let has = |suffix: &str| name.strip_suffix(suffix).is_some_and(|rest| rest.ends_with('_'));
        if has("per_m3") {
            Unit::PerCubicMetre
        } else if has("m") {
            Unit::Metres
        } else if has("rad") {
            Unit::Radians
        } else if has("px") {
            Unit::Pixels
        } else if has("iterations") || name == "iterations" {
            Unit::Iterations
        } else {
            Unit::None
        }
    }

    /// What a UI shows after a value: "m", "rad", "px", "/m³", "iterations" or "".
    pub fn suffix(&self) -> &'static str {
        match self {
            Unit::Metres => "m",
            Unit::Radians => "rad",
            Unit::Pixels => "px",
            Unit::PerCubicMetre => "/m³",
            Unit::Iterations => "iterations",
            Unit::None => "",
        }
    }
}

static PARSED: LazyLock<(Vec<StructInfo>, Vec<EnumInfo>)> = LazyLock::new(|| parse(OPTIONS_RS));

/// Every option struct, in source order.
pub fn structs() -> &'static [StructInfo] {
    &PARSED.0
}

/// Every option enum, in source order.
pub fn enums() -> &'static [EnumInfo] {
    &PARSED.1
}

/// The struct with this Rust name.
pub fn struct_info(name: &str) -> Option<&'static StructInfo> {
    structs().iter().find(|s| s.name == name)
}

/// The enum with this Rust name.
pub fn enum_info(name: &str) -> Option<&'static EnumInfo> {
    enums().iter().find(|e| e.name == name)
}

/// The field at a dotted serde path from the root `Preset`, e.g. `environment.shadow.voxel_size_m`,
/// `leaves.colour` or `seed`. Only the last segment may name a field that is not itself a struct.
pub fn field(path: &str) -> Option<&'static FieldInfo> {
    let mut current = struct_info("Preset")?;
    let mut segments = path.split('.').peekable();
    while let Some(segment) = segments.next() {
        let f = current.fields.iter().find(|f| f.name == segment)?;
        if segments.peek().is_none() {
            return Some(f);
        }
        current = struct_info(strip_option(&f.ty))?;
    }
    None
}

/// `T` for `Option<T>`, else the type unchanged.
fn strip_option(ty: &str) -> &str {
    ty.strip_prefix("Option<")
        .and_then(|t| t.strip_suffix('>'))
        .map_or(ty, str::trim)
}

/// What is being read between a `pub struct` / `pub enum` line and its closing `}`.
enum Item {
    Struct(StructInfo),
    Enum(EnumInfo),
}

/// Reads the structs and enums of a Rust source, one item per line as rustfmt writes them.
fn parse(src: &str) -> (Vec<StructInfo>, Vec<EnumInfo>) {
    let mut structs = Vec::new();
    let mut enums = Vec::new();
    let mut doc: Vec<&str> = Vec::new();
    let mut current: Option<Item> = None;
    let first_word = |rest: &str| {
        rest.split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .next()
            .unwrap_or_default()
            .to_string()
    };
    for line in src.lines() {
        let t = line.trim();
        if let Some(d) = t.strip_prefix("///") {
            doc.push(d.trim());
            continue;
        }
        if let Some(rest) = t.strip_prefix("pub struct ") {
            current = Some(Item::Struct(StructInfo {
                name: first_word(rest),
                doc: doc.join(" "),
                fields: Vec::new(),
            }));
        } else if let Some(rest) = t.strip_prefix("pub enum ") {
            current = Some(Item::Enum(EnumInfo {
                name: first_word(rest),
                doc: doc.join(" "),
                variants: Vec::new(),
            }));
        } else if t == "}" {
            match current.take() {
                Some(Item::Struct(s)) => structs.push(s),
                Some(Item::Enum(e)) => enums.push(e),
                None => {}
            }
        } else if t.starts_with('#') {
            // Attributes sit between a doc comment and its item.
            continue;
        } else {
            match &mut current {
                Some(Item::Struct(s)) => {
                    if let Some((name, ty)) = t.strip_prefix("pub ").and_then(|rest| rest.split_once(':')) {
                        let name = name.trim().to_string();
                        let doc = doc.join(" ");
                        s.fields.push(FieldInfo {
                            ty: ty.trim().trim_end_matches(',').into(),
                            range: parse_range(&doc),
                            unit: Unit::from_name(&name),
                            name,
                            doc,
                        });
                    }
                }
                Some(Item::Enum(e)) => {
                    let name = first_word(t);
                    if !name.is_empty() {
                        e.variants.push((name, doc.join(" ")));
                    }
                }
                None => {}
            }
        }
        doc.clear();
    }
    (structs, enums)
}

/// The `Range lo–hi` stated in a doc, e.g. "Range 1e-4–100", "Range −100–100", "Range 0–2π".
fn parse_range(doc: &str) -> Option<(f64, f64)> {
    let (_, after) = doc.split_once("Range ")?;
    let token = after.split_whitespace().next()?;
    let token = token.trim_end_matches([',', '.', ';', ':']);
    let (lo, hi) = token.split_once('–')?;
    Some((parse_number(lo)?, parse_number(hi)?))
}

/// One bound: a decimal with optional `,` digit groups and `−` or `-` sign, `kπ`, or `bⁿ−k`.
fn parse_number(text: &str) -> Option<f64> {
    let text = text.replace('−', "-").replace(',', "");
    if let Some(k) = text.strip_suffix('π') {
        let k = match k {
            "" => 1.0,
            "-" => -1.0,
            _ => k.parse::<f64>().ok()?,
        };
        return Some(k * std::f64::consts::PI);
    }
    if let Some(at) = text.find(|c| superscript_digit(c).is_some()) {
        // A power such as 2⁶⁴, then an optional offset such as −1.
        let base: f64 = text[..at].parse().ok()?;
        let rest = &text[at..];
        let power_end = rest.find(|c| superscript_digit(c).is_none()).unwrap_or(rest.len());
        let power = rest[..power_end]
            .chars()
            .try_fold(0i32, |n, c| Some(n * 10 + superscript_digit(c)? as i32))?;
        let offset = match &rest[power_end..] {
            "" => 0.0,
            o => o.parse::<f64>().ok()?,
        };
        return Some(base.powi(power) + offset);
    }
    text.parse().ok()
}

/// The value of a superscript digit (⁰–⁹).
fn superscript_digit(c: char) -> Option<u32> {
    "⁰¹²³⁴⁵⁶⁷⁸⁹".chars().position(|d| d == c).map(|i| i as u32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    #[test]
    fn ranges_in_every_form_the_docs_use() {
        let cases: &[(&str, Option<(f64, f64)>)] = &[
            ("Voxel edge (m). Range 1e-4–100, default 0.1.", Some((1e-4, 100.0))),
            ("Caps. Range 1–50,000,000, default 2,000,000.", Some((1.0, 5e7))),
            ("Tropism. Range −100–100, default 0.1.", Some((-100.0, 100.0))),
            ("Half-angle (rad). Range 0.01–π, default 0.8.", Some((0.01, PI))),
            ("Roll (rad). Range 0–2π, default 2.39996.", Some((0.0, TAU))),
            ("RGB. Range 0–1 each, default (0.9, 1.0, 0.8).", Some((0.0, 1.0))),
            ("Falloff. Range 1.0001–100, default 2.", Some((1.0001, 100.0))),
            ("Seed. Range 0–2⁶⁴−1, default 1.", Some((0.0, u64::MAX as f64))),
            (
                "Version. Range 1–1 (this build reads version 1 only), default 1.",
                Some((1.0, 1.0)),
            ),
            ("Levels. Range 1–8", Some((1.0, 8.0))),
            ("Name. Default \"Untitled\".", None),
            ("Broken. Range 1-8, default 2.", None),
            ("Broken. Range a–b, default 2.", None),
        ];
        for (doc, want) in cases {
            assert_eq!(parse_range(doc), *want, "{doc}");
        }
    }

    #[test]
    fn units_follow_name_suffixes() {
        let cases = [
            ("voxel_size_m", Unit::Metres, "m"),
            ("origin_world_m", Unit::Metres, "m"),
            ("perception_half_angle_rad", Unit::Radians, "rad"),
            ("tolerance_px", Unit::Pixels, "px"),
            ("density_per_m3", Unit::PerCubicMetre, "/m³"),
            ("min_age_iterations", Unit::Iterations, "iterations"),
            ("iterations", Unit::Iterations, "iterations"),
            ("perception_radius_voxels", Unit::None, ""),
            ("shadow_a", Unit::None, ""),
            ("alpha", Unit::None, ""),
            ("max_internodes", Unit::None, ""),
            ("m", Unit::None, ""),
            ("rad", Unit::None, ""),
        ];
        for (name, unit, suffix) in cases {
            assert_eq!(Unit::from_name(name), unit, "{name}");
            assert_eq!(unit.suffix(), suffix, "{name}");
        }
    }

    #[test]
    fn parses_structs_enums_docs_and_attributes() {
        let src = "\
/// A thing.
#[derive(Debug)]
#[serde(default)]
pub struct Thing {
    /// Size (m). Range 0–1,
    /// default 0.5.
    pub size_m: f32,
    hidden: u32,
    /// Mode. Default A.
    pub mode: Mode,
}

impl Default for Thing {
    fn default() -> Self {
        Self { size_m: 0.5, hidden: 0, mode: Mode::A }
    }
}

/// Modes.
#[derive(Debug)]
pub enum Mode {
    /// First.
    A,
    /// Second,
    /// in two lines.
    #[serde(alias = \"b\")]
    B,
}
";
        let (structs, enums) = parse(src);
        assert_eq!(structs.len(), 1);
        let s = &structs[0];
        assert_eq!((s.name.as_str(), s.doc.as_str()), ("Thing", "A thing."));
        let names: Vec<_> = s.fields.iter().map(|f| (f.name.as_str(), f.ty.as_str())).collect();
        assert_eq!(names, [("size_m", "f32"), ("mode", "Mode")]);
        assert_eq!(s.fields[0].doc, "Size (m). Range 0–1, default 0.5.");
        assert_eq!(s.fields[0].range, Some((0.0, 1.0)));
        assert_eq!(s.fields[0].unit, Unit::Metres);
        assert_eq!(s.fields[1].range, None);
        assert_eq!(enums.len(), 1);
        assert_eq!((enums[0].name.as_str(), enums[0].doc.as_str()), ("Mode", "Modes."));
        assert_eq!(
            enums[0].variants,
            [
                ("A".into(), "First.".into()),
                ("B".into(), "Second, in two lines.".into())
            ]
        );
    }

    #[test]
    fn looks_up_paths_from_the_preset() {
        let f = field("environment.shadow.voxel_size_m").unwrap();
        assert_eq!(
            (f.ty.as_str(), f.unit, f.range),
            ("f32", Unit::Metres, Some((1e-4, 100.0)))
        );
        assert_eq!(field("growth.iterations").unwrap().ty, "u32");
        assert_eq!(field("leaves.colour").unwrap().ty, "[f32; 3]");
        assert_eq!(field("seed").unwrap().range, Some((0.0, u64::MAX as f64)));
        assert_eq!(field("volume").unwrap().ty, "Option<GrowthVolume>");
        assert!(field("environment").is_some());
        for missing in [
            "",
            "nope",
            "growth.nope",
            "seed.x",
            "growth.iterations.x",
            "environment..kind",
        ] {
            assert!(field(missing).is_none(), "{missing}");
        }
        assert_eq!(enum_info("LeafPlacement").unwrap().variants.len(), 2);
        assert!(struct_info("GrowthVolume").is_none());
    }
}
