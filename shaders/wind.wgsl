// Wind: model::wind::bend::displace line by line (docs/wind.md). Its constants (WIND_*) are
// written in front of this file by render::shaders from the Rust ones, so both run the same
// numbers. `wind` is (strength 0–1, time s, gust frequency Hz, 0); `dir` the unit horizontal
// direction the wind blows toward.

// The export's _WIND_ANCHOR_1, _WIND_ANCHOR_2, _WIND_BRANCH and _WIND_PARAMS.
struct WindIn {
    @location(9) anchor_1: vec4<f32>,
    @location(10) anchor_2: vec4<f32>,
    @location(11) branch: vec4<f32>,
    @location(12) params: vec4<f32>,
}

fn wind_gust(cycles: f32) -> f32 {
    return 0.5 + 0.5 * (0.7 * sin(WIND_TAU * cycles) + 0.3 * sin(WIND_TAU * 2.37 * cycles + 1.0));
}

// The bend on a circular arc (turn_about in model::wind::bend): the push across the radius
// turns the chord by θ and shortens it to r·sin θ / θ.
fn wind_turn_about(p: vec3<f32>, centre: vec3<f32>, push: vec3<f32>) -> vec3<f32> {
    let v = p - centre;
    let r = length(v);
    if (r > 1e-9) {
        let radial = v / r;
        let across = push - radial * dot(push, radial);
        let moved = v + across;
        let theta = atan(length(across) / r);
        var chord = 1.0;
        if (theta > 1e-6) {
            chord = sin(theta) / theta;
        }
        return centre + moved * (r * chord / length(moved));
    }
    return p;
}

fn wind_flutter(p: vec3<f32>, normal: vec3<f32>, reach_m: f32, leaf_phase: f32, wind: vec4<f32>) -> vec3<f32> {
    let s = wind.x;
    if (reach_m <= 0.0 || s <= 0.0) {
        return p;
    }
    let t = wind.y;
    let frequency = WIND_LEAF_FREQUENCY_HZ * (0.75 + 0.5 * leaf_phase);
    let swing = sin(WIND_TAU * (frequency * t + leaf_phase));
    let envelope = 0.3 + 0.7 * wind_gust(wind.z * t + 0.61 * leaf_phase);
    return p + normal * (reach_m * WIND_LEAF_FLUTTER_RAD * s * envelope * swing);
}

fn wind_bend_about_anchor(
    p: vec3<f32>,
    reach: vec3<f32>,
    anchor: vec3<f32>,
    length_m: f32,
    stiffness: f32,
    phase: f32,
    wind: vec4<f32>,
    dir: vec3<f32>,
) -> vec3<f32> {
    let s = wind.x;
    if (length_m <= 0.0 || s <= 0.0) {
        return p;
    }
    let t = wind.y;
    let across = vec3<f32>(-dir.z, 0.0, dir.x);
    let x = min(length(reach - anchor) / length_m, 1.0);
    let amount = s * WIND_BRANCH_BEND * (1.0 - clamp(stiffness, 0.0, 1.0)) * length_m * x * x;
    let push = 0.4 + 0.6 * wind_gust(wind.z * t + 0.37 * phase);
    let frequency = WIND_BRANCH_FREQUENCY_HZ * (0.75 + 0.5 * phase);
    let sway = WIND_BRANCH_SWAY * sin(WIND_TAU * (frequency * t + phase));
    let offset = dir * push + (across * 0.6 + vec3<f32>(0.0, 1.0, 0.0) * 0.8) * sway;
    return wind_turn_about(p, anchor, offset * amount);
}

fn wind_main_bend(p: vec3<f32>, reach_height_m: f32, plant_height_m: f32, wind: vec4<f32>, dir: vec3<f32>) -> vec3<f32> {
    let s = wind.x;
    if (plant_height_m <= 0.0 || s <= 0.0) {
        return p;
    }
    let h = clamp(reach_height_m / plant_height_m, 0.0, 1.0);
    let amount = s * WIND_TRUNK_BEND * plant_height_m * h * h * (0.4 + 0.6 * wind_gust(wind.z * wind.y));
    if (amount <= 0.0) {
        return p;
    }
    return wind_turn_about(p, vec3<f32>(0.0), dir * amount);
}

// Flutter, then the level-2 bend, the level-1 bend and the main bend: each vertex carries its
// ancestors' bends, each taken at the point its branch grows from. No wind returns `p` exactly (the still frame, pixel for pixel).
fn wind_displace(p: vec3<f32>, normal: vec3<f32>, w: WindIn, wind: vec4<f32>, dir: vec3<f32>) -> vec3<f32> {
    if (!(wind.x > 0.0)) {
        return p;
    }
    var q = wind_flutter(p, normal, w.params.y, w.params.z, wind);
    q = wind_bend_about_anchor(q, q, w.anchor_2.xyz, w.anchor_2.w, w.branch.z, w.branch.w, wind, dir);
    let reach_1 = select(q, w.anchor_2.xyz, w.anchor_2.w > 0.0);
    q = wind_bend_about_anchor(q, reach_1, w.anchor_1.xyz, w.anchor_1.w, w.branch.x, w.branch.y, wind, dir);
    let reach_height_m = select(q.y, w.anchor_1.y, w.anchor_1.w > 0.0);
    return wind_main_bend(q, reach_height_m, w.params.w, wind, dir);
}
