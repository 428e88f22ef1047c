//! The knobs, each swept from fine to coarse and measured against its finest setting.

use std::time::Instant;

use super::measure::{Form, Scene, camera_for, diff, mesh_bytes};
use super::plot::Series;
use crate::model::growth::grow;
use crate::model::heap;
use crate::model::mesh::distance::surface_distance;
use crate::model::mesh::plant::{PlantMesh, build_plant_mesh};
use crate::model::preset::Preset;
use crate::model::seed::Seed;
use crate::render::RenderSettings;
use crate::render::renderer::DEFAULT_SHADOW_MAP_PX;
use crate::render::target::MSAA_SAMPLES;

/// One setting's row: its name, then cost and error figures in the sweep's column order.
pub struct Row {
    /// The setting ("0.05 m").
    pub setting: String,
    /// Cost figures.
    pub costs: Vec<f64>,
    /// Error figures.
    pub errors: Vec<f64>,
}

/// A measured sweep: a table and the series of its plot.
pub struct Sweep {
    /// Heading.
    pub title: String,
    /// What was swept and what the reference is.
    pub about: String,
    /// Names of the cost columns (the first is the plot's x).
    pub cost_names: Vec<&'static str>,
    /// Names of the error columns (the first is the plot's y).
    pub error_names: Vec<&'static str>,
    /// Rows, finest first.
    pub rows: Vec<Row>,
    /// The plot's lines (one per group of rows).
    pub series: Vec<Series>,
    /// Plot x on a log scale.
    pub log_x: bool,
    /// File stem of the plot.
    pub id: &'static str,
}

/// How much of each sweep to run.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    /// Fewer settings and distances (tests).
    pub quick: bool,
}

fn pick<T: Copy>(plan: Plan, all: &[T], quick: &[usize]) -> Vec<T> {
    if plan.quick {
        quick.iter().map(|&k| all[k]).collect()
    } else {
        all.to_vec()
    }
}

/// `base` once per value, set by `set` and labelled from the result by `label`.
fn vary<T>(
    base: &Preset,
    values: Vec<T>,
    set: impl Fn(&mut Preset, T),
    label: impl Fn(&Preset) -> String,
) -> Vec<(String, Preset)> {
    values
        .into_iter()
        .map(|v| {
            let mut p = base.clone();
            set(&mut p, v);
            (label(&p), p)
        })
        .collect()
}

/// The one plot line of a sweep: its first cost column against its first error column.
fn first_columns(id: &str, rows: &[Row]) -> Vec<Series> {
    vec![Series {
        label: id.into(),
        points: rows.iter().map(|r| (r.costs[0], r.errors[0])).collect(),
    }]
}

/// A growth knob: `variants` are (label, preset), finest first; each is grown (`runs` times, the
/// fastest kept; growth is deterministic), meshed and rendered from the finest one's camera.
fn growth_sweep(
    scene: &Scene,
    runs: u32,
    title: &str,
    about: &str,
    id: &'static str,
    variants: Vec<(String, Preset)>,
) -> Result<Sweep, String> {
    let mut measured = Vec::new();
    for (label, p) in &variants {
        heap::reset_peak();
        let t0 = Instant::now();
        let grown = grow(p, Seed(p.seed)).map_err(|e| format!("{title}, {label}: {e}"))?;
        let mut secs = t0.elapsed().as_secs_f64();
        let peak_mb = heap::peak_since_reset_bytes().map_or(f64::NAN, |b| b as f64 / 1e6);
        for _ in 1..runs {
            let t = Instant::now();
            drop(grow(p, Seed(p.seed)).map_err(|e| format!("{title}, {label}: {e}"))?);
            secs = secs.min(t.elapsed().as_secs_f64());
        }
        let mesh = build_plant_mesh(&grown.skeleton, p, Seed(p.seed), None);
        measured.push((label.clone(), p.clone(), grown, (secs, peak_mb), mesh));
    }
    let (_, ref_preset, _, _, ref_mesh) = &measured[0];
    let ref_draw = scene.upload(ref_mesh, ref_preset, None);
    let camera = camera_for(&ref_draw);
    let full = RenderSettings::default();
    let (background, reference) = scene.baseline(&ref_draw, ref_mesh, ref_preset, &camera, &full)?;
    let ref_form = Form::of(&measured[0].2.skeleton);
    // Growth is chaotic: any change grows another individual, so per-pixel ΔE is large even
    // when the form figures barely move (said in the report).
    let mut rows = Vec::new();
    for (label, p, grown, (secs, peak_mb), mesh) in &measured {
        let draw = scene.upload(mesh, p, Some(&ref_draw));
        let img = scene.shot(&draw, &camera, &full, 1).map_err(|e| e.to_string())?.image;
        let d = diff(&img, &reference, &background);
        let form = Form::of(&grown.skeleton);
        let [height, width, volume, internodes] = form.relative_errors(&ref_form);
        rows.push(Row {
            setting: label.clone(),
            costs: vec![
                *secs,
                *peak_mb,
                grown.report.environment_bytes as f64 / 1e6,
                form.internodes,
            ],
            errors: vec![
                form.worst_relative_error(&ref_form),
                d.mean_delta_e as f64,
                d.silhouette_difference as f64,
                height,
                width,
                volume,
                internodes,
            ],
        });
    }
    Ok(Sweep {
        title: title.into(),
        about: format!(
            "{about} Any change to growth grows another individual (other branches in other places), so per-pixel ΔE stays high even where the form figures barely move. The plot therefore shows the *worst form error* (the largest relative change of height, crown width, crown volume and internode count). *grow s* is the fastest of 3 runs (1 with `--quick`); *peak heap MB* is the most heap memory live at once during the first, above what was live before."
        ),
        cost_names: vec!["grow s", "peak heap MB", "environment MB", "internodes"],
        error_names: vec![
            "worst form error",
            "ΔE mean",
            "silhouette diff",
            "height error",
            "crown width error",
            "crown volume error",
            "internode count error",
        ],
        series: first_columns(id, &rows),
        rows,
        log_x: true,
        id,
    })
}

