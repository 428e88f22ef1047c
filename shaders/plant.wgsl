// Plant passes: bark tubes, leaf cards (instanced, stochastically pruned), the ground square, and
// the depth-only sun shadow passes for bark and leaves. The leaf material is the glTF one the
// export writes: MASK alpha with its cutoff, double-sided, KHR_materials_diffuse_transmission.

@group(1) @binding(0) var bark_albedo: texture_2d<f32>;
@group(1) @binding(1) var bark_normal: texture_2d<f32>;
@group(1) @binding(2) var leaf_albedo: texture_2d<f32>;
@group(1) @binding(3) var bark_sampler: sampler;
@group(1) @binding(4) var leaf_sampler: sampler;

@group(2) @binding(0) var shadow_map: texture_depth_2d;
@group(2) @binding(1) var shadow_sampler: sampler_comparison;

// Fraction of the sun reaching `world` (0–1): 3×3 taps of a bilinear comparison (PCF), after
// moving the point off its surface along the normal on the sun's side (normal offset).
fn sun_visibility(world: vec3<f32>, normal: vec3<f32>) -> f32 {
    let sun = frame.sun_dir.xyz;
    let n = select(-normal, normal, dot(normal, sun) >= 0.0);
    let p = world + n * (frame.sun_dir.w * frame.bark_colour.w);
    let c = frame.light_clip_from_world * vec4<f32>(p, 1.0);
    let ndc = c.xyz / c.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0))) {
        // Outside the map no caster can be in the way.
        return 1.0;
    }
    // Receivers beyond the map's far plane (the ground under a low sun) compare at the far plane.
    let depth = min(ndc.z, 1.0);
    let texel = 1.0 / vec2<f32>(textureDimensions(shadow_map));
    var lit = 0.0;
    for (var y = -1; y <= 1; y++) {
        for (var x = -1; x <= 1; x++) {
            lit += textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(f32(x), f32(y)) * texel, depth);
        }
    }
    return lit / 9.0;
}

// ---- bark ----

struct BarkIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tangent: vec4<f32>,
    @location(3) uv: vec2<f32>,
    // COLOR_0: the tint of thick bark (white elsewhere).
    @location(4) colour: vec4<f32>,
}

struct BarkOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tangent: vec4<f32>,
    @location(3) uv: vec2<f32>,
    @location(4) colour: vec3<f32>,
}

// Where the wind moves this vertex this frame (wind.wgsl; still without wind), bent in the
// plant's own space: a stand's plants are drawn where they stand, and each trunk bends about its
// own base (for one plant the base is the origin and this is the formula as it stands).
fn wind_position(position: vec3<f32>, normal: vec3<f32>, wind: WindIn) -> vec3<f32> {
    if (!(frame.wind.x > 0.0)) {
        return position;
    }
    let o = frame.wind_origin.xyz;
    var w = wind;
    w.anchor_1 = vec4<f32>(wind.anchor_1.xyz - o, wind.anchor_1.w);
    w.anchor_2 = vec4<f32>(wind.anchor_2.xyz - o, wind.anchor_2.w);
    return o + wind_displace(position - o, normal, w, frame.wind, frame.wind_direction.xyz);
}

@vertex
fn vs_bark(in: BarkIn, wind: WindIn) -> BarkOut {
    var out: BarkOut;
    let world = wind_position(in.position, in.normal, wind);
    out.clip = frame.clip_from_world * vec4<f32>(world, 1.0);
    out.world = world;
    out.normal = in.normal;
    out.tangent = in.tangent;
    out.uv = in.uv;
    out.colour = in.colour.rgb;
    return out;
}

@fragment
fn fs_bark(in: BarkOut) -> @location(0) vec4<f32> {
    let albedo = textureSample(bark_albedo, bark_sampler, in.uv).rgb * frame.bark_colour.rgb * in.colour;
    let ts = textureSample(bark_normal, bark_sampler, in.uv).xyz * 2.0 - 1.0;
    let n_geo = normalize(in.normal);
    // glTF: bitangent = cross(normal, tangent.xyz) · w.
    let t = normalize(in.tangent.xyz - n_geo * dot(n_geo, in.tangent.xyz));
    let b = cross(n_geo, t) * in.tangent.w;
    let n = normalize(t * ts.x + b * ts.y + n_geo * ts.z);
    let sun = frame.sun_dir.xyz;
    let direct = frame.sun_lux.rgb * max(dot(n, sun), 0.0) * sun_visibility(in.world, n_geo);
    let radiance = albedo / PI * (direct + ambient_lux(n));
    return display(radiance, 1.0);
}

