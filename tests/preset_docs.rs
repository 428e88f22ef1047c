//! docs/presets.md is generated from the doc comments in src/model/preset/options.rs, as read by
//! `sylva::model::preset::schema`, and every numeric option states its range and default.
//! Regenerate with `SYLVA_BLESS=1 cargo test --release --test preset_docs`.

use sylva::model::preset::schema::{self, StructInfo};

fn render(structs: &[StructInfo]) -> String {
    let mut md = String::from(
        "# Preset options\n\nGenerated from the doc comments in `src/model/preset/options.rs` by `tests/preset_docs.rs`\n\
         (`SYLVA_BLESS=1 cargo test --release --test preset_docs`). Metres, radians, Y up, plant space.\n\
         Every field may be left out (it takes its default); unknown fields are errors.\n",
    );
    for StructInfo { name, doc, fields } in structs {
        md.push_str(&format!(
            "\n## {name}\n\n{doc}\n\n| field | type | meaning, unit, range, default |\n|---|---|---|\n"
        ));
        for f in fields {
            md.push_str(&format!(
                "| `{}` | `{}` | {} |\n",
                f.name,
                f.ty.replace('|', "\\|"),
                f.doc.replace('|', "\\|")
            ));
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
fn every_numeric_option_states_range_and_default() {
    for s in schema::structs() {
        for f in &s.fields {
            let numeric = ["f32", "f64", "u32", "u64"].contains(&f.ty.as_str());
            if numeric {
                assert!(
                    f.range.is_some(),
                    "{}.{}: doc gives no range (`Range lo–hi`): {}",
                    s.name,
                    f.name,
                    f.doc
                );
            }
            if numeric || f.ty == "bool" || f.ty == "String" {
                assert!(
                    f.doc.to_lowercase().contains("default"),
                    "{}.{}: doc gives no default: {}",
                    s.name,
                    f.name,
                    f.doc
                );
            }
        }
    }
}

#[test]
fn docs_presets_md_is_current() {
    let md = render(schema::structs());
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/presets.md");
    if std::env::var_os("SYLVA_BLESS").is_some() {
        std::fs::write(&path, &md).unwrap();
    }
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        on_disk == md,
        "docs/presets.md is stale: run SYLVA_BLESS=1 cargo test --release --test preset_docs"
    );
}