/// Shadow-grid voxel size, q_max and iteration count on `preset`; marker density and perception
/// radius on `markers` (a space-colonisation preset).
pub fn growth(scene: &Scene, preset: &Preset, markers: &Preset, plan: Plan) -> Result<Vec<Sweep>, String> {
    let mut out = Vec::new();
    let runs = if plan.quick { 1 } else { 3 };
    let v0 = preset.environment.shadow.voxel_size_m;
    let factors = pick(plan, &[0.5f32, 0.75, 1.0, 1.5, 2.0, 3.0], &[0, 2, 5]);
    let variants = vary(
        preset,
        factors,
        |p, f| p.environment.shadow.voxel_size_m = v0 * f,
        |p| format!("{:.3} m", p.environment.shadow.voxel_size_m),
    );
    out.push(growth_sweep(
        scene,
        runs,
        "Shadow grid: voxel size",
        &format!(
            "`environment.shadow.voxel_size_m` from {:.3} m (the reference, half the preset's) up to 3×.",
            v0 * 0.5
        ),
        "voxel_size",
        variants,
    )?);
    let qs = pick(plan, &[8u32, 6, 4, 3, 2], &[0, 2, 4]);
    let variants = vary(
        preset,
        qs,
        |p, q| p.environment.shadow.q_max = q,
        |p| format!("q_max {}", p.environment.shadow.q_max),
    );
    out.push(growth_sweep(
        scene,
        runs,
        "Shadow grid: pyramid depth q_max",
        "`environment.shadow.q_max`; the reference is 8 (the preset's is 6).",
        "q_max",
        variants,
    )?);
    let n = preset.growth.iterations;
    let fractions = pick(plan, &[1.0f32, 0.9, 0.75, 0.5, 0.25], &[0, 2, 4]);
    let variants = vary(
        preset,
        fractions,
        |p, f| p.growth.iterations = ((n as f32 * f).round() as u32).max(1),
        |p| format!("{} iterations", p.growth.iterations),
    );
    out.push(growth_sweep(
        scene,
        runs,
        "Iteration count",
        "`growth.iterations` as a fraction of the preset's; the reference is the preset's count. A younger tree is a different tree: this is what stopping early costs in form.",
        "iterations",
        variants,
    )?);
    let d0 = markers.environment.markers.density_per_m3;
    let densities = pick(plan, &[2.0f64, 1.0, 0.5, 0.25, 0.125], &[0, 2, 4]);
    let variants = vary(
        markers,
        densities,
        |p, f| p.environment.markers.density_per_m3 = d0 * f,
        |p| format!("{:.0} /m³", p.environment.markers.density_per_m3),
    );
    out.push(growth_sweep(
        scene,
        runs,
        "Space colonisation: marker density",
        &format!(
            "`environment.markers.density_per_m3` on `{}`; the reference is twice the preset's ({:.0} /m³).",
            markers.name,
            2.0 * d0
        ),
        "marker_density",
        variants,
    )?);
    let r0 = markers.environment.markers.perception_radius_internodes;
    let radii = pick(plan, &[2.0f32, 1.5, 1.0, 0.75], &[0, 2, 3]);
    let occupancy = markers.environment.markers.occupancy_radius_internodes;
    let radii = radii.into_iter().filter(|&f| r0 * f > occupancy).collect();
    let variants = vary(
        markers,
        radii,
        |p, f| p.environment.markers.perception_radius_internodes = r0 * f,
        |p| format!("r {:.2} internodes", p.environment.markers.perception_radius_internodes),
    );
    out.push(growth_sweep(
        scene,
        runs,
        "Space colonisation: perception radius",
        &format!("`environment.markers.perception_radius_internodes` on `{}`; the reference is twice the preset's (a bud that sees farther finds more markers; the preset's choice is a trade of form against search cost).", markers.name),
        "perception_radius",
        variants,
    )?);
    Ok(out)
}

