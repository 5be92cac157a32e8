// Stage 5, march mode: the baseline that engines ship (Bevy's VolumetricFog, the froxel
// volumetrics of Unreal and Frostbite): shadow maps per light, and a ray march through the
// medium with one shadow-map lookup per step. The radiometric model is the other modes'
// (world.wgsl): the same phase functions, attenuation on the view and light paths, bounded
// media entered and left exactly (the march runs over the view ray's media pieces), height fog,
// the soft spot edge, and surfaces lit by surface_light with the shadow map's visibility at P.
//
//   cs_march: one thread per pixel. Per light, N steps stratified over the ray's in-medium
//   part, one jittered sample per stratum (interleaved gradient noise per pixel, no temporal
//   accumulation):
//     * point and spot lights: strata of equal angle seen from the light (equiangular
//       sampling, Kulla & Fajardo 2012): with x = d + h cot φ the integrand's 1/r² cancels
//       dx = h dφ / sin² φ, so each step weighs Δφ / h and a background ray's infinite tail is
//       a finite angle;
//     * directional lights: strata of equal view transmittance (transmittance-warped steps):
//       over the pieces in turn, U grows by T(O, x_a) (1 − e^{−τ(x_a, x)}) in each piece's
//       least extinguishing channel, so dU = σt(X) T(O, X) dx and each step weighs
//       ΔU / (σt T) in that channel; in height fog τ is inverted in closed form
//       (fog_distance_to_column), and a background ray's infinite tail is a finite U.
//   Each step adds σs(X) p(cos α) I e(X) V(X) T(S, X) T(O, X) (· Δφ / h or · ΔU / (σt T)), V
//   from the light's shadow map (one tap, or a 2 × 2 bilinear PCF tap through the comparison
//   sampler).
//
// Compiled after the scatter prelude, gamma.wgsl, world.wgsl and passes.wgsl; the radiance
// target's format replaces RADIANCE_FORMAT.

// Rust twin: `MarchParams` in march.rs.
struct MarchParams {
    // steps per light, 2×2 PCF (1) or one tap (0), shadow-map side in texels, per-pixel work
    // counters wanted (1) or not (0)
    steps: vec4<u32>,
}

// Rust twin: `MarchLight` in march.rs.
struct MarchLight {
    // first layer, kind (MAP_CUBE: 6 layers, one per axis direction; MAP_PERSPECTIVE;
    // MAP_ORTHO), 0, 0
    info: vec4<u32>,
    // world size of a texel at unit distance (perspective) or everywhere (ortho) (x), 0, 0, 0
    texel: vec4<f32>,
    // a spot's cone mesh: its frame's x axis (xyz), rim circumradius ρ (w)
    cone_x: vec4<f32>,
    // the frame's y axis (xyz), the rim's distance L in front of the light (w)
    cone_y: vec4<f32>,
    // rim segments n (0: no cone), the apex's distance behind the light, 0, 0
    cone: vec4<f32>,
}

// MAP_CUBE, MAP_PERSPECTIVE and MAP_ORTHO come from border.rs through the prelude.
// Surface lookups move P this many texels along its normal (normal-offset shadow mapping,
// against self-shadowing acne of the lit surface itself).
const NORMAL_OFFSET_TEXELS: f32 = 1.5;

@group(2) @binding(0) var<uniform> march: MarchParams;
@group(2) @binding(1) var<storage, read> march_lights: array<MarchLight>;
@group(2) @binding(2) var<storage, read> march_layers: array<mat4x4<f32>>;
@group(2) @binding(3) var shadow_maps: texture_depth_2d_array;
@group(2) @binding(4) var shadow_sampler: sampler_comparison;
@group(2) @binding(5) var radiance: texture_storage_2d<RADIANCE_FORMAT, write>;
// Per pixel (when march.steps.w = 1): samples taken, shadow-map lookups made (sums over lights).
@group(2) @binding(6) var<storage, read_write> march_work: array<u32>;

// This invocation's counts for march_work.
var<private> samples_taken: u32;
var<private> map_lookups: u32;

// Interleaved gradient noise (Jimenez 2014): a per-pixel offset in [0, 1) whose neighbours
// differ, so that the march's banding turns into fine noise.
fn gradient_noise(pixel: vec2<f32>) -> f32 {
    return fract(52.9829189 * fract(dot(pixel, vec2<f32>(0.06711056, 0.00583715))));
}