// The casters move with the wind as the bark does.
@vertex
fn vs_bark_shadow(in: BarkIn, wind: WindIn) -> @builtin(position) vec4<f32> {
    return frame.light_clip_from_world * vec4<f32>(wind_position(in.position, in.normal, wind), 1.0);
}

// ---- leaves ----

// One card per instance, in the shuffled (rank) order; the export's corners and UVs.
struct LeafIn {
    @location(4) centre: vec3<f32>,
    @location(5) half_length: vec3<f32>,
    @location(6) half_width: vec3<f32>,
    @location(7) normal: vec3<f32>,
    // The export's COLOR_0: multiplies the base colour (white without colour variation).
    @location(8) colour: vec4<f32>,
}

struct LeafOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) colour: vec3<f32>,
}

// Side scale of the leaf with this rank under stochastic pruning (Cook et al. 2007): ranks below
// λ − t weigh 1, above λ + t nothing, and in between the area weight falls linearly, so a leaf
// crossing the cut shrinks instead of popping. Every weight is scaled by k = Σa / Σw·a (from the
// CPU, as the export does) so the drawn leaf area equals the whole plant's. t is narrowed near 0
// and 1 to stay inside the order. CPU twin: render::pruning::prune_weight.
fn prune_weight(rank: u32) -> f32 {
    let lambda = frame.pruning.x;
    // The first leaf always stays whole (the export keeps at least one).
    if (lambda >= 1.0 || rank == 0u) {
        return 1.0;
    }
    let u = (f32(rank) + 0.5) / frame.pruning.z;
    let t = max(min(frame.pruning.y, min(lambda, 1.0 - lambda)), 0.0);
    if (t > 0.0) {
        return clamp((lambda + t - u) / (2.0 * t), 0.0, 1.0);
    }
    return select(0.0, 1.0, u < lambda);
}

fn pruned_side_scale(rank: u32) -> f32 {
    return sqrt(prune_weight(rank) * frame.pruning.w);
}

fn leaf_corner(in: LeafIn, wind: WindIn, vertex: u32, rank: u32) -> LeafOut {
    // Corners as leaf_cards writes them; two triangles (0,1,2) (0,2,3).
    var corner_l = array<f32, 4>(-1.0, -1.0, 1.0, 1.0);
    var corner_w = array<f32, 4>(1.0, -1.0, -1.0, 1.0);
    var corner_uv = array<vec2<f32>, 4>(vec2<f32>(0.0, 1.0), vec2<f32>(1.0, 1.0), vec2<f32>(1.0, 0.0), vec2<f32>(0.0, 0.0));
    var order = array<u32, 6>(0u, 1u, 2u, 0u, 2u, 3u);
    let k = order[vertex];
    let s = pruned_side_scale(rank);
    let rest = in.centre + s * (corner_l[k] * in.half_length + corner_w[k] * in.half_width);
    // The instance carries the tip's wind data: petiole corners are attached (no flutter), the
    // tip's reach shrinks with the card.
    var corner_wind = wind;
    corner_wind.params.y = select(0.0, s * wind.params.y, k >= 2u);
    let world = wind_position(rest, in.normal, corner_wind);
    var out: LeafOut;
    out.world = world;
    out.normal = in.normal;
    out.uv = corner_uv[k];
    out.colour = in.colour.rgb;
    return out;
}

@vertex
fn vs_leaf(in: LeafIn, wind: WindIn, @builtin(vertex_index) vertex: u32, @builtin(instance_index) rank: u32) -> LeafOut {
    var out = leaf_corner(in, wind, vertex, rank);
    out.clip = frame.clip_from_world * vec4<f32>(out.world, 1.0);
    return out;
}

