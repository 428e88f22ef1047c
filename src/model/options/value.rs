//! How each kind of option value is described and checked.

use super::problem::FieldProblem;
use super::schema::{Kind, Section, Stage};

/// A type an option may have: its [`Kind`] in the schema, and how a value is checked against
/// the option's declared range.
pub trait OptionValue {
    /// What the schema says about the type.
    const KIND: Kind;

    /// Pushes a problem for every part of `self` outside `range` (or otherwise invalid), naming
    /// it by `path`.
    fn check(&self, path: &str, range: Option<(f64, f64)>, out: &mut Vec<FieldProblem>);
}

/// A section of options declared with `options!`.
pub trait OptionSection: Sized {
    /// The section's schema.
    const SECTION: Section;

    /// Checks every field (and nested section), naming problems `prefix` + field path.
    fn check_fields(&self, prefix: &str, out: &mut Vec<FieldProblem>);

    /// Copies every field of `stage` from `from` into `self`.
    fn copy_stage(&mut self, from: &Self, stage: Stage);

    /// True when every field of `stage` is equal in `self` and `other` (what `copy_stage` would
    /// copy is already there), without copying anything.
    fn same_stage(&self, other: &Self, stage: Stage) -> bool;
}

fn out_of_range(out: &mut Vec<FieldProblem>, path: &str, value: String, (lo, hi): (f64, f64)) {
    out.push(FieldProblem {
        path: path.to_string(),
        value,
        expected: if lo == hi {
            format!("{lo}")
        } else {
            format!("{lo} to {hi}")
        },
    });
}

impl OptionValue for f32 {
    const KIND: Kind = Kind::F32;
    /// Compared (and shown) in f32, so a documented bound such as 1e-4 is itself valid.
    fn check(&self, path: &str, range: Option<(f64, f64)>, out: &mut Vec<FieldProblem>) {
        if let Some((lo, hi)) = range
            && !(*self >= lo as f32 && *self <= hi as f32)
        {
            out_of_range(out, path, format!("{self}"), (lo, hi));
        }
    }
}

impl OptionValue for f64 {
    const KIND: Kind = Kind::F64;
    fn check(&self, path: &str, range: Option<(f64, f64)>, out: &mut Vec<FieldProblem>) {
        if let Some((lo, hi)) = range
            && !(*self >= lo && *self <= hi)
        {
            out_of_range(out, path, format!("{self}"), (lo, hi));
        }
    }
}

macro_rules! unsigned {
    ($ty:ty, $kind:ident) => {
        impl OptionValue for $ty {
            const KIND: Kind = Kind::$kind;
            fn check(&self, path: &str, range: Option<(f64, f64)>, out: &mut Vec<FieldProblem>) {
                let v = *self as f64;
                if let Some((lo, hi)) = range
                    && !(v >= lo && v <= hi)
                {
                    out_of_range(out, path, format!("{v}"), (lo, hi));
                }
            }
        }
    };
}
unsigned!(u32, U32);
unsigned!(u64, U64);

impl OptionValue for bool {
    const KIND: Kind = Kind::Bool;
    fn check(&self, _: &str, _: Option<(f64, f64)>, _: &mut Vec<FieldProblem>) {}
}

impl OptionValue for String {
    const KIND: Kind = Kind::Text;
    fn check(&self, _: &str, _: Option<(f64, f64)>, _: &mut Vec<FieldProblem>) {}
}

impl OptionValue for [f32; 3] {
    const KIND: Kind = Kind::F32x3;
    fn check(&self, path: &str, range: Option<(f64, f64)>, out: &mut Vec<FieldProblem>) {
        for (k, v) in self.iter().enumerate() {
            v.check(&format!("{path}[{k}]"), range, out);
        }
    }
}

impl OptionValue for [f64; 3] {
    const KIND: Kind = Kind::F64x3;
    fn check(&self, path: &str, range: Option<(f64, f64)>, out: &mut Vec<FieldProblem>) {
        for (k, v) in self.iter().enumerate() {
            v.check(&format!("{path}[{k}]"), range, out);
        }
    }
}
