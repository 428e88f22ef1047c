// Sky pass: one triangle over the whole target; each pixel looks along its view ray. Above the
// horizon the Preetham sky (and the sun's disc), below it the unshadowed ground the ground square
// continues, so the two meet without a seam.

struct SkyOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
}

@vertex
fn vs_sky(@builtin(vertex_index) i: u32) -> SkyOut {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    let ndc = uv * 2.0 - 1.0;
    var out: SkyOut;
    // At the far plane, so anything drawn later in front of it wins.
    out.clip = vec4<f32>(ndc, 1.0, 1.0);
    out.ndc = ndc;
    return out;
}

fn view_ray(ndc: vec2<f32>) -> vec3<f32> {
    let far = frame.world_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    let near = frame.world_from_clip * vec4<f32>(ndc, 0.0, 1.0);
    return normalize(far.xyz / far.w - near.xyz / near.w);
}

// Angular radius of the drawn sun disc (rad): the real 0.27°, so it reads as a sun.
const SUN_RADIUS_RAD: f32 = 0.0047;

@fragment
fn fs_sky(in: SkyOut) -> @location(0) vec4<f32> {
    let view = view_ray(in.ndc);
    if (view.y < 0.0) {
        return display(ground_radiance(1.0), 1.0);
    }
    var radiance = sky_radiance(view);
    let sun = frame.sun_dir.xyz;
    if (frame.sky.z > 0.5 && dot(view, sun) > cos(SUN_RADIUS_RAD)) {
        // The disc's radiance: its illuminance spread over its solid angle.
        radiance += frame.sun_lux.rgb / (PI * SUN_RADIUS_RAD * SUN_RADIUS_RAD);
    }
    return display(radiance, 1.0);
}

// The raw model for tests: (x, y, Y kcd/m², 1) along the pixel's ray, no disc, no ground.
@fragment
fn fs_sky_xyy(in: SkyOut) -> @location(0) vec4<f32> {
    let c = preetham_yxy(view_ray(in.ndc), frame.sun_dir.xyz, frame.sky.x, frame.sky.y);
    return vec4<f32>(c.y, c.z, c.x, 1.0);
}