struct LeafFragment {
    @location(0) colour: vec4<f32>,
}

// Leaves drawn with several samples: alpha to coverage. No `discard` anywhere in this entry point,
// so a software rasteriser may test depth before shading (with a tested one it shades every
// covered fragment of every card behind the front one).
@fragment
fn fs_leaf(in: LeafOut, @builtin(front_facing) front: bool) -> LeafFragment {
    let texel = textureSample(leaf_albedo, leaf_sampler, in.uv);
    return shade_leaf(in, front, texel, leaf_coverage(texel.a));
}

// Leaves drawn with one sample: no alpha to coverage, tested against the cutoff instead.
@fragment
fn fs_leaf_tested(in: LeafOut, @builtin(front_facing) front: bool) -> LeafFragment {
    let texel = textureSample(leaf_albedo, leaf_sampler, in.uv);
    let coverage = leaf_coverage(texel.a);
    if (coverage < 0.5) {
        discard;
    }
    return shade_leaf(in, front, texel, coverage);
}

// Alpha to coverage with the cutoff kept sharp: the edge lands where alpha crosses the cutoff,
// and is about one pixel wide whatever the mip level.
fn leaf_coverage(alpha: f32) -> f32 {
    let cutoff = frame.leaf_colour.w;
    return clamp((alpha - cutoff) / max(fwidth(alpha), 1e-4) + 0.5, 0.0, 1.0);
}

fn shade_leaf(in: LeafOut, front: bool, texel: vec4<f32>, coverage: f32) -> LeafFragment {
    // Double-sided: the normal on the side the viewer sees.
    let n = select(-1.0, 1.0, front) * normalize(in.normal);
    let sun = frame.sun_dir.xyz;
    let dt = frame.leaf_transmission.w;
    let base = texel.rgb * frame.leaf_colour.rgb * in.colour;
    let transmitted_colour = frame.leaf_transmission.rgb;
    let sun_lux = frame.sun_lux.rgb * sun_visibility(in.world, n);
    // Lambert reflection on the lit side, Lambert transmission from the far side.
    let reflected = (1.0 - dt) * base / PI * (sun_lux * max(dot(n, sun), 0.0) + ambient_lux(n));
    let transmitted = dt * transmitted_colour / PI * (sun_lux * max(dot(-n, sun), 0.0) + ambient_lux(-n));
    var shaded = reflected + transmitted;
    // Contrast correction: fewer, larger leaves put fewer leaves behind a pixel, so the pixel
    // varies more; pull each survivor toward the plant's mean leaf shading (its orientation
    // terms replaced by their means; texture and shadow stay this leaf's).
    let contrast = frame.leaf_contrast;
    if (contrast.x < 1.0) {
        let mean = (1.0 - dt) * base / PI * (sun_lux * contrast.y + ambient_lux_up(contrast.w))
            + dt * transmitted_colour / PI * (sun_lux * contrast.z + ambient_lux_up(1.0 - contrast.w));
        shaded = mean + contrast.x * (shaded - mean);
    }
    var out: LeafFragment;
    // Alpha-tested fragments that pass are opaque.
    out.colour = display(shaded, select(coverage, 1.0, frame.sun_lux.w > 0.5));
    return out;
}

@vertex
fn vs_leaf_shadow(in: LeafIn, wind: WindIn, @builtin(vertex_index) vertex: u32, @builtin(instance_index) rank: u32) -> LeafOut {
    var out = leaf_corner(in, wind, vertex, rank);
    out.clip = frame.light_clip_from_world * vec4<f32>(out.world, 1.0);
    return out;
}

// Alpha-tested caster: the cut-away part of the card casts no shadow.
@fragment
fn fs_leaf_shadow(in: LeafOut) {
    let alpha = textureSampleLevel(leaf_albedo, leaf_sampler, in.uv, 0.0).a;
    if (alpha < frame.leaf_colour.w) {
        discard;
    }
}

// ---- ground ----

struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
}

@vertex
fn vs_ground(@builtin(vertex_index) vertex: u32) -> GroundOut {
    var xz = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(-1.0, 1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(1.0, -1.0),
    );
    let p = xz[vertex] * frame.ground.w;
    var out: GroundOut;
    out.world = vec3<f32>(p.x, 0.0, p.y);
    out.clip = frame.clip_from_world * vec4<f32>(out.world, 1.0);
    return out;
}