/// A geometry knob: title, description, plot id and its (label, preset) variants, finest first.
type Knob = (&'static str, &'static str, &'static str, Vec<(String, Preset)>);

/// Chord tolerance, sides per ring, samples per internode and twig cut-off on one grown
/// `preset`, bark only (leaves hide what geometry changes). Errors are image differences and the
/// sampled Hausdorff and mean distance of the bark surface from the finest one's.
pub fn geometry(scene: &Scene, preset: &Preset, plan: Plan) -> Result<Vec<Sweep>, String> {
    let mut bare = preset.clone();
    bare.leaves.enabled = false;
    bare.lod.levels = 1;
    let grown = grow(&bare, Seed(bare.seed)).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    let knobs: Vec<Knob> = vec![
        (
            "Tubes: chord tolerance",
            "`geometry.chord_tolerance_m` (sets sides per ring and ring spacing); the reference is 0.25 mm. Bark only, full detail, camera framing the tree.",
            "tolerance",
            vary(
                &bare,
                pick(
                    plan,
                    &[0.00025f32, 0.0005, 0.001, 0.002, 0.004, 0.008, 0.016, 0.032],
                    &[0, 3, 7],
                ),
                |p, t| p.geometry.chord_tolerance_m = t,
                |p| format!("{:.2} mm", p.geometry.chord_tolerance_m * 1e3),
            ),
        ),
        (
            "Tubes: sides per ring",
            "`geometry.max_sides` (the most sides a ring of the thickest trunk gets; thinner axes take fewer, down to `geometry.min_sides`, as the chord tolerance asks); the reference is 64. Bark only, full detail.",
            "sides",
            vary(
                &bare,
                pick(plan, &[64u32, 32, 16, 12, 8, 6, 4], &[0, 2, 6]),
                |p, n| {
                    p.geometry.max_sides = n;
                    p.geometry.min_sides = p.geometry.min_sides.min(n);
                },
                |p| format!("{} sides", p.geometry.max_sides),
            ),
        ),
        (
            "Tubes: curve samples per internode",
            "`geometry.samples_per_internode` (where rings may go along the smoothed axis); the reference is 16.",
            "samples",
            vary(
                &bare,
                pick(plan, &[16u32, 8, 4, 2, 1], &[0, 2, 4]),
                |p, n| p.geometry.samples_per_internode = n,
                |p| format!("{} samples", p.geometry.samples_per_internode),
            ),
        ),
        (
            "Twig cut-off radius",
            "`geometry.min_radius_m`: axes thinner than this are left out; the reference keeps all.",
            "twig_cut",
            vary(
                &bare,
                pick(plan, &[0.0f32, 0.002, 0.004, 0.006, 0.01, 0.02, 0.04], &[0, 3, 6]),
                |p, r| p.geometry.min_radius_m = r,
                |p| format!("{:.1} mm", p.geometry.min_radius_m * 1e3),
            ),
        ),
    ];
    for (title, about, id, variants) in knobs {
        let mut meshes = Vec::new();
        for (label, p) in &variants {
            let t0 = Instant::now();
            let mesh = build_plant_mesh(&grown.skeleton, p, Seed(p.seed), None);
            meshes.push((label.clone(), p.clone(), mesh, t0.elapsed().as_secs_f64()));
        }
        let (_, p0, m0, _) = &meshes[0];
        let ref_draw = scene.upload(m0, p0, None);
        let camera = camera_for(&ref_draw);
        let full = RenderSettings::default();
        let (background, reference) = scene.baseline(&ref_draw, m0, p0, &camera, &full)?;
        let mut rows = Vec::new();
        for (label, p, mesh, secs) in &meshes {
            let draw = scene.upload(mesh, p, Some(&ref_draw));
            let img = scene.shot(&draw, &camera, &full, 1).map_err(|e| e.to_string())?.image;
            let d = diff(&img, &reference, &background);
            let bark = &mesh.lods[0].bark;
            let g = surface_distance(bark, &m0.lods[0].bark);
            rows.push(Row {
                setting: label.clone(),
                costs: vec![bark.triangle_count() as f64, mesh_bytes(bark) as f64 / 1e6, *secs],
                errors: vec![
                    d.mean_delta_e as f64,
                    d.silhouette_difference as f64,
                    d.p95_delta_e as f64,
                    g.hausdorff_m as f64 * 1e3,
                    g.mean_m as f64 * 1e3,
                ],
            });
        }
        out.push(Sweep {
            title: title.into(),
            about: about.into(),
            cost_names: vec!["triangles", "MB", "mesh s"],
            error_names: vec![
                "ΔE mean",
                "silhouette diff",
                "ΔE p95",
                "Hausdorff mm",
                "mean distance mm",
            ],
            series: first_columns(id, &rows),
            rows,
            log_x: true,
            id,
        });
    }
    Ok(out)
}

/// Stochastic pruning: the kept fraction λ at several distances, with and without area
/// compensation and with contrast correction, against every leaf drawn at that distance.
pub fn leaves(scene: &Scene, preset: &Preset, plan: Plan) -> Result<Vec<Sweep>, String> {
    let grown = grow(preset, Seed(preset.seed)).map_err(|e| e.to_string())?;
    let mesh = build_plant_mesh(&grown.skeleton, preset, Seed(preset.seed), None);
    let draw = scene.upload(&mesh, preset, None);
    let framing = camera_for(&draw);
    let distances = pick(plan, &[1.0f32, 2.5, 6.0, 15.0], &[0, 3]);
    let lambdas = pick(plan, &[1.0f32, 0.5, 0.25, 0.12, 0.06, 0.03], &[0, 2, 5]);
    let mut out = Vec::new();
    // Per distance, the camera and what every variant is measured against: every leaf drawn (at
    // λ = 1 neither compensation nor contrast correction changes anything).
    let mut baselines = Vec::new();
    for &f in &distances {
        let camera = crate::render::OrbitCamera {
            distance_m: framing.distance_m * f,
            ..framing
        };
        let every_leaf = RenderSettings {
            lod_distance_m: Some(camera.distance_m),
            kept_fraction_override: Some(1.0),
            ..RenderSettings::default()
        };
        let (background, reference) = scene.baseline(&draw, &mesh, preset, &camera, &every_leaf)?;
        baselines.push((camera, background, reference));
    }
    for (compensate, contrast) in [(true, false), (false, false), (true, true)] {
        let mut rows = Vec::new();
        let mut series = Vec::new();
        for (camera, background, reference) in &baselines {
            let settings = |lambda: Option<f32>| RenderSettings {
                lod_distance_m: Some(camera.distance_m),
                kept_fraction_override: lambda,
                leaf_area_compensation: compensate,
                leaf_contrast_correction: contrast,
                ..RenderSettings::default()
            };
            let mut points = Vec::new();
            for lambda in lambdas.iter().copied().map(Some).chain([None]) {
                let s = scene
                    .shot(&draw, camera, &settings(lambda), 3)
                    .map_err(|e| e.to_string())?;
                let d = diff(&s.image, reference, background);
                let label = match lambda {
                    Some(l) => format!("{:.0} m, λ {l}", camera.distance_m),
                    None => format!(
                        "{:.0} m, automatic λ {:.3}",
                        camera.distance_m, s.frame.lod.kept_fraction
                    ),
                };
                if lambda.is_some() {
                    points.push((s.frame.leaves_drawn as f64, d.block_delta_e as f64));
                }
                rows.push(Row {
                    setting: label,
                    costs: vec![s.frame.leaves_drawn as f64, s.ms],
                    errors: vec![
                        d.block_delta_e as f64,
                        d.mean_delta_e as f64,
                        (d.coverage - d.coverage_reference) as f64 / (d.coverage_reference as f64).max(1e-9),
                        d.silhouette_difference as f64,
                    ],
                });
            }
            series.push(Series {
                label: format!("{:.0} m", camera.distance_m),
                points,
            });
        }
        let (title, about, id) = if contrast {
            (
                "Stochastic pruning with area compensation and contrast correction",
                "The same with area compensation, and each survivor's shading pulled toward the plant's mean leaf shading by α = √λ (Cook et al. 2007; `RenderSettings::leaf_contrast_correction`). The mean replaces only the orientation terms (sun cosine on the seen side and through it, the sky's share of the ambient) by their area-weighted means over every leaf; texture and shadow stay each leaf's.",
                "lambda_contrast",
            )
        } else if compensate {
            (
                "Stochastic pruning with area compensation",
                "Leaves kept λ at four camera distances (the tree about 90%, 36%, 15% and 6% of the image height), survivors grown so the leaf area stays (Cook et al. 2007); the reference at each distance draws every leaf. *ΔE 4×4 blocks* is the appearance measure (single leaves moving below what the eye resolves do not count); per-pixel ΔE counts every leaf that moved. The last row of each distance is the λ the renderer picks by itself for that size.",
                "lambda_compensated",
            )
        } else {
            (
                "Stochastic pruning without area compensation",
                "The same, survivors left at their own size: the crown thins and lightens.",
                "lambda_uncompensated",
            )
        };
        out.push(Sweep {
            title: title.into(),
            about: about.into(),
            cost_names: vec!["leaves drawn", "render ms"],
            error_names: vec!["ΔE 4×4 blocks", "ΔE per pixel", "coverage change", "silhouette diff"],
            rows,
            series,
            log_x: true,
            id,
        });
    }
    Ok(out)
}

/// One rendering knob: each of `scenes` (label, scene) renders the same full-detail plant; the
/// first is the reference.
fn render_sweep(
    scenes: Vec<(String, Scene)>,
    mesh: &PlantMesh,
    preset: &Preset,
) -> Result<Vec<(String, f64, crate::model::image_diff::ImageDiff)>, String> {
    let mut shots = Vec::new();
    let mut background = None;
    for (label, scene) in &scenes {
        let draw = scene.upload(mesh, preset, None);
        let camera = camera_for(&draw);
        if background.is_none() {
            background = Some(
                scene
                    .background(&draw, mesh, preset, &camera)
                    .map_err(|e| e.to_string())?,
            );
        }
        let s = scene
            .shot(&draw, &camera, &RenderSettings::default(), 3)
            .map_err(|e| e.to_string())?;
        shots.push((label.clone(), s));
    }
    let background = background.ok_or("no settings to sweep")?;
    let reference = shots[0].1.image.clone();
    Ok(shots
        .into_iter()
        .map(|(label, s)| {
            let d = diff(&s.image, &reference, &background);
            (label, s.ms, d)
        })
        .collect())
}

/// Shadow-map resolution and MSAA samples against the highest setting of each.
pub fn rendering(size_px: u32, preset: &Preset, plan: Plan) -> Result<Vec<Sweep>, String> {
    let grown = grow(preset, Seed(preset.seed)).map_err(|e| e.to_string())?;
    let mesh = build_plant_mesh(&grown.skeleton, preset, Seed(preset.seed), None);
    let scene = |shadow: u32, samples: u32| Scene::with_samples(size_px, shadow, samples).map_err(|e| e.to_string());
    let mut shadow_scenes = Vec::new();
    for px in pick(plan, &[4096u32, 2048, 1024, 512, 256], &[0, 2, 4]) {
        shadow_scenes.push((format!("{px}² shadow map"), scene(px, MSAA_SAMPLES)?));
    }
    let mut msaa_scenes = Vec::new();
    for n in crate::render::offscreen::SUPPORTED_SAMPLES.iter().rev() {
        msaa_scenes.push((format!("{n}× MSAA"), scene(DEFAULT_SHADOW_MAP_PX, *n)?));
    }
    let knobs = [
        (
            "Shadow map size",
            "The sun's shadow map (`PlantRenderer::new`'s `shadow_map_px`); the reference is 4096². Full detail, one frame including read-back, fastest of 3.",
            "shadow_map",
            shadow_scenes,
        ),
        (
            "MSAA samples",
            "Samples per pixel of the main pass (`PlantRenderer::with_samples`; the renderer's default is 4, with alpha to coverage on the leaf cut-outs; one sample alpha-tests them). The reference is 4× — every WebGPU device supports 1 and 4. Full detail, one frame including read-back, fastest of 3.",
            "msaa",
            msaa_scenes,
        ),
    ];
    let mut out = Vec::new();
    for (title, about, id, scenes) in knobs {
        let rows: Vec<Row> = render_sweep(scenes, &mesh, preset)?
            .into_iter()
            .map(|(setting, ms, d)| Row {
                setting,
                costs: vec![ms],
                errors: vec![d.mean_delta_e as f64, d.p95_delta_e as f64, d.block_delta_e as f64],
            })
            .collect();
        out.push(Sweep {
            title: title.into(),
            about: about.into(),
            cost_names: vec!["render ms"],
            error_names: vec!["ΔE mean", "ΔE p95", "ΔE 4×4 blocks"],
            series: first_columns(id, &rows),
            rows,
            log_x: false,
            id,
        });
    }
    Ok(out)
}

/// Model only what a scene requires: the settings [`crate::render::budget::fit`] chooses within
/// a ΔE budget for each preset at three on-screen sizes, what it measured and what it saved.
pub fn scene_fits(scene: &Scene, presets: &[Preset], max_delta_e: f32, plan: Plan) -> Result<Vec<Sweep>, String> {
    let sizes = pick(plan, &[600.0f32, 150.0, 30.0], &[0, 2]);
    let fov = 45f32.to_radians();
    let screen_px = 720.0;
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for preset in presets {
        let t0 = Instant::now();
        let grown = grow(preset, Seed(preset.seed)).map_err(|e| e.to_string())?;
        let grow_secs = t0.elapsed().as_secs_f64();
        let extent_m = grown.skeleton.stats().extent_m();
        let mut points = Vec::new();
        for &px in &sizes {
            let view = crate::model::lod::ViewSpec {
                distance_m: extent_m / (2.0 * (0.5 * fov).tan()) * screen_px / px,
                screen_height_px: screen_px,
                fov_y_rad: fov,
            };
            let f = crate::render::budget::fit_grown(
                &scene.offscreen,
                preset,
                grown.clone(),
                grow_secs,
                crate::render::budget::SceneBudget { view, max_delta_e },
            )?;
            let p = &f.preset;
            rows.push(Row {
                setting: format!(
                    "{}, {px:.0} px ({:.0} m): {}",
                    preset.name,
                    view.distance_m,
                    match f.view {
                        None => "full detail".to_string(),
                        Some(_) => format!(
                            "full detail at {}×, λ {:.2}, twig cut {} px, tolerance {} px, voxel ×{}",
                            f.full_detail_multiple,
                            f.kept_fraction,
                            p.lod.twig_cut_px,
                            p.lod.tolerance_px,
                            f.voxel_factor
                        ),
                    }
                ),
                costs: vec![
                    f.triangles as f64,
                    f.triangles_full as f64,
                    100.0 * (1.0 - f.triangles as f64 / f.triangles_full.max(1) as f64),
                    f.grow_secs.0,
                ],
                errors: vec![f.delta_e as f64, max_delta_e as f64],
            });
            points.push((f.triangles as f64, f.delta_e as f64));
        }
        series.push(Series {
            label: preset.name.clone(),
            points,
        });
    }
    Ok(vec![Sweep {
        title: "Model only what a scene requires".into(),
        about: format!(
            "For a view (the plant 600, 150 or 30 px tall on a 720 px screen, 45° field of view) and an error budget of ΔE {max_delta_e} (4×4-pixel blocks against every leaf and twig), `render::budget::fit` meshes the plant for the view and renders that level exactly as the export writes it. Starting from full detail it takes, round after round, the next coarser value of whichever knob saves the most triangles within budget: leaf pruning (`lod.full_detail_height_px` as a multiple of the plant's height at the view, so λ with the preset's h), twig cut-off and tube tolerance (pixels of the view); then the shadow-grid voxel size. `sylva grow --out … --view-distance D --screen-height-px H --error-budget E`, `sylva render --error-budget E` and the editor's export use it. *saved %* is triangles drawn at the view against full detail."
        ),
        cost_names: vec!["triangles", "full detail", "saved %", "grow s"],
        error_names: vec!["ΔE measured", "budget"],
        rows,
        series,
        log_x: true,
        id: "scene_fit",
    }])
}
