//! The `sylva` binary: JSON summaries, exit codes and one-line errors.

use crate::support;

use std::path::Path;
use std::process::{Command, Output};
use support::fresh_dir;

fn sylva(args: &[&str]) -> Output {
    sylva_in(Path::new(env!("CARGO_MANIFEST_DIR")), args)
}

/// `sylva` run from another working folder.
fn sylva_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Bad input: exit code 2 and one line on stderr that contains `needle`; `what` names the case.
fn assert_input_error(o: &Output, needle: &str, what: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{what}: {e}");
    assert!(e.contains(needle), "{what}: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{what}: one line: {e}");
}

const OAK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/presets/oak.ron");

#[test]
fn grow_json_has_the_summary_fields() {
    let o = sylva(&[
        "grow",
        "--preset",
        "tests/fixtures/presets/oak.ron",
        "--seed",
        "3",
        "--iterations",
        "12",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert_eq!(stdout.lines().count(), 1, "one JSON object");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "preset",
        "seed",
        "iterations",
        "internodes",
        "buds",
        "height_m",
        "crown_width_m",
        "trunk_radius_m",
        "grow_secs",
        "skeleton_hash",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {stdout}");
    }
    assert_eq!(v["seed"], 3);
    assert_eq!(v["iterations"], 12);
    assert_eq!(v["skeleton_hash"].as_str().unwrap().len(), 16);
}

#[test]
fn grow_json_reports_the_foresters_figures() {
    let o = sylva(&["grow", "--preset", "tests/fixtures/presets/oak.ron", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let f = |key: &str| v[key].as_f64().unwrap_or_else(|| panic!("missing {key}: {stdout}"));
    let height_m = f("height_m");
    // An open-grown oak: a trunk a few centimetres to decimetres thick, a crown that starts
    // above the ground and below the top, a leaf area index of a real crown.
    assert!(f("dbh_m") > 0.0 && f("dbh_m") < 2.0, "{stdout}");
    assert!(f("stems_at_breast_height") >= 1.0, "{stdout}");
    assert!(f("crown_base_m") > 0.0 && f("crown_base_m") < height_m, "{stdout}");
    assert!(f("leaf_count") > 100.0, "{stdout}");
    let (area, projection) = (f("leaf_area_m2"), f("crown_projection_m2"));
    assert!(area > 0.0 && projection > 0.0, "{stdout}");
    assert!(
        (f("crown_lai") - area / projection).abs() < 1e-3 * f("crown_lai"),
        "{stdout}"
    );
    assert!(f("crown_lai") > 0.0, "{stdout}");
    // The text output says the same in words.
    let o = sylva(&["grow", "--preset", "tests/fixtures/presets/oak.ron"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("DBH ") && text.contains("crown base") && text.contains("LAI"),
        "{text}"
    );
}

#[test]
fn same_command_same_hash_and_threads_do_not_matter() {
    let run = |threads: &str| {
        let o = sylva(&[
            "grow",
            "--preset",
            "tests/fixtures/presets/topiary.ron",
            "--json",
            "--threads",
            threads,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["skeleton_hash"].as_str().unwrap().to_string()
    };
    assert_eq!(run("1"), run("2"));
}

#[test]
fn set_overrides_apply() {
    let o = sylva(&[
        "grow",
        "--preset",
        "tests/fixtures/presets/oak.ron",
        "--set",
        "growth.iterations=3",
        "--set",
        "allocation.lambda_start=0.5",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["iterations"], 3);
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let bad = std::env::temp_dir().join(format!("sylva-cli-{}.ron", std::process::id()));
    std::fs::write(&bad, "(format_version: 2, growth: (iterations: 3)").unwrap();
    let bad = bad.to_string_lossy().into_owned();
    let typo = std::env::temp_dir().join(format!("sylva-cli-typo-{}.ron", std::process::id()));
    let text = "(format_version: 2, volume: Some((shapes: [Cylinder(base_centre_m: (0.0, 0.0, 0.0), radius_m: 1.0, height_m: 2.0, heigth_m: 5.0)])))";
    std::fs::write(&typo, text).unwrap();
    let shape_typo = typo.to_string_lossy().into_owned();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["grow", "--preset", "tests/fixtures/presets/nope.ron"],
            "tests/fixtures/presets/nope.ron",
        ),
        (vec!["grow", "--preset", &bad], "sylva-cli-"),
        (
            vec![
                "grow",
                "--preset",
                "tests/fixtures/presets/oak.ron",
                "--set",
                "allocation.lamda=1",
            ],
            "lamda",
        ),
        (
            vec![
                "grow",
                "--preset",
                "tests/fixtures/presets/oak.ron",
                "--set",
                "allocation.lambda_start=2",
            ],
            "allocation.lambda_start = 2",
        ),
        (
            vec![
                "grow",
                "--preset",
                "tests/fixtures/presets/oak.ron",
                "--set",
                "nonsense",
            ],
            "path.to.field=VALUE",
        ),
        (
            vec![
                "grow",
                "--preset",
                "tests/fixtures/presets/oak.ron",
                "--set",
                "environment.shadow.voxel_size_m=0.0001",
            ],
            "voxel_size_m",
        ),
        (
            vec!["grow", "--preset", "tests/fixtures/presets/oak.ron", "--threads", "0"],
            "--threads",
        ),
        (
            vec![
                "grow",
                "--preset",
                "tests/fixtures/presets/oak.ron",
                "--threads",
                "100000",
            ],
            "--threads",
        ),
        (
            vec![
                "grow",
                "--preset",
                "tests/fixtures/presets/oak.ron",
                "--iterations",
                "-1",
            ],
            "-1",
        ),
        (
            vec![
                "grow",
                "--preset",
                "tests/fixtures/presets/oak.ron",
                "--iterations",
                "10001",
            ],
            "(set on the command line)",
        ),
        (
            vec![
                "grow",
                "--preset",
                "tests/fixtures/presets/oak.ron",
                "--sketch",
                "tree.jpg",
            ],
            ".png",
        ),
        (
            vec![
                "grow",
                "--preset",
                "tests/fixtures/presets/topiary.ron",
                "--set",
                "volume=None",
            ],
            "tests/fixtures/presets/topiary.ron",
        ),
        (vec!["grow", "--preset", &shape_typo], "heigth_m"),
        (
            vec!["grow", "--preset", "tests/fixtures/presets/oak.ron", "--bogus"],
            "--bogus",
        ),
        (vec!["bench", "--internodes", "0"], "--internodes"),
    ];
    for (args, needle) in cases {
        let o = sylva(&args);
        assert_input_error(&o, needle, &format!("{args:?}"));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    }
}

#[test]
fn set_takes_json_values_for_whole_groups() {
    let volume = r#"volume={"shapes": [{"Sphere": {"centre_m": [0, 1, 0], "radius_m": 1.5}}]}"#;
    let o = sylva(&[
        "grow",
        "--preset",
        "tests/fixtures/presets/oak.ron",
        "--iterations",
        "6",
        "--set",
        volume,
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        v["height_m"].as_f64().unwrap() < 2.6,
        "the sphere bounds the crown: {v}"
    );
    assert_eq!(v["iterations_requested"], 6);
}

#[test]
fn check_reports_every_preset() {
    let o = sylva(&[
        "check",
        "tests/fixtures/presets/oak.ron",
        "tests/fixtures/presets/conifer.ron",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bad = std::env::temp_dir().join(format!("sylva-check-{}.ron", std::process::id()));
    std::fs::write(
        &bad,
        "(format_version: 2, allocation: (lambda_start: 3.0), pipe: (exponent: 0.0))",
    )
    .unwrap();
    let o = sylva(&["check", "tests/fixtures/presets/oak.ron", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("ok: tests/fixtures/presets/oak.ron"), "{out}");
    assert!(
        out.contains("allocation.lambda_start = 3") && out.contains("pipe.exponent = 0"),
        "{out}"
    );
    // A folder checks every preset in it.
    let o = sylva(&["check", "presets"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let species = support::presets_in(&support::species_dir()).len();
    assert!(species >= 12, "{species} species");
    assert_eq!(out.lines().filter(|l| l.starts_with("ok: ")).count(), species, "{out}");
}

#[test]
fn sketch_writes_a_png() {
    let png = std::env::temp_dir().join(format!("sylva-sketch-{}.png", std::process::id()));
    let o = sylva(&[
        "grow",
        "--preset",
        "tests/fixtures/presets/shrub.ron",
        "--iterations",
        "8",
        "--sketch",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!((img.width(), img.height()), (1024, 512));
    let dark = img.pixels().filter(|p| p.0[0] < 200).count();
    assert!(dark > 100, "the sketch shows branches");
}

#[test]
fn grow_out_writes_glb_and_reports_the_mesh() {
    let dir = fresh_dir("grow_out");
    // A young oak exported to `out` with `extra` flags; the --json summary.
    let export = |out: &std::path::Path, extra: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "grow",
            "--preset",
            "tests/fixtures/presets/oak.ron",
            "--iterations",
            "14",
            "--json",
        ];
        args.extend(["--out", out.to_str().unwrap()]);
        args.extend_from_slice(extra);
        let o = sylva(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let out = dir.join("oak.glb");
    let png = dir.join("lods.png");
    let v = export(&out, &["--lods", "3", "--mesh-sketch", png.to_str().unwrap()]);
    for key in [
        "triangles_per_lod",
        "leaves",
        "mesh_secs",
        "export_secs",
        "bytes",
        "left_out",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["triangles_per_lod"].as_array().unwrap().len(), 3);
    assert_eq!(v["bytes"].as_u64().unwrap(), std::fs::metadata(&out).unwrap().len());
    assert_eq!(&std::fs::read(&out).unwrap()[..4], b"glTF");
    // One 256 px view per level, each showing the tree (not just the background).
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!((img.width(), img.height()), (3 * 256, 256));
    for level in 0..3 {
        let drawn = (level * 256..(level + 1) * 256)
            .flat_map(|x| (0..256).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0[1] < 200)
            .count();
        assert!(drawn > 500, "level {level} view shows {drawn} tree pixels");
    }

    // A far view: fewer triangles, and the summary says what was left out.
    let f = export(
        &dir.join("far.glb"),
        &["--view-distance", "80", "--screen-height-px", "720"],
    );
    assert!(f["triangles_per_lod"][0].as_u64() < v["triangles_per_lod"][0].as_u64());
    assert!(f["left_out"][0].as_str().unwrap().contains("left out"), "{f}");

    // The forester's figures come from the mesh's own leaves, all of them whatever the view
    // keeps: the same figures as without --out.
    let o = sylva(&[
        "grow",
        "--preset",
        "tests/fixtures/presets/oak.ron",
        "--iterations",
        "14",
        "--json",
    ]);
    let plain: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["leaf_count"], v["leaves"], "{v}");
    for key in [
        "dbh_m",
        "stems_at_breast_height",
        "crown_base_m",
        "leaf_count",
        "leaf_area_m2",
        "crown_projection_m2",
        "crown_lai",
    ] {
        assert!(plain[key].is_number(), "missing {key}: {plain}");
        assert_eq!(v[key], plain[key], "{key}");
        assert_eq!(f[key], plain[key], "{key}");
    }
}

#[test]
fn grow_out_rejects_bad_flags_with_one_line() {
    let dir = fresh_dir("grow_bad");
    let cases: [(&[&str], &str); 8] = [
        (&["--out", "tree.obj"], "NAME.glb or NAME.gltf"),
        (&["--out", "no/such/dir/t.glb"], "folder to export into does not exist"),
        (&["--out", "."], "NAME.glb"),
        (&["--lods", "2"], "add --out"),
        (&["--seed", "-1"], "--seed"),
        (&["--out", "t.glb", "--view-distance", "10"], "screen-height-px"),
        (
            &["--out", "t.glb", "--view-distance", "-1", "--screen-height-px", "100"],
            "--view-distance",
        ),
        (&["--out", "t.glb", "--lods", "9"], "lods"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["grow", "--preset", OAK, "--iterations", "3"];
        args.extend_from_slice(extra);
        assert_input_error(&sylva_in(&dir, &args), needle, &format!("{extra:?}"));
    }
    assert!(!dir.join("tree.obj").exists() && !dir.join("t.glb").exists());
    // A folder in the way of the file.
    std::fs::create_dir_all(dir.join("taken.glb")).unwrap();
    let o = sylva_in(&dir, &["grow", "--preset", OAK, "--out", "taken.glb"]);
    assert_input_error(&o, "is a folder", "folder in the way");
}

#[test]
fn batch_refuses_bad_input_before_any_work() {
    let dir = fresh_dir("batch_bad");
    let (a, b) = (dir.join("a"), dir.join("b"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    std::fs::copy("tests/fixtures/presets/oak.ron", a.join("tree.ron")).unwrap();
    std::fs::copy("tests/fixtures/presets/birch.ron", b.join("tree.ron")).unwrap();
    let out = dir.join("out");
    let out_s = out.to_str().unwrap();
    let cases: [(Vec<&str>, &str); 5] = [
        (
            vec!["--presets", a.to_str().unwrap(), b.to_str().unwrap()],
            "share a file name",
        ),
        (
            vec!["--presets", "tests/fixtures/presets", "tests/fixtures/presets/oak.ron"],
            "listed twice",
        ),
        (vec!["--presets", "no/such/presets"], "no such preset file or folder"),
        (
            vec!["--presets", "tests/fixtures/presets/oak.ron", "--set", "lod.levels=0"],
            "lod.levels = 0",
        ),
        (
            vec!["--presets", "tests/fixtures/presets/oak.ron", "--seeds", "1..2000000"],
            "at most 1,000,000 seeds",
        ),
    ];
    for (args, needle) in cases {
        let mut all = vec!["batch", "--out-dir", out_s];
        all.extend(args.iter().copied());
        let o = sylva(&all);
        assert_input_error(&o, needle, &format!("{args:?}"));
        assert!(!out.join("batch.json").exists(), "{args:?}: work was done");
    }
}

#[test]
fn batch_exports_every_item_and_reports_failures() {
    let dir = fresh_dir("batch");
    let bad = dir.join("broken.ron");
    std::fs::write(&bad, "( growth: ( iterations: \"many\" ) )").unwrap();
    let out = dir.join("out");
    let o = sylva(&[
        "batch",
        "--presets",
        "tests/fixtures/presets/shrub.ron",
        bad.to_str().unwrap(),
        "tests/fixtures/presets/columnar.ron",
        "--seeds",
        "1..2",
        "--out-dir",
        out.to_str().unwrap(),
        "--jobs",
        "2",
        "--set",
        "growth.iterations=10",
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "a failed item makes the run fail: {}",
        stderr(&o)
    );
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("batch.json")).unwrap()).unwrap();
    let items = report["items"].as_array().unwrap();
    assert_eq!(items.len(), 6);
    assert_eq!(report["failed"], 2);
    for item in items {
        let failed = item["preset"].as_str().unwrap().ends_with("broken.ron");
        assert_eq!(item["error"].is_string(), failed, "{item}");
        if failed {
            assert!(item["error"].as_str().unwrap().contains("growth.iterations"), "{item}");
        } else {
            let file = item["file"].as_str().unwrap();
            assert_eq!(std::fs::metadata(file).unwrap().len(), item["bytes"].as_u64().unwrap());
            assert_eq!(item["hash"].as_str().unwrap().len(), 16);
        }
    }
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("columnar_seed2.glb") && table.contains("triangles per LOD"),
        "{table}"
    );
}

#[test]
fn batch_shards_partition_the_work() {
    let dir = fresh_dir("shards");
    let run_shard = |shard: &str| {
        sylva(&[
            "batch",
            "--presets",
            "tests/fixtures/presets/shrub.ron",
            "tests/fixtures/presets/weeping.ron",
            "--seeds",
            "1..4",
            "--out-dir",
            dir.to_str().unwrap(),
            "--shard",
            shard,
            "--set",
            "growth.iterations=6",
        ])
    };
    let mut seen = Vec::new();
    for shard in ["0/3", "1/3", "2/3"] {
        let o = run_shard(shard);
        assert!(o.status.success(), "{}", stderr(&o));
        let (i, n) = shard.split_once('/').unwrap();
        let path = dir.join(format!("batch-shard-{i}-of-{n}.json"));
        let report: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
        assert_eq!(report["items_total"], 8);
        for item in report["items"].as_array().unwrap() {
            seen.push(item["index"].as_u64().unwrap());
        }
    }
    seen.sort();
    assert_eq!(
        seen,
        (0..8).collect::<Vec<u64>>(),
        "every item exactly once over the shards"
    );
    // Deterministic: the same shard again writes the same files.
    let before = std::fs::read(dir.join("shrub_seed1.glb")).unwrap();
    let o = run_shard("0/3");
    assert!(o.status.success());
    assert!(std::fs::read(dir.join("shrub_seed1.glb")).unwrap() == before);
}

#[test]
fn batch_set_is_judged_on_the_presets_it_names() {
    // A path that only topiary has (its volume) is fine for batch as for grow.
    let dir = fresh_dir("batch_set");
    let o = sylva(&[
        "batch",
        "--presets",
        "tests/fixtures/presets/topiary.ron",
        "--set",
        "volume.shapes.1.Sphere.radius_m=0.7",
        "--set",
        "growth.iterations=8",
        "--out-dir",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("topiary_seed1.glb").exists());
}

#[test]
fn an_export_with_nothing_left_to_draw_is_refused() {
    let dir = fresh_dir("nothing");
    let out = dir.join("e.glb");
    let o = sylva(&[
        "grow",
        "--preset",
        "tests/fixtures/presets/oak.ron",
        "--iterations",
        "6",
        "--set",
        "leaves.enabled=false",
        "--view-distance",
        "1e7",
        "--screen-height-px",
        "100",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_input_error(&o, "nothing is left to draw", "far view");
    assert!(!out.exists());
}

#[test]
fn sky_prints_the_zenith_check_value_and_json() {
    let o = sylva(&[
        "sky",
        "--turbidity",
        "2",
        "--sun-zenith-deg",
        "30",
        "--view-zenith-deg",
        "0",
        "--view-azimuth-deg",
        "0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("Y 5.886743 kcd/m²") && text.contains("x 0.251421"),
        "{text}"
    );
    let o = sylva(&[
        "sky",
        "--turbidity",
        "6",
        "--sun-zenith-deg",
        "60",
        "--view-zenith-deg",
        "70",
        "--view-azimuth-deg",
        "180",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in ["x", "y", "Y"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{v}");
    }
    assert_eq!(v["rgb"].as_array().unwrap().len(), 3);
    // The same from the library, to the last digit JSON carries.
    let sky = sylva::model::sky::PreethamSky::new(6.0, 60f64.to_radians(), 0.0).unwrap();
    let s = sky.sample_angles(70f64.to_radians(), 180f64.to_radians());
    assert_eq!(v["Y"].as_f64().unwrap(), s.luminance_kcd_m2);
    // Negative azimuths read as angles, not flags.
    let o = sylva(&[
        "sky",
        "--sun-zenith-deg",
        "60",
        "--sun-azimuth-deg",
        "-30",
        "--view-zenith-deg",
        "70",
        "--view-azimuth-deg",
        "-30",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn sky_rejects_out_of_range_input_naming_the_flag() {
    for (args, flag) in [
        (vec!["--turbidity", "1.5", "--sun-zenith-deg", "30"], "--turbidity"),
        (vec!["--turbidity", "11", "--sun-zenith-deg", "30"], "--turbidity"),
        (vec!["--sun-zenith-deg", "200"], "--sun-zenith-deg"),
        (
            vec!["--latitude-deg", "95", "--day-of-year", "10", "--solar-time-h", "12"],
            "--latitude-deg",
        ),
        (
            vec!["--sun-zenith-deg", "30", "--sun-azimuth-deg", "inf"],
            "--sun-azimuth-deg",
        ),
    ] {
        let mut all = vec!["sky", "--view-zenith-deg", "0", "--view-azimuth-deg", "0"];
        all.extend(args);
        assert_input_error(&sylva(&all), flag, &format!("{all:?}"));
    }
}

#[cfg(feature = "render")]
#[test]
fn grow_and_render_fit_an_error_budget_and_refuse_a_bad_one() {
    let dir = fresh_dir("cli-budget");
    let out = dir.join("far.glb");
    // A young oak exported by `grow` with `seed` and `extra` flags: the --json summary and stderr.
    let grow = |seed: &str, out: &Path, extra: &[&str]| {
        let mut args = vec![
            "grow",
            "--preset",
            "tests/fixtures/presets/oak.ron",
            "--iterations",
            "14",
            "--seed",
            seed,
        ];
        args.extend(["--json", "--out", out.to_str().unwrap()]);
        args.extend_from_slice(extra);
        let o = sylva(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (v, stderr(&o))
    };
    let far = [
        "--view-distance",
        "120",
        "--screen-height-px",
        "720",
        "--error-budget",
        "3",
    ];
    let (v, e) = grow("3", &out, &far);
    // It says what it chose and what it measured, and exports the choice: far away, fewer
    // triangles than full detail.
    assert!(e.contains("error budget ΔE 3: ") && e.contains("measured ΔE"), "{e}");
    assert!(e.contains("(taken)"), "{e}");
    let fitted = v["triangles_per_lod"][0].as_u64().unwrap();
    let (full, _) = grow("3", &dir.join("full.glb"), &[]);
    assert!(fitted < full["triangles_per_lod"][0].as_u64().unwrap(), "{v}");
    // --seed is the seed the fit grows: same seed, same fit; another seed, another plant.
    assert_eq!(v["seed"], 3);
    let (again, _) = grow("3", &out, &far);
    assert_eq!(again["skeleton_hash"], v["skeleton_hash"], "same seed, same fit");
    let (other, _) = grow("4", &out, &far);
    assert_ne!(other["skeleton_hash"], v["skeleton_hash"], "--seed reaches the fit");

    let png = dir.join("fit.png");
    let o = sylva(&[
        "render",
        "--preset",
        "tests/fixtures/presets/oak.ron",
        "--out",
        png.to_str().unwrap(),
        "--width",
        "128",
        "--height",
        "128",
        "--error-budget",
        "4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("error budget ΔE 4: "), "{}", stderr(&o));
    assert_eq!(image::open(&png).unwrap().width(), 128);
    for bad in ["0", "nan", "1000"] {
        assert_input_error(
            &sylva(&[
                "render",
                "--preset",
                "tests/fixtures/presets/oak.ron",
                "--out",
                png.to_str().unwrap(),
                "--error-budget",
                bad,
            ]),
            "--error-budget",
            bad,
        );
    }
    // A budget needs a view to fit for.
    assert_input_error(
        &sylva(&[
            "grow",
            "--preset",
            "tests/fixtures/presets/oak.ron",
            "--out",
            out.to_str().unwrap(),
            "--error-budget",
            "3",
        ]),
        "--view-distance",
        "a budget without a view",
    );
}

#[cfg(feature = "render")]
#[test]
fn render_writes_a_png_of_the_requested_size() {
    let dir = fresh_dir("render");
    let out = dir.join("birch.png");
    let o = sylva(&[
        "render",
        "--preset",
        "tests/fixtures/presets/birch.ron",
        "--seed",
        "9",
        "--out",
        out.to_str().unwrap(),
        "--width",
        "160",
        "--height",
        "90",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["width"], 160);
    assert!(v["leaves_drawn"].as_u64().unwrap() <= v["leaves"].as_u64().unwrap());
    assert!(v["kept_fraction"].as_f64().unwrap() > 0.0);
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (160, 90));
    // The sun from place, day and time: 50°N at 9 h solar time on the June solstice stands
    // about 46° high in the east-south-east.
    let o = sylva(&[
        "render",
        "--preset",
        "tests/fixtures/presets/birch.ron",
        "--out",
        out.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "18",
        "--latitude-deg",
        "50",
        "--day-of-year",
        "172",
        "--solar-time-h",
        "9",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sun: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (elevation, azimuth) = (
        sun["sun_elevation_deg"].as_f64().unwrap(),
        sun["sun_azimuth_deg"].as_f64().unwrap(),
    );
    assert!(
        (elevation - 46.2).abs() < 0.5 && (azimuth - 110.4).abs() < 0.5,
        "{elevation} {azimuth}"
    );
    // Not one flat colour: sky, ground and a tree.
    let rgb = img.to_rgb8();
    let first = rgb.get_pixel(0, 0);
    assert!(rgb.pixels().filter(|p| *p != first).count() > 160 * 90 / 2);
}

#[cfg(feature = "render")]
#[test]
fn render_looks_at_the_requested_height_for_a_close_up() {
    let dir = fresh_dir("render-close-up");
    let render = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![
            "render",
            "--preset",
            "tests/fixtures/presets/oak.ron",
            "--out",
            out.to_str().unwrap(),
            "--width",
            "64",
            "--height",
            "36",
            "--json",
        ];
        args.extend_from_slice(extra);
        let o = sylva(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (v, image::open(&out).unwrap().to_rgb8())
    };
    let (whole, whole_img) = render("whole.png", &[]);
    let (close, close_img) = render("fork.png", &["--camera-target-height", "0.8", "--camera-distance", "3"]);
    // By default the camera looks at the middle of the plant's bounds (the oak is ~5 m tall).
    let default_height = whole["camera_target_height_m"].as_f64().unwrap();
    assert!(default_height > 1.5, "{default_height}");
    assert_eq!(close["camera_target_height_m"], 0.8);
    assert_eq!(close["camera_distance_m"], 3.0);
    // Looking at the trunk from 3 m, the bark fills far more of the picture: more dark pixels.
    let dark = |img: &image::RgbImage| img.pixels().filter(|p| p.0.iter().all(|&c| c < 60)).count();
    assert!(
        dark(&close_img) > 2 * dark(&whole_img).max(1),
        "close-up {} dark pixels, whole plant {}",
        dark(&close_img),
        dark(&whole_img)
    );
}

#[cfg(feature = "render")]
#[test]
fn render_rejects_bad_input_and_says_what_to_install_without_a_gpu() {
    let dir = fresh_dir("render-bad");
    let png = dir.join("x.png");
    let png = png.to_str().unwrap();
    for (args, needle) in [
        (vec!["--turbidity", "12"], "--turbidity"),
        (vec!["--sun-elevation-deg", "100"], "--sun-elevation-deg"),
        (vec!["--camera-elevation-deg", "90"], "--camera-elevation-deg"),
        (vec!["--lod-distance", "-1"], "--lod-distance"),
        (vec!["--camera-elevation-deg", "-80"], "below the ground"),
        (vec!["--camera-target-height", "-1"], "--camera-target-height"),
        (vec!["--camera-target-height", "NaN"], "--camera-target-height"),
        (vec!["--width", "-5"], "--width"),
        (
            vec!["--latitude-deg", "50", "--day-of-year", "10", "--solar-time-h", "-1"],
            "--solar-time-h",
        ),
        (vec!["--ev100", "40"], "--ev100"),
        (
            vec!["--latitude-deg", "91", "--day-of-year", "172", "--solar-time-h", "9"],
            "--latitude-deg",
        ),
        (
            vec![
                "--latitude-deg",
                "50",
                "--day-of-year",
                "172",
                "--solar-time-h",
                "9",
                "--sun-elevation-deg",
                "3",
            ],
            "--sun-elevation-deg",
        ),
    ] {
        let mut all = vec!["render", "--preset", "tests/fixtures/presets/birch.ron", "--out", png];
        all.extend(args);
        assert_input_error(&sylva(&all), needle, &format!("{all:?}"));
    }
    let o = sylva(&[
        "render",
        "--preset",
        "tests/fixtures/presets/birch.ron",
        "--out",
        dir.join("x.jpg").to_str().unwrap(),
    ]);
    assert_input_error(&o, ".png", "a .jpg output");
    // A folder where the PNG should go is refused before any work.
    let folder = dir.join("in-the-way.png");
    std::fs::create_dir_all(&folder).unwrap();
    let o = sylva(&[
        "render",
        "--preset",
        "tests/fixtures/presets/birch.ron",
        "--out",
        folder.to_str().unwrap(),
    ]);
    assert_input_error(&o, "folder", "a folder in the way");
    // No Vulkan driver at all: a message that says what to install, and no file.
    let o = Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args(["render", "--preset", "tests/fixtures/presets/birch.ron", "--out", png])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("mesa-vulkan-drivers"), "{}", stderr(&o));
    assert!(!std::path::Path::new(png).exists());
}

#[cfg(feature = "gui")]
#[test]
fn edit_refuses_bad_input_before_a_window_and_says_why_it_cannot_open_one() {
    assert_input_error(
        &sylva(&["edit", "--preset", "nope.ron"]),
        "nope.ron",
        "a missing preset",
    );
    assert_input_error(
        &sylva(&["edit", "--resolution", "3"]),
        "--resolution",
        "a resolution out of range",
    );
    // No display at all: one line that says so, exit 1, not a panic.
    let o = Command::new(env!("CARGO_BIN_EXE_sylva"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the editor window could not start"),
        "{}",
        stderr(&o)
    );
}

#[cfg(feature = "render")]
#[test]
fn tradeoff_writes_a_report_with_a_plot_per_sweep_and_refuses_bad_input() {
    let dir = fresh_dir("cli-tradeoff");
    let out = dir.join("report");
    let o = sylva(&[
        "tradeoff",
        "--quick",
        "--size",
        "96",
        "--out-dir",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(out.join("README.md")).unwrap();
    let sections: Vec<&str> = md.lines().filter(|l| l.starts_with("## ")).collect();
    assert_eq!(sections.len(), 18, "{sections:?}");
    for heading in [
        "voxel size",
        "marker density",
        "chord tolerance",
        "sides per ring",
        "MSAA samples",
        "contrast correction",
        "with area compensation",
        "Twig area compensation",
        "Impostor against mesh levels",
        "Shadow map",
        "vertex encoding",
        "Model only",
    ] {
        assert!(md.contains(heading), "no {heading} section");
    }
    // Every plot exists and decodes; every sweep's first row is its reference (no error).
    for link in md
        .split("](")
        .skip(1)
        .filter_map(|s| s.split(')').next())
        .filter(|s| s.ends_with(".png"))
    {
        image::open(out.join(link)).unwrap_or_else(|e| panic!("{link}: {e}"));
    }
    // The binary counts heap bytes: growth rows give their peak memory.
    let voxel = md.split("## Shadow grid: voxel size").nth(1).unwrap();
    let header = voxel.lines().find(|l| l.starts_with("| setting")).unwrap();
    let column = header.split('|').position(|c| c.trim() == "peak heap MB").unwrap();
    let row = voxel.lines().find(|l| l.starts_with("| 0.")).unwrap();
    let peak_mb: f64 = row.split('|').nth(column).unwrap().trim().parse().unwrap_or(f64::NAN);
    assert!(peak_mb > 0.1, "peak heap of the finest grid: {row}");
    // Quantised vertices: a much smaller file that a viewer shows all but unchanged.
    let encoding = md.split("## Export: vertex encoding").nth(1).unwrap();
    let header = encoding.lines().find(|l| l.starts_with("| setting")).unwrap();
    let column = |name: &str| header.split('|').position(|c| c.trim() == name).unwrap();
    let row = encoding.lines().find(|l| l.starts_with("| quantized")).unwrap();
    let value = |name: &str| -> f64 {
        row.split('|')
            .nth(column(name))
            .unwrap()
            .trim()
            .parse()
            .unwrap_or(f64::NAN)
    };
    assert!(value("÷ f32") < 0.8, "quantised file size: {row}");
    assert!(value("ΔE mean") < 1.0, "quantised image error: {row}");
    assert!(value("Hausdorff mm") <= value("max position error mm") * 1.01, "{row}");
    let sweeps = md.split("## Model only").next().unwrap();
    for table in sweeps.split("|---|").skip(1) {
        let first = table.lines().nth(1).unwrap();
        assert!(
            first.trim_end().ends_with("| 0 |"),
            "the reference row has no error: {first}"
        );
    }
    assert_input_error(
        &sylva(&[
            "tradeoff",
            "--markers-preset",
            "tests/fixtures/presets/oak.ron",
            "--out-dir",
            out.to_str().unwrap(),
        ]),
        "SpaceColonisation",
        "a shadow preset for the marker sweeps",
    );
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    assert_input_error(
        &sylva(&["tradeoff", "--out-dir", file.to_str().unwrap()]),
        "--out-dir",
        "a file as out dir",
    );
}

#[test]
fn bench_grows_a_preset_on_and_times_its_export() {
    let dir = fresh_dir("bench_preset_export");
    let out = dir.join("oak.glb");
    let o = sylva(&[
        "bench",
        "--preset",
        OAK,
        "--internodes",
        "3000",
        "--runs",
        "1",
        "--export",
        out.to_str().unwrap(),
        "--quantize",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["preset"], "Oak");
    let n = r["internodes"].as_u64().unwrap();
    assert!(n >= 3000, "grown on until it holds the internodes asked for: {n}");
    let shed = r["shed_internodes"].as_u64().unwrap();
    assert!(r["grown_per_sec"].as_f64().unwrap() >= r["internodes_per_sec"].as_f64().unwrap());
    assert!(shed < 100 * n);
    let e = &r["export"];
    assert_eq!(e["encoding"], "quantized");
    assert!(e["finest_triangles"].as_u64().unwrap() > 0);
    assert!(e["triangles"].as_u64().unwrap() >= e["finest_triangles"].as_u64().unwrap());
    assert_eq!(e["bytes"].as_u64().unwrap(), std::fs::metadata(&out).unwrap().len());
    let report = &support::validate(std::slice::from_ref(&out))[0];
    support::assert_clean(report);
    // The same preset at its own age when no count is asked for: the plain `grow` tree.
    let own = sylva(&["bench", "--preset", OAK, "--runs", "1", "--json"]);
    let grow = sylva(&["grow", "--preset", OAK, "--json"]);
    let (own, grow): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&own.stdout).unwrap(),
        serde_json::from_slice(&grow.stdout).unwrap(),
    );
    assert_eq!(own["skeleton_hash"], grow["skeleton_hash"]);
}