@fragment
fn fs_ground(in: GroundOut) -> @location(0) vec4<f32> {
    var radiance = ground_radiance(sun_visibility(in.world, vec3<f32>(0.0, 1.0, 0.0)));
    let spacing = frame.sky.w;
    if spacing > 0.0 {
        // Anti-aliased lines one pixel wide, faded out where cells shrink below a few pixels
        // (no moiré toward the horizon); every fifth line is darker.
        let cell = in.world.xz / spacing;
        let px = max(fwidth(cell), vec2<f32>(1e-6));
        let d = abs(fract(cell - 0.5) - 0.5) / px;
        let major = abs(fract(cell / 5.0 - 0.5) - 0.5) * 5.0 / px;
        let fade = clamp(1.0 - 4.0 * max(px.x, px.y), 0.0, 1.0);
        let line = (1.0 - min(min(d.x, d.y), 1.0)) * fade;
        let major_line = (1.0 - min(min(major.x, major.y), 1.0)) * clamp(1.0 - 0.8 * max(px.x, px.y), 0.0, 1.0);
        radiance = radiance * (1.0 - 0.35 * line) * (1.0 - 0.45 * major_line);
    }
    return display(radiance, 1.0);
}

// ---- impostor ----

// The bake (render::impostor): one orthographic view per billboard into two targets, the albedo
// (the glTF base colour the export would multiply: texture × factor × COLOR_0; sRGB target) and
// the world-space shading normal (0.5 + 0.5·n, linear). The albedo's alpha is 1 where the plant
// is; the normal's alpha is 1 on leaves and 0 on bark, so once filtered it is the leaf share of
// the texel: the weight of the leaves' diffuse transmission there. Unlit.
struct BakeOut {
    @location(0) albedo: vec4<f32>,
    @location(1) normal: vec4<f32>,
}

@fragment
fn fs_bark_bake(in: BarkOut) -> BakeOut {
    let albedo = textureSample(bark_albedo, bark_sampler, in.uv).rgb * frame.bark_colour.rgb * in.colour;
    let ts = textureSample(bark_normal, bark_sampler, in.uv).xyz * 2.0 - 1.0;
    let n_geo = normalize(in.normal);
    let t = normalize(in.tangent.xyz - n_geo * dot(n_geo, in.tangent.xyz));
    let b = cross(n_geo, t) * in.tangent.w;
    let n = normalize(t * ts.x + b * ts.y + n_geo * ts.z);
    var out: BakeOut;
    out.albedo = vec4<f32>(albedo, 1.0);
    out.normal = vec4<f32>(n * 0.5 + 0.5, 0.0);
    return out;
}

@fragment
fn fs_leaf_bake(in: LeafOut, @builtin(front_facing) front: bool) -> BakeOut {
    let texel = textureSample(leaf_albedo, leaf_sampler, in.uv);
    if (texel.a < frame.leaf_colour.w) {
        discard;
    }
    // Double-sided: the side the bake's camera sees.
    let n = select(-1.0, 1.0, front) * normalize(in.normal);
    var out: BakeOut;
    out.albedo = vec4<f32>(texel.rgb * frame.leaf_colour.rgb * in.colour, 1.0);
    out.normal = vec4<f32>(n * 0.5 + 0.5, 1.0);
    return out;
}

