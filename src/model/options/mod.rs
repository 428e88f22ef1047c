//! Options declared once. Every tunable of a preset is declared with `options!` (or
//! `choice!` for a list of variants): its name, type, default, valid range, what a
//! change to it invalidates, and its doc. That one declaration is the Rust struct (with serde
//! and `Default`), the schema the editor builds its panels from and `docs/presets.md` is
//! generated from, and the validation that reports every out-of-range value by its field path.
//! An option type can therefore live beside the code that uses it (the environments' options
//! live in `model::environment`); the preset only gathers the sections.
//!
//! Units come from the names (`_m`, `_rad`, `_px`, `_per_m3`, `_iterations`): a name carries its
//! unit, so the unit is declared there and nowhere else.

mod declare;
mod problem;
mod schema;
mod value;

pub(crate) use declare::{choice, options};
pub use problem::FieldProblem;
pub use schema::{Choice, Field, Kind, Section, Stage, Unit, label_of};
pub use value::{OptionSection, OptionValue};
