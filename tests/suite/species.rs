//! The species library (`presets/`): every species grows, within the published figures its
//! header states, into a tree that exports validator-clean.
//!
//! Each preset's header has a block
//!
//! ```text
//! // Published figures:
//! //   height_m         20       30       source …
//! ```
//!
//! one figure a line: the field (as `sylva grow --json` names it), the low and high ends of the
//! published range for an open-grown tree of the preset's age, and the source. The test grows
//! seeds 1–3 and checks the mean of each figure: one seed of a self-organising tree is one
//! individual, and individuals vary.

use crate::support;

use sylva::model::allometry::{Allometry, measure_plant};
use sylva::model::growth::grow;
use sylva::model::preset::Preset;
use sylva::model::seed::Seed;
use sylva::model::skeleton::SkeletonStats;

/// Species the issue asks for, at least.
const MIN_SPECIES: usize = 12;

/// Seeds averaged.
const SEEDS: [u64; 3] = [1, 2, 3];

/// One published range.
#[derive(Debug, Clone, PartialEq)]
struct Figure {
    field: String,
    low: f64,
    high: f64,
    source: String,
}

/// The figures of a preset's header; an error names the line that does not parse.
fn published_figures(text: &str) -> Result<Vec<Figure>, String> {
    let mut lines = text.lines().map(str::trim);
    if !lines.any(|l| l == "// Published figures:") {
        return Err("no \"// Published figures:\" line".into());
    }
    let mut out = Vec::new();
    for line in lines {
        let Some(rest) = line.strip_prefix("//   ") else { break };
        let mut words = rest.split_whitespace();
        let (Some(field), Some(low), Some(high)) = (words.next(), words.next(), words.next()) else {
            return Err(format!("a figure needs field, low, high and a source: {line}"));
        };
        let source = words.collect::<Vec<_>>().join(" ");
        let parse = |s: &str| s.parse::<f64>().map_err(|_| format!("{s} is not a number: {line}"));
        let (low, high) = (parse(low)?, parse(high)?);
        if !(low <= high) || source.is_empty() {
            return Err(format!("a figure needs low ≤ high and a source: {line}"));
        }
        out.push(Figure {
            field: field.to_string(),
            low,
            high,
            source,
        });
    }
    Ok(out)
}

/// The figure `field` of one grown plant (the names `sylva grow --json` prints); `None` for a
/// name it does not print.
fn figure(field: &str, stats: &SkeletonStats, a: &Allometry) -> Option<f64> {
    Some(match field {
        "height_m" => stats.height_m as f64,
        "crown_width_m" => stats.crown_width_m as f64,
        "dbh_m" => a.dbh_m as f64,
        "stems_at_breast_height" => a.stems_at_breast_height as f64,
        "crown_base_m" => a.crown_base_m as f64,
        "leaf_count" => a.leaf_count as f64,
        "leaf_area_m2" => a.leaf_area_m2 as f64,
        "crown_lai" => a.crown_lai as f64,
        _ => return None,
    })
}

/// The mean of every figure over [`SEEDS`] (each plant is grown once and all its figures read
/// from it: growing is the cost).
fn means(preset: &Preset, figures: &[Figure]) -> Vec<f64> {
    let mut sums = vec![0.0; figures.len()];
    for seed in SEEDS {
        let skeleton = grow(preset, Seed(seed)).unwrap().skeleton;
        let stats = skeleton.stats();
        let a = measure_plant(&skeleton, preset, Seed(seed));
        for (sum, f) in sums.iter_mut().zip(figures) {
            *sum += figure(&f.field, &stats, &a).expect("fields are checked before growing");
        }
    }
    sums.into_iter().map(|s| s / SEEDS.len() as f64).collect()
}

#[test]
fn header_figures_parse_and_reject_what_is_malformed() {
    let ok = "// x\n// Published figures:\n//   height_m 20 30 Mitchell 1974\n//   crown_lai 3 7 Breda 2003\n(\n";
    let f = published_figures(ok).unwrap();
    assert_eq!(f.len(), 2);
    assert_eq!(
        f[0],
        Figure {
            field: "height_m".into(),
            low: 20.0,
            high: 30.0,
            source: "Mitchell 1974".into()
        }
    );
    assert!(published_figures("(\n").unwrap_err().contains("Published figures"));
    let bad = [
        "// Published figures:\n//   height_m 30 20 Mitchell\n",
        "// Published figures:\n//   height_m 20 30\n",
        "// Published figures:\n//   height_m twenty 30 Mitchell\n",
    ];
    for text in bad {
        assert!(published_figures(text).is_err(), "{text}");
    }
    let (stats, a) = (SkeletonStats::default(), Allometry::default());
    assert_eq!(figure("girth_m", &stats, &a), None, "unknown figures are not measured");
    assert_eq!(figure("leaf_count", &stats, &a), Some(0.0));
}

#[test]
fn every_species_meets_its_published_figures() {
    let species = support::presets_in(&support::species_dir());
    assert!(species.len() >= MIN_SPECIES, "{} species", species.len());
    let mut failures = Vec::new();
    for (path, preset) in &species {
        let text = std::fs::read_to_string(path).unwrap();
        let figures = published_figures(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for field in ["height_m", "crown_width_m", "crown_base_m", "crown_lai"] {
            assert!(
                figures.iter().any(|f| f.field == field),
                "{}: states no {field}",
                path.display()
            );
        }
        assert!(
            figures
                .iter()
                .any(|f| f.field == "dbh_m" || f.field == "stems_at_breast_height"),
            "{}: states neither dbh_m nor stems_at_breast_height",
            path.display()
        );
        let (stats, a) = (SkeletonStats::default(), Allometry::default());
        for f in &figures {
            assert!(
                figure(&f.field, &stats, &a).is_some(),
                "{}: unknown figure {}",
                path.display(),
                f.field
            );
        }
        let name = path.file_stem().unwrap().to_string_lossy();
        for (f, mean) in figures.iter().zip(means(preset, &figures)) {
            eprintln!("{name:<20} {:<24} {mean:>12.3}  [{} – {}]", f.field, f.low, f.high);
            if !(f.low <= mean && mean <= f.high) {
                failures.push(format!(
                    "{name}: {} = {mean:.3} (mean of seeds {SEEDS:?}) is outside {} – {} ({})",
                    f.field, f.low, f.high, f.source
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_species_exports_validator_clean() {
    let dir = support::fresh_dir("species-export");
    let mut files = Vec::new();
    for (path, preset) in support::presets_in(&support::species_dir()) {
        let out = dir.join(format!("{}.glb", path.file_stem().unwrap().to_string_lossy()));
        let skeleton = grow(&preset, Seed(preset.seed)).unwrap().skeleton;
        let origin = sylva::model::export::Origin {
            preset_file: Some(&path),
            seed: Seed(preset.seed),
        };
        let options = sylva::model::export::ExportOptions::default();
        sylva::model::export::export_plant(&skeleton, &preset, origin, &options, &out)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        files.push(out);
    }
    // One validator run for all of them (Node starts once).
    for report in support::validate(&files) {
        support::assert_clean(&report);
    }
}