// The shadow-map layer of light `li` that holds the world point q.
fn map_layer(ml: MarchLight, light: LightGpu, q: vec3<f32>) -> u32 {
    if ml.info.y != MAP_CUBE {
        return ml.info.x;
    }
    let v = q - light.position.xyz;
    let a = abs(v);
    var face = 0u;
    if a.x >= a.y && a.x >= a.z {
        face = select(1u, 0u, v.x > 0.0);
    } else if a.y >= a.z {
        face = select(3u, 2u, v.y > 0.0);
    } else {
        face = select(5u, 4u, v.z > 0.0);
    }
    return ml.info.x + face;
}

// V(q): 1 where light `li`'s shadow map sees q, 0 behind a caster, between for PCF. The maps
// hold reversed depth (larger is nearer the light): q is lit when its depth is at least the
// stored one. Points nearer the light than the map's near plane are lit; points beyond an
// orthographic map's far end keep the depth of that end, so a caster above them shadows them.
fn visibility(li: u32, light: LightGpu, q: vec3<f32>) -> f32 {
    let ml = march_lights[li];
    let layer = map_layer(ml, light, q);
    let c = march_layers[layer] * vec4<f32>(q, 1.0);
    if !(c.w > 0.0) {
        return 1.0;
    }
    let ndc = c.xyz / c.w;
    if any(abs(ndc.xy) > vec2<f32>(1.0)) {
        // Outside the map: nothing there casts (perspective maps cover the spot's cone,
        // orthographic ones every caster).
        return 1.0;
    }
    let uv = vec2<f32>(0.5 * ndc.x + 0.5, 0.5 - 0.5 * ndc.y);
    let depth = clamp(ndc.z, 0.0, 1.0);
    map_lookups += 1u;
    return textureSampleCompareLevel(shadow_maps, shadow_sampler, uv, i32(layer), depth);
}

// The world size of one shadow-map texel at q.
fn texel_size(li: u32, light: LightGpu, q: vec3<f32>) -> f32 {
    let ml = march_lights[li];
    if ml.info.y == MAP_ORTHO {
        return ml.texel.x;
    }
    return ml.texel.x * length(q - light.position.xyz);
}

// Whether q lies inside the pyramid with its apex `back` behind the light on the axis and
// the cone's regular n-gon rim at distance `depth` from that apex.
fn in_pyramid(ml: MarchLight, light: LightGpu, q: vec3<f32>, back: f32, depth: f32) -> bool {
    let axis = light.spot_axis.xyz;
    let v = q - (light.position.xyz - back * axis);
    let z = dot(v, axis);
    if !(z > 0.0) {
        return false;
    }
    let u = vec2<f32>(dot(v, ml.cone_x.xyz), dot(v, ml.cone_y.xyz)) * (depth / z);
    if dot(u, u) == 0.0 {
        // On the axis (atan2(0, 0) is undefined).
        return true;
    }
    let n = ml.cone.x;
    let sector = 2.0 * PI / n;
    // The edge between rim corners j and j + 1 (at angles j·sector) faces its mid angle.
    let j = floor(atan2(u.y, u.x) / sector);
    let mid = (j + 0.5) * sector;
    return dot(u, vec2<f32>(cos(mid), sin(mid))) <= ml.cone_x.w * cos(0.5 * sector);
}

// The emission factor toward q: a soft spot's falloff, and for every spot 1 where the segment
// from the light reaches q without crossing the spot's cone mesh, 0 elsewhere, as the other
// modes draw it (there the cone is a caster; here it bounds the emission). The cone mesh is
// convex with the light inside: short of the rim the segment stays off it while q is inside
// it; beyond the rim, while the segment passes through the rim, so q is inside the pyramid from
// the light through the rim.
fn march_emission(li: u32, light: LightGpu, q: vec3<f32>) -> f32 {
    var e = 1.0;
    if light.spot_edge.y > 0.5 {
        e = spot_falloff(light, q);
    }
    let ml = march_lights[li];
    if ml.cone.x >= 3.0 {
        let back = ml.cone.y;
        let rim = ml.cone_y.w;
        let beyond = dot(q - light.position.xyz, light.spot_axis.xyz) > rim;
        var inside: bool;
        if beyond {
            inside = in_pyramid(ml, light, q, 0.0, rim);
        } else {
            inside = in_pyramid(ml, light, q, back, rim + back);
        }
        if !inside {
            return 0.0;
        }
    } else if dot(light.spot_axis.xyz, light.spot_axis.xyz) > 0.0 && light.spot_edge.y < 0.5 {
        // A spot without a usable cone mesh: its circular cone.
        let c = dot(normalize(q - light.position.xyz), light.spot_axis.xyz);
        e = select(0.0, 1.0, c >= light.spot_axis.w);
    }
    return e;
}