// Drawing it: the billboards in the bark's vertex layout, group 1 holding the atlas (albedo in
// bark_albedo, normals in bark_normal, clamped by leaf_sampler). Shaded as the glTF material the
// export writes: double-sided (a back face flips the whole tangent frame), alpha-tested coverage,
// Lambert reflection and the leaves' diffuse transmission weighted by the texel's leaf share
// (the normal texture's alpha, the export's diffuseTransmissionTexture).
fn impostor_shading(in: BarkOut, front: bool) -> vec4<f32> {
    let texel = textureSample(bark_albedo, leaf_sampler, in.uv);
    let normal_texel = textureSample(bark_normal, leaf_sampler, in.uv);
    let ts = normal_texel.xyz * 2.0 - 1.0;
    let side = select(-1.0, 1.0, front);
    let n_geo = side * normalize(in.normal);
    let t = side * normalize(in.tangent.xyz);
    let b = cross(n_geo, t) * in.tangent.w;
    let n = normalize(t * ts.x + b * ts.y + n_geo * ts.z);
    let sun = frame.sun_dir.xyz;
    let dt = frame.leaf_transmission.w * normal_texel.a;
    // No shadow from the billboards on themselves: four planes through the trunk shade each
    // other in halves (a seam down the crown) where the plant's own leaves shade it in depth;
    // unshadowed is nearer the mesh (block ΔE 6.3 against 6.6 at 60 px). They still cast.
    let sun_lux = frame.sun_lux.rgb;
    let reflected = (1.0 - dt) * texel.rgb / PI * (sun_lux * max(dot(n, sun), 0.0) + ambient_lux(n));
    let transmitted = dt * frame.leaf_transmission.rgb / PI * (sun_lux * max(dot(-n, sun), 0.0) + ambient_lux(-n));
    return vec4<f32>(reflected + transmitted, texel.a);
}

// Cross-fading the billboards: seen from a horizontal direction δ away from a billboard's normal
// (folded to 0–90°), billboard k weighs max(0, 1 − δ·n/π) for n billboards π/n apart, so the two
// nearest weigh 1 in all and the ones seen edge-on (squeezed into a coarse mip, a solid smear)
// nothing. Rather than thin both (their coverage would add up), they share the pixels: a pixel
// keeps billboard k where a per-pixel dither value t (interleaved gradient noise) is below its
// weight, mirrored (1 − t) for odd k, so neighbours (opposite parity) take complementary pixels.
fn impostor_kept(in: BarkOut) -> bool {
    let n = frame.impostor.x;
    let to_eye = frame.camera_pos_m.xyz - in.world;
    let h = vec2<f32>(to_eye.x, to_eye.z);
    let normal = normalize(in.normal.xz);
    if (n < 1.0 || dot(h, h) < 1e-12) {
        return true;
    }
    let c = clamp(abs(dot(normalize(h), normal)), 0.0, 1.0);
    let weight = max(0.0, 1.0 - acos(c) * n / PI);
    // n = (−sin θ, 0, cos θ) for yaw θ = k·π/n.
    let k = u32(round(atan2(-normal.x, normal.y) * n / PI + 2.0 * n)) % u32(n);
    let p = floor(in.clip.xy);
    let t = fract(52.9829189 * fract(0.06711056 * p.x + 0.00583715 * p.y));
    let mirrored = select(t, 1.0 - t, k % 2u == 1u);
    return mirrored < weight;
}

// Several samples: alpha to coverage with the edge kept sharp at the MASK cutoff (½), as the
// leaves do (leaf_coverage): a raw alpha would draw the silhouette's soft margin as a
// see-through halo that glTF's alpha test never shows.
@fragment
fn fs_impostor(in: BarkOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let shaded = impostor_shading(in, front);
    let kept = impostor_kept(in);
    let coverage = clamp((shaded.a - 0.5) / max(fwidth(shaded.a), 1e-4) + 0.5, 0.0, 1.0);
    return display(shaded.rgb, select(0.0, coverage, kept));
}

// One sample: alpha-tested at ½, as glTF's MASK mode.
@fragment
fn fs_impostor_tested(in: BarkOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let shaded = impostor_shading(in, front);
    if (shaded.a < 0.5 || !impostor_kept(in)) {
        discard;
    }
    return display(shaded.rgb, 1.0);
}

struct ImpostorCasterOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs_impostor_shadow(in: BarkIn) -> ImpostorCasterOut {
    var out: ImpostorCasterOut;
    out.clip = frame.light_clip_from_world * vec4<f32>(in.position, 1.0);
    out.uv = in.uv;
    return out;
}

@fragment
fn fs_impostor_shadow(in: ImpostorCasterOut) {
    if (textureSampleLevel(bark_albedo, leaf_sampler, in.uv, 0.0).a < 0.5) {
        discard;
    }
}
