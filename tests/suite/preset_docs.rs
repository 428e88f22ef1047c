//! docs/presets.md is generated from the option schema (`sylva::model::preset::schema`, declared
//! once with `options!`). Regenerate with
//! `SYLVA_BLESS=1 cargo test --release --test suite preset_docs`.

use sylva::model::preset::schema;

fn render() -> String {
    let mut md = String::from(
        "# Preset options\n\nGenerated from the option declarations (`options!` in `src/model/preset/options.rs` \
         and `src/model/environment/`) by `tests/suite/preset_docs.rs`\n\
         (`SYLVA_BLESS=1 cargo test --release --test suite preset_docs`). Metres, radians, Y up, plant space.\n\
         Every field may be left out (it takes its default); unknown fields are errors. `stage` says what a change \
         to a section makes stale: Growth regrows the plant, Mesh only re-meshes it, Label neither.\n",
    );
    for s in schema().all_sections() {
        let top = s.name == schema().name;
        md.push_str(&format!("\n## {}\n\n{}\n\n", s.name, s.doc()));
        if top {
            md.push_str("| field | type | stage | meaning, unit, range, default |\n|---|---|---|---|\n");
        } else {
            md.push_str("| field | type | meaning, unit, range, default |\n|---|---|---|\n");
        }
        for f in s.fields {
            let help = f.help().replace('|', "\\|");
            let ty = f.kind.type_name().replace('|', "\\|");
            if top {
                md.push_str(&format!("| `{}` | `{ty}` | {:?} | {help} |\n", f.name, f.stage));
            } else {
                md.push_str(&format!("| `{}` | `{ty}` | {help} |\n", f.name));
            }
        }
    }
    for c in schema().all_choices() {
        md.push_str(&format!(
            "\n## {}\n\n{}\n\n| variant | meaning |\n|---|---|\n",
            c.name,
            c.doc()
        ));
        for (variant, doc) in c.variants() {
            md.push_str(&format!("| `{variant}` | {} |\n", doc.replace('|', "\\|")));
        }
    }
    md.push_str(
        "\n## volume\n\n`volume: Some((shapes: [...], strokes: [...], obstacles: [...]))`, in plant space (m), Y up, \
         see `src/model/environment/volume.rs`. Shapes: `Sphere(centre_m, radius_m)`, `Ellipsoid(centre_m, radii_m)`, \
         `Box(centre_m, half_extents_m)`, `Cylinder(base_centre_m, radius_m, height_m)`, \
         `Cone(base_centre_m, radius_m, height_m)` (vertical, apex up); fields are named, e.g. \
         `Sphere(centre_m: (0.0, 2.0, 0.0), radius_m: 1.5)`, all required, sizes greater than 0 and at most 1e5 m, \
         centres finite with |x| ≤ 1e5 m. Strokes are brush stamps \
         `(centre_m: (x, y, z), radius_m: r, mode: Add)` (or `mode: Erase`, all three fields required) applied in \
         order over the union of the shapes; obstacles are subtracted last. `shapes`, `strokes` and `obstacles` \
         may each be left out (empty). Unknown fields are errors here too. Shadow propagation grows only buds \
         inside the volume (so it must contain the trunk base); space colonisation places its markers in it.\n",
    );
    md
}

#[test]
fn docs_presets_md_is_current() {
    let md = render();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/presets.md");
    if std::env::var_os("SYLVA_BLESS").is_some() {
        std::fs::write(&path, &md).unwrap();
    }
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        on_disk == md,
        "docs/presets.md is stale: run SYLVA_BLESS=1 cargo test --release --test suite preset_docs"
    );
}
