// Shared by every Sylva pass: the frame uniform, the Preetham sky (a port of src/model/sky.rs,
// tested against it), the ground's shading, exposure and tone mapping. The renderer prepends this
// file to sky.wgsl and plant.wgsl (WGSL has no include).

// Must match `FrameUniform` in src/render/frame.rs field for field.
struct Frame {
    clip_from_world: mat4x4<f32>,
    world_from_clip: mat4x4<f32>,
    light_clip_from_world: mat4x4<f32>,
    // xyz: camera position (m); w: exposure (display units per cd/m²).
    camera_pos_m: vec4<f32>,
    // xyz: unit direction toward the sun; w: shadow-map texel size (m).
    sun_dir: vec4<f32>,
    // rgb: sun illuminance at normal incidence (lux, linear sRGB); w: 1 = alpha-test leaves
    // (one sample per pixel, no alpha to coverage).
    sun_lux: vec4<f32>,
    // rgb: sky illuminance on a horizontal surface (lux, linear sRGB); w: 1 = encode sRGB here.
    sky_lux: vec4<f32>,
    // rgb: ground albedo; w: half the ground square's side (m).
    ground: vec4<f32>,
    // rgb: leaf base colour factor; w: alpha cutoff.
    leaf_colour: vec4<f32>,
    // rgb: diffuse transmission colour; w: diffuse transmission factor.
    leaf_transmission: vec4<f32>,
    // rgb: bark base colour factor; w: shadow normal offset (texels).
    bark_colour: vec4<f32>,
    // x: kept leaf fraction λ; y: transition half-width t; z: leaf count N; w: area factor k.
    pruning: vec4<f32>,
    // x: turbidity; y: twilight factor (model::sky::twilight_factor, from the CPU: f32 pow and
    // acos on software drivers miss the f64 value by more than 1e-3); z: sun disc on (1/0);
    // w: ground grid spacing (m; 0 = no grid).
    sky: vec4<f32>,
    // Leaf contrast correction (Cook et al. 2007): x: factor α on a leaf's departure from the
    // mean leaf shading (1 = off); y: mean max(n·l, 0) of the seen sides; z: mean max(−n·l, 0);
    // w: mean ambient `up` weight of the seen sides.
    leaf_contrast: vec4<f32>,
    // x: billboards of the impostor drawn (0: none); yzw unused.
    impostor: vec4<f32>,
    // x: wind strength (0 = still); y: time (s); z: gust frequency (Hz); w unused.
    wind: vec4<f32>,
    // xyz: unit horizontal direction the wind blows toward; w unused.
    wind_direction: vec4<f32>,
    // xyz: the drawn plant's trunk base (m), which the main bend turns about; w unused.
    wind_origin: vec4<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;

const PI: f32 = 3.14159265358979;
const MIN_COS_VIEW: f32 = 1e-3;

// Perez coefficients, one vector per letter, components (Y, x, y).
struct Perez {
    a: vec3<f32>,
    b: vec3<f32>,
    c: vec3<f32>,
    d: vec3<f32>,
    e: vec3<f32>,
}

fn perez_coefficients(t: f32) -> Perez {
    return Perez(
        vec3<f32>(0.1787, -0.0193, -0.0167) * t + vec3<f32>(-1.4630, -0.2592, -0.2608),
        vec3<f32>(-0.3554, -0.0665, -0.0950) * t + vec3<f32>(0.4275, 0.0008, 0.0092),
        vec3<f32>(-0.0227, -0.0004, -0.0079) * t + vec3<f32>(5.3251, 0.2125, 0.2102),
        vec3<f32>(0.1206, -0.0641, -0.0441) * t + vec3<f32>(-2.5771, -0.8989, -1.6537),
        vec3<f32>(-0.0670, -0.0033, -0.0109) * t + vec3<f32>(0.3703, 0.0452, 0.0529),
    );
}

fn perez(k: Perez, cos_theta: f32, gamma: f32) -> vec3<f32> {
    let cos_gamma = cos(gamma);
    return (1.0 + k.a * exp(k.b / max(cos_theta, MIN_COS_VIEW)))
        * (1.0 + k.c * exp(k.d * gamma) + k.e * cos_gamma * cos_gamma);
}

// Zenith (Y kcd/m², x, y) for turbidity t and sun zenith angle s (already clamped to π/2).
fn zenith_yxy(t: f32, s: f32) -> vec3<f32> {
    let chi = (4.0 / 9.0 - t / 120.0) * (PI - 2.0 * s);
    let luminance = (4.0453 * t - 4.9710) * tan(chi) - 0.2155 * t + 2.4192;
    let s_powers = vec4<f32>(s * s * s, s * s, s, 1.0);
    let t_powers = vec3<f32>(t * t, t, 1.0);
    let x = dot(t_powers, vec3<f32>(
        dot(vec4<f32>(0.00166, -0.00375, 0.00209, 0.0), s_powers),
        dot(vec4<f32>(-0.02903, 0.06377, -0.03202, 0.00394), s_powers),
        dot(vec4<f32>(0.11693, -0.21196, 0.06052, 0.25886), s_powers),
    ));
    let y = dot(t_powers, vec3<f32>(
        dot(vec4<f32>(0.00275, -0.00610, 0.00317, 0.0), s_powers),
        dot(vec4<f32>(-0.04214, 0.08970, -0.04153, 0.00516), s_powers),
        dot(vec4<f32>(0.15346, -0.26756, 0.06670, 0.26688), s_powers),
    ));
    return vec3<f32>(luminance, x, y);
}

// A horizontal unit vector along v's azimuth (north, −Z, when v is vertical).
fn horizontal(v: vec3<f32>) -> vec3<f32> {
    let h = vec2<f32>(v.x, v.z);
    let len = length(h);
    if (len < 1e-12) {
        return vec3<f32>(0.0, 0.0, -1.0);
    }
    return vec3<f32>(h.x / len, 0.0, h.y / len);
}

// Sky (Y kcd/m², x, y) looking along the unit vector `view` with the sun along the unit `sun`,
// turbidity `t`, luminance scaled by `twilight` (1 with the sun up).
fn preetham_yxy(view_in: vec3<f32>, sun: vec3<f32>, t: f32, twilight: f32) -> vec3<f32> {
    var view = view_in;
    if (view.y < MIN_COS_VIEW) {
        view = horizontal(view);
    }
    var model_sun = sun;
    if (sun.y < 0.0) {
        model_sun = horizontal(sun);
    }
    let sun_zenith = acos(clamp(model_sun.y, -1.0, 1.0));
    let k = perez_coefficients(t);
    let gamma = acos(clamp(dot(view, model_sun), -1.0, 1.0));
    let ratio = perez(k, max(view.y, MIN_COS_VIEW), gamma) / perez(k, 1.0, sun_zenith);
    let z = zenith_yxy(t, sun_zenith);
    return vec3<f32>(max(z.x * ratio.x * twilight, 0.0), z.y * ratio.y, z.z * ratio.z);
}

// xyY (Y in any unit) to linear sRGB (D65) in the same unit, clipped at 0.
fn yxy_to_linear_srgb(c: vec3<f32>) -> vec3<f32> {
    let big_y = c.x;
    if (c.z <= 0.0 || big_y <= 0.0) {
        return vec3<f32>(0.0);
    }
    let big_x = c.y * big_y / c.z;
    let big_z = (1.0 - c.y - c.z) * big_y / c.z;
    let rgb = vec3<f32>(
        3.2406 * big_x - 1.5372 * big_y - 0.4986 * big_z,
        -0.9689 * big_x + 1.8758 * big_y + 0.0415 * big_z,
        0.0557 * big_x - 0.2040 * big_y + 1.0570 * big_z,
    );
    return max(rgb, vec3<f32>(0.0));
}

// Sky radiance (cd/m², linear sRGB) along a unit view direction.
fn sky_radiance(view: vec3<f32>) -> vec3<f32> {
    return 1000.0 * yxy_to_linear_srgb(preetham_yxy(view, frame.sun_dir.xyz, frame.sky.x, frame.sky.y));
}

// Light arriving on a surface with unit normal n from the sky dome and the ground below it
// (lux): the horizontal sky illuminance spread by a hemisphere cosine law, plus the ground's
// reflection from below.
fn ambient_lux(n: vec3<f32>) -> vec3<f32> {
    return ambient_lux_up(0.5 + 0.5 * n.y);
}

// The same for a surface whose sky weight is `up` (1 facing up, 0 facing down).
fn ambient_lux_up(up: f32) -> vec3<f32> {
    let ground_lux = frame.ground.rgb * (frame.sun_lux.rgb * max(frame.sun_dir.y, 0.0) + frame.sky_lux.rgb);
    return frame.sky_lux.rgb * up + ground_lux * (1.0 - up);
}

// Radiance (cd/m²) of the Lambertian ground with `sun_visibility` of the sun reaching it.
fn ground_radiance(sun_visibility: f32) -> vec3<f32> {
    let lux = frame.sun_lux.rgb * max(frame.sun_dir.y, 0.0) * sun_visibility + frame.sky_lux.rgb;
    return frame.ground.rgb / PI * lux;
}

// ACES filmic curve (Narkowicz 2015 fit): maps exposed radiance to display [0, 1].
fn aces(x: vec3<f32>) -> vec3<f32> {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn srgb_encode(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

// Radiance (cd/m²) to the colour written to the target: exposure, tone map, and sRGB encoding
// when the target does not encode itself.
fn display(radiance: vec3<f32>, alpha: f32) -> vec4<f32> {
    var c = aces(radiance * frame.camera_pos_m.w);
    if (frame.sky_lux.w > 0.5) {
        c = srgb_encode(c);
    }
    return vec4<f32>(c, alpha);
}