// σs(X) p(cos α) e^{−τ(O, X) − τ(S, X)} V(X) e(X) at the point x of piece i (without I); with
// a channel c ≥ 0 (the sun's warped steps), divided by σt(X) e^{−τ(O, X)} of that channel.
fn march_sample(
    p: Pieces,
    i: u32,
    x: f32,
    origin: vec3<f32>,
    dir: vec3<f32>,
    li: u32,
    light: LightGpu,
    c: i32,
) -> vec3<f32> {
    samples_taken += 1u;
    let owner = p.owner[i];
    let m = media[owner];
    let q = origin + x * dir;
    let sun = is_directional(light);
    var t: vec3<f32>;
    var tau_s: vec3<f32>;
    var e = 1.0;
    if sun {
        t = light.position.xyz;
        tau_s = sun_optical_depth(q, -t);
    } else {
        t = normalize(q - light.position.xyz);
        tau_s = optical_depth(q, light.position.xyz);
        e = march_emission(li, light, q);
        if e == 0.0 {
            return vec3<f32>(0.0);
        }
    }
    let v = visibility(li, light, q);
    if v == 0.0 {
        return vec3<f32>(0.0);
    }
    let tau_o = p.tau_a[i] + medium_depth(owner, origin, dir, p.x_a[i], x);
    // A height fog's density ρ(X) inside the exponent: ρ alone overflows far below the base,
    // where the transmittances underflow.
    var ln_rho = 0.0;
    if is_fog(m) {
        ln_rho = fog_log_density(m.sigma_s.w, m.kt.w, q);
    }
    let ph = phase_w(m.phase, 0.25 * dot(dir - t, dir - t), 0.25 * dot(dir + t, dir + t));
    if c >= 0 {
        // ρ and the channel's view transmittance cancel inside the exponent.
        return (e * v * ph / m.kt[c]) * m.sigma_s.xyz * exp(tau_o[c] - (tau_o + tau_s));
    }
    return (e * v * ph) * m.sigma_s.xyz * exp(ln_rho - (tau_o + tau_s));
}

// The channel the sun's steps are warped by in medium m: the least extinguishing one that
// scatters, or −1 when none does.
fn warp_channel(m: MediumGpu) -> i32 {
    var c = -1;
    var kmin = INFINITE_LENGTH;
    for (var k = 0; k < 3; k++) {
        if m.kt[k] > 0.0 && m.sigma_s[k] > 0.0 && m.kt[k] < kmin {
            kmin = m.kt[k];
            c = k;
        }
    }
    return c;
}

