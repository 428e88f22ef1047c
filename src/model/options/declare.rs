//! The two declaring macros. A section is written once, as
//!
//! ```text
//! options! {
//!     /// Shadow propagation (voxel grid) settings.
//!     pub struct ShadowOptions {
//!         /// Voxel edge (m); about one internode.
//!         #[range(1e-4, 100.0)]
//!         voxel_size_m: f32 = 0.1,
//!         ...
//!     }
//! }
//! ```
//!
//! and becomes the struct (`Clone, Debug, PartialEq`, serde with `default` and
//! `deny_unknown_fields`, every field `pub`), its `Default`, and its [`OptionSection`] and
//! [`OptionValue`] impls: the schema (doc, kind, range, stage, default) and the checks. A field
//! may carry `#[range(lo, hi)]` (inclusive; per element for triples) and `#[stage(Growth |
//! Mesh | Label)]` (default `Growth`: what a change invalidates, see [`Stage`]); a section may
//! end with `check = path::to::fn;`, a `fn(&Self, prefix: &str, &mut Vec<FieldProblem>)` for
//! rules that relate two fields, run after the per-field checks.
//!
//! [`OptionSection`]: super::OptionSection
//! [`OptionValue`]: super::OptionValue
//! [`Stage`]: super::Stage

/// Declares a section of options; see the [module docs](self).
macro_rules! options {
    (
        $(#[doc = $sdoc:literal])*
        $vis:vis struct $name:ident {
            $(
                $(#[doc = $fdoc:literal])*
                $(#[range($lo:expr, $hi:expr)])?
                $(#[stage($stage:ident)])?
                $field:ident : $ty:ty = $default:expr
            ),* $(,)?
        }
        $(check = $check:path;)?
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(default, deny_unknown_fields)]
        $vis struct $name {
            $(
                $(#[doc = $fdoc])*
                ///
                $(#[doc = concat!("Range `", stringify!($lo), "`–`", stringify!($hi), "`.")])?
                #[doc = concat!("Default `", stringify!($default), "`.")]
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self {
                    $($field: $default,)*
                }
            }
        }

        impl $crate::model::options::OptionSection for $name {
            const SECTION: $crate::model::options::Section = $crate::model::options::Section {
                name: stringify!($name),
                doc: concat!($($sdoc),*),
                fields: &[
                    $(
                        $crate::model::options::Field {
                            name: stringify!($field),
                            doc: concat!("", $($fdoc),*),
                            kind: <$ty as $crate::model::options::OptionValue>::KIND,
                            range: $crate::model::options::options!(@range $($lo, $hi)?),
                            stage: $crate::model::options::options!(@stage $($stage)?),
                            default_ron: || {
                                $crate::model::options::options!(@ron <$name as Default>::default().$field)
                            },
                        },
                    )*
                ],
            };

            fn check_fields(
                &self,
                prefix: &str,
                out: &mut Vec<$crate::model::options::FieldProblem>,
            ) {
                $(
                    $crate::model::options::OptionValue::check(
                        &self.$field,
                        &format!("{prefix}{}", stringify!($field)),
                        $crate::model::options::options!(@range $($lo, $hi)?),
                        out,
                    );
                )*
                $($check(self, prefix, out);)?
            }

            fn copy_stage(&mut self, from: &Self, stage: $crate::model::options::Stage) {
                $(
                    if $crate::model::options::options!(@stage $($stage)?) == stage {
                        self.$field = from.$field.clone();
                    }
                )*
            }

            fn same_stage(&self, other: &Self, stage: $crate::model::options::Stage) -> bool {
                true $(
                    && ($crate::model::options::options!(@stage $($stage)?) != stage
                        || self.$field == other.$field)
                )*
            }
        }

        impl $crate::model::options::OptionValue for $name {
            const KIND: $crate::model::options::Kind = $crate::model::options::Kind::Section(
                &<$name as $crate::model::options::OptionSection>::SECTION,
            );

            fn check(
                &self,
                path: &str,
                _range: Option<(f64, f64)>,
                out: &mut Vec<$crate::model::options::FieldProblem>,
            ) {
                $crate::model::options::OptionSection::check_fields(self, &format!("{path}."), out);
            }
        }
    };
    (@range) => { None };
    (@range $lo:expr, $hi:expr) => { Some(($lo as f64, $hi as f64)) };
    (@stage) => { $crate::model::options::Stage::Growth };
    (@stage $stage:ident) => { $crate::model::options::Stage::$stage };
    (@ron $value:expr) => {
        ron::to_string(&$value).unwrap_or_default().replace(',', ", ")
    };
}

/// Declares a choice among variants (an enum serialised by variant name); see the
/// [module docs](self).
macro_rules! choice {
    (
        $(#[doc = $edoc:literal])*
        $vis:vis enum $name:ident {
            $(
                $(#[doc = $vdoc:literal])*
                $variant:ident
            ),* $(,)?
        }
    ) => {
        $(#[doc = $edoc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
        $vis enum $name {
            $(
                $(#[doc = $vdoc])*
                $variant,
            )*
        }

        impl $crate::model::options::OptionValue for $name {
            const KIND: $crate::model::options::Kind =
                $crate::model::options::Kind::Choice(&$crate::model::options::Choice {
                    name: stringify!($name),
                    doc: concat!($($edoc),*),
                    variants: &[$((stringify!($variant), concat!("", $($vdoc),*))),*],
                });

            fn check(
                &self,
                _path: &str,
                _range: Option<(f64, f64)>,
                _out: &mut Vec<$crate::model::options::FieldProblem>,
            ) {
            }
        }
    };
}

pub(crate) use {choice, options};

#[cfg(test)]
mod tests {
    use crate::model::options::{FieldProblem, Kind, OptionSection, Stage};

    choice! {
        /// Modes.
        pub(crate) enum Mode {
            /// First.
            A,
            /// Second,
            /// in two lines.
            B,
        }
    }

    options! {
        /// An inner section.
        pub(crate) struct Inner {
            /// A count.
            #[range(1, 8)]
            count: u32 = 2,
        }
    }

    options! {
        /// A thing.
        pub(crate) struct Thing {
            /// Size (m).
            #[range(0.0, 1.0)]
            size_m: f32 = 0.5,
            /// Mode.
            #[stage(Mesh)]
            mode: Mode = Mode::A,
            /// Colour.
            #[range(0.0, 1.0)]
            #[stage(Label)]
            colour: [f32; 3] = [0.1, 0.2, 0.3],
            /// Nested.
            inner: Inner = Inner::default(),
        }
        check = size_below_count;
    }

    fn size_below_count(t: &Thing, prefix: &str, out: &mut Vec<FieldProblem>) {
        if t.size_m > t.inner.count as f32 {
            out.push(FieldProblem {
                path: format!("{prefix}size_m"),
                value: t.size_m.to_string(),
                expected: "below inner.count".into(),
            });
        }
    }

    #[test]
    fn one_declaration_gives_struct_schema_and_checks() {
        let t = Thing::default();
        assert_eq!(
            (t.size_m, t.mode, t.colour, t.inner.count),
            (0.5, Mode::A, [0.1, 0.2, 0.3], 2)
        );
        let s = &Thing::SECTION;
        assert_eq!((s.name, s.doc()), ("Thing", "A thing."));
        let names: Vec<&str> = s.fields.iter().map(|f| f.name).collect();
        assert_eq!(names, ["size_m", "mode", "colour", "inner"]);
        let size = s.field("size_m").unwrap();
        assert_eq!(
            (size.range, size.stage, size.default_text()),
            (Some((0.0, 1.0)), Stage::Growth, "0.5".into())
        );
        assert_eq!(size.help(), "Size (m). Range 0–1, default 0.5.");
        assert_eq!(s.field("colour").unwrap().default_text(), "(0.1, 0.2, 0.3)");
        assert_eq!(s.field("inner.count").unwrap().range, Some((1.0, 8.0)));
        let Kind::Choice(mode) = s.field("mode").unwrap().kind else {
            panic!("mode is a choice")
        };
        let variants: Vec<_> = mode.variants().collect();
        assert_eq!(variants, [("A", "First."), ("B", "Second, in two lines.")]);

        let bad = Thing {
            size_m: 1.5,
            colour: [0.1, 0.2, -0.1],
            inner: Inner { count: 0 },
            ..Thing::default()
        };
        let mut problems = Vec::new();
        bad.check_fields("thing.", &mut problems);
        let paths: Vec<&str> = problems.iter().map(|p| p.path.as_str()).collect();
        // Per field in order, then the cross-field rule.
        assert_eq!(
            paths,
            ["thing.size_m", "thing.colour[2]", "thing.inner.count", "thing.size_m"]
        );
        assert_eq!(
            problems[2].to_string(),
            "thing.inner.count = 0 is out of range (expected 1 to 8)"
        );

        let mut copy = Thing::default();
        assert!(copy.same_stage(&bad, Stage::Mesh), "no mesh field differs");
        assert!(!copy.same_stage(&bad, Stage::Growth) && !copy.same_stage(&bad, Stage::Label));
        copy.copy_stage(&bad, Stage::Mesh);
        assert_eq!(copy, Thing::default(), "no mesh field differs");
        copy.copy_stage(&bad, Stage::Label);
        assert_eq!(copy.colour, bad.colour);
        assert!(copy.same_stage(&bad, Stage::Label));
        assert_eq!(copy.size_m, 0.5);
    }
}