// The in-scattered radiance of light `li` along the view ray up to x_end, marched.
fn march_light(
    p: Pieces,
    origin: vec3<f32>,
    dir: vec3<f32>,
    li: u32,
    light: LightGpu,
    jitter: f32,
) -> vec3<f32> {
    let n = max(march.steps.x, 1u);
    var out = vec3<f32>(0.0);
    if p.count == 0u {
        return out;
    }
    if is_directional(light) {
        // Per piece: its warp channel, T(O, x_a) and 1 − e^{−τ_piece} in that channel.
        var chan: array<i32, MAX_PIECES>;
        var t_a: array<f32, MAX_PIECES>;
        var w_b: array<f32, MAX_PIECES>;
        var total = 0.0;
        for (var i = 0u; i < p.count; i++) {
            let owner = p.owner[i];
            let c = warp_channel(media[owner]);
            chan[i] = c;
            t_a[i] = 0.0;
            w_b[i] = 0.0;
            if c >= 0 {
                let depth = medium_depth(owner, origin, dir, p.x_a[i], p.x_b[i]);
                t_a[i] = exp(-p.tau_a[i][c]);
                w_b[i] = one_minus_exp(-depth)[c];
                total += t_a[i] * w_b[i];
            }
        }
        if !(total > 0.0) {
            return out;
        }
        let du = total / f32(n);
        var i = 0u;
        var before = 0.0;
        for (var k = 0u; k < n; k++) {
            let u = (f32(k) + jitter) * du;
            while i + 1u < p.count && u > before + t_a[i] * w_b[i] {
                before += t_a[i] * w_b[i];
                i++;
            }
            let c = chan[i];
            if c < 0 || !(t_a[i] > 0.0) {
                continue;
            }
            let m = media[p.owner[i]];
            // τ reached in the piece: −ln(1 − w), w its share of the piece's U.
            let w = min((u - before) / t_a[i], w_b[i]);
            let column = -log_1p(-min(w, 1.0 - 1.0e-7)) / m.kt[c];
            var s = column;
            if is_fog(m) {
                let start = origin + p.x_a[i] * dir;
                s = fog_distance_to_column(m.sigma_s.w, m.kt.w, start, dir.y, column);
                if s < 0.0 {
                    s = p.x_b[i] - p.x_a[i];
                }
            }
            let x = min(p.x_a[i] + s, p.x_b[i]);
            out += march_sample(p, i, x, origin, dir, li, light, c);
        }
        return light.intensity.xyz * (du * out);
    }
    // Point and spot lights: equal angles seen from S (x = d + h cot φ, φ falling along the ray).
    let v = light.position.xyz - origin;
    let d = dot(v, dir);
    let h = max(length(cross(v, dir)), H_MIN);
    var phi_a: array<f32, MAX_PIECES>;
    var span: array<f32, MAX_PIECES>;
    var total = 0.0;
    for (var i = 0u; i < p.count; i++) {
        let s = seg_from_dh(0.0, d, h, p.x_a[i], p.x_b[i]);
        phi_a[i] = s.phi_a;
        span[i] = s.delta;
        total += s.delta;
    }
    if !(total > 0.0) {
        return out;
    }
    let dphi = total / f32(n);
    var i = 0u;
    var before = 0.0;
    for (var k = 0u; k < n; k++) {
        let u = (f32(k) + jitter) * dphi;
        while i + 1u < p.count && u > before + span[i] {
            before += span[i];
            i++;
        }
        let phi = phi_a[i] - min(u - before, span[i]);
        let x = clamp(d + h * cos(phi) / sin(phi), p.x_a[i], p.x_b[i]);
        out += march_sample(p, i, x, origin, dir, li, light, -1);
    }
    return light.intensity.xyz * ((dphi / h) * out);
}

@compute @workgroup_size(TILE, TILE)
fn cs_march(@builtin(global_invocation_id) gid: vec3<u32>) {
    let width = u32(frame.up.w);
    let height = u32(frame.forward.w);
    if gid.x >= width || gid.y >= height {
        return;
    }
    let texel = vec2<i32>(gid.xy);
    let pixel = vec2<f32>(texel) + vec2<f32>(0.5);
    let o = camera_pos();
    var total = primary_fog(pixel, textureLoad(gbuffer_position, texel, 0));
    let noise = gradient_noise(pixel);
    for (var li = 0u; li < frame.counts.x; li++) {
        let light = lights[li];
        let s = view_sample(pixel, light);
        let pieces = view_pieces(o, s.dir, s.x_end);
        // A different offset per light (the golden ratio's fraction), so that lights' noise
        // does not line up.
        let jitter = fract(noise + 0.618034 * f32(li));
        total += march_light(pieces, o, s.dir, li, light, jitter);
        if !s.background {
            let n = s.normal;
            // surface_light has the soft edge's falloff; the cone's bound is added here.
            var e = 1.0;
            if !is_directional(light) && march_lights[li].cone.x >= 3.0 {
                e = select(0.0, 1.0, march_emission(li, light, s.position) > 0.0);
            }
            if e > 0.0 {
                let q = s.position + n * (NORMAL_OFFSET_TEXELS * texel_size(li, light, s.position));
                total += (e * visibility(li, light, q)) * surface_light(light, s);
            }
        }
    }
    textureStore(radiance, texel, vec4<f32>(total, 1.0));
    if march.steps.w == 1u {
        let at = 2u * (gid.y * width + gid.x);
        march_work[at] = samples_taken;
        march_work[at + 1u] = map_lookups;
    }
}
