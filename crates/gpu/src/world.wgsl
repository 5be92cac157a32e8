// The frame as every renderer pass sees it: camera, lights, media, materials, and the pieces of
// the radiance model of crates/cpu (its crate documentation), mirrored in f32:
//
//   L = L_surface(P) T(O, P)
//     + Σ_lights Σ_pieces σs I ∫_piece p(cos α) V_S(X) T(S, X) T(O, X) / r(X)² dx
//     + Σ_pieces A T(O, X(x_a)) (1 − e^{−kt (x_b − x_a)})
//
// Media rule: a point belongs to the first listed bounded medium containing it, otherwise to
// the global medium (slot 0 of `media`, when `has_global`). T = e^{−τ} with τ the exact optical
// depth through this piecewise-constant field, per RGB channel, for view and light paths.
//
// Compiled after the scatter constant prelude and gamma.wgsl.

const MAX_MEDIA: u32 = 9u;        // slot 0 = global medium, 1..8 = bounded media
const MAX_BREAKS: u32 = 18u;      // 2 per bounded medium + the two ends
const FAR_FACTOR: f32 = 1.0e6;    // background rays end at 1e6 (1 + |OS|) (crates/cpu analytic)
const INFINITE_LENGTH: f32 = 1.0e30;

// Rust twin: `FrameUniform` in frame_data.rs.
struct FrameParams {
    clip_from_world: mat4x4<f32>,
    // camera position O (xyz), tan(fov_y / 2) (w)
    camera: vec4<f32>,
    // camera right (xyz), aspect W/H (w)
    right: vec4<f32>,
    // camera up (xyz), image width in pixels (w)
    up: vec4<f32>,
    // camera forward (xyz), image height in pixels (w)
    forward: vec4<f32>,
    // number of lights, number of media slots used (global + bounded), has_global (0/1),
    // evaluator: Gauss–Legendre nodes (8 or 16), or 4 for the paper's Taylor-4
    counts: vec4<u32>,
    // capacity of the crossing-list pool (nodes), max crossings per pixel, exact mode's work
    // counters wanted (0/1), 0
    lists: vec4<u32>,
}

// Rust twin: `MediumGpu` in frame_data.rs.
struct MediumGpu {
    kt: vec4<f32>,
    sigma_s: vec4<f32>,
    ambient: vec4<f32>,
    phase: PhaseParams,
    shape: Shape,
}

// Rust twin: `LightGpu` in frame_data.rs.
struct LightGpu {
    // position S (xyz), 1; for a directional light its unit travel direction t (xyz), 0
    position: vec4<f32>,
    // RGB intensity I, W/sr (xyz), 0; a directional light's irradiance E, W/m²
    intensity: vec4<f32>,
    // a spot's axis (xyz) and cos(half-angle) (w); zero for a point light
    spot_axis: vec4<f32>,
    // a soft spot's cos(half-angle − soft edge) (x), 1 when the soft edge is drawn (y)
    spot_edge: vec4<f32>,
    // the paper's constant in-medium light path R for bounded medium slot 1 + k at component
    // k (mean over the medium's volume); −1 where unknown (a polyhedron)
    constant_r: array<vec4<f32>, 2>,
    // compute mode: the camera's exact shadow count (x), first flip surface and their number
    // (y, z), 0 (w)
    shadow: vec4<u32>,
}

// Rust twin: `MaterialGpu` in frame_data.rs.
struct MaterialGpu {
    // diffuse kd (rgb), shininess n (w)
    diffuse: vec4<f32>,
    // specular ks (rgb), 0
    specular: vec4<f32>,
}

// Rust twin: `LightUniform` in frame_data.rs (one per light, at a dynamic offset).
struct LightParams {
    index: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> frame: FrameParams;
@group(0) @binding(1) var<storage, read> media: array<MediumGpu>;
@group(0) @binding(2) var<storage, read> lights: array<LightGpu>;
@group(0) @binding(3) var<storage, read> materials: array<MaterialGpu>;
@group(0) @binding(4) var<uniform> light_params: LightParams;

// The primary ray of the pixel whose centre is at framebuffer position `pixel` (x right, y
// down): scene::Camera::ray_through, ω = normalize(ndc_x a W/H right + ndc_y a up + forward).
fn primary_dir(pixel: vec2<f32>) -> vec3<f32> {
    let ndc_x = 2.0 * pixel.x / frame.up.w - 1.0;
    let ndc_y = 1.0 - 2.0 * pixel.y / frame.forward.w;
    let a = frame.camera.w;
    return normalize(ndc_x * a * frame.right.w * frame.right.xyz + ndc_y * a * frame.up.xyz
        + frame.forward.xyz);
}

fn camera_pos() -> vec3<f32> {
    return frame.camera.xyz;
}

// 1 − e^{x} computed as −expm1(x) without cancellation for small |x|.
fn one_minus_exp(x: vec3<f32>) -> vec3<f32> {
    var out: vec3<f32>;
    for (var c = 0; c < 3; c++) {
        let v = x[c];
        if abs(v) < 1.0e-2 {
            out[c] = -(v * (1.0 + v * (0.5 + v * (1.0 / 6.0 + v * (1.0 / 24.0)))));
        } else {
            out[c] = 1.0 - exp(v);
        }
    }
    return out;
}

fn shape_contains(shape: Shape, p: vec3<f32>) -> bool {
    if shape.kind == SHAPE_SPHERE {
        let v = p - shape.sphere.xyz;
        return dot(v, v) <= shape.sphere.w * shape.sphere.w;
    }
    if shape.kind == SHAPE_PLANES {
        for (var i = 0u; i < min(shape.plane_count, MAX_SHAPE_PLANES); i++) {
            let q = shape.planes[i];
            if dot(q.xyz, p) > q.w {
                return false;
            }
        }
    }
    return true;
}

// The medium slot owning the point p, or −1 for clear space.
fn owner_at(p: vec3<f32>) -> i32 {
    let n = min(frame.counts.y, MAX_MEDIA);
    for (var m = 1u; m < n; m++) {
        if shape_contains(media[m].shape, p) {
            return i32(m);
        }
    }
    if frame.counts.z == 1u {
        return 0;
    }
    return -1;
}

fn medium_kt(owner: i32) -> vec3<f32> {
    if owner < 0 {
        return vec3<f32>(0.0);
    }
    return media[owner].kt.xyz;
}

// Breakpoints in [s0, s1] of the line origin + s·dir against every bounded medium, sorted.
struct Breaks {
    count: u32,
    s: array<f32, 18>,
}

fn line_breaks(origin: vec3<f32>, dir: vec3<f32>, s0: f32, s1: f32) -> Breaks {
    var b: Breaks;
    b.count = 0u;
    b.s[0] = s0;
    b.count = 1u;
    let n = min(frame.counts.y, MAX_MEDIA);
    for (var m = 1u; m < n; m++) {
        let i = shape_line_interval(media[m].shape, origin, dir);
        if i.x <= i.y {
            if i.x > s0 && i.x < s1 {
                b.s[b.count] = i.x;
                b.count++;
            }
            if i.y > s0 && i.y < s1 {
                b.s[b.count] = i.y;
                b.count++;
            }
        }
    }
    b.s[b.count] = s1;
    b.count++;
    // Insertion sort (at most 18 entries).
    for (var i = 1u; i < b.count; i++) {
        let v = b.s[i];
        var j = i;
        while j > 0u && b.s[j - 1u] > v {
            b.s[j] = b.s[j - 1u];
            j--;
        }
        b.s[j] = v;
    }
    return b;
}

// τ(a, b): optical depth of the segment through the media field, per channel.
fn optical_depth(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    let dir = b - a;
    let len = length(dir);
    if !(len > 0.0) {
        return vec3<f32>(0.0);
    }
    if frame.counts.y <= 1u {
        return medium_kt(owner_at(a)) * len;
    }
    let br = line_breaks(a, dir, 0.0, 1.0);
    var tau = vec3<f32>(0.0);
    for (var i = 0u; i + 1u < br.count; i++) {
        let s0 = br.s[i];
        let s1 = br.s[i + 1u];
        if s1 > s0 {
            let owner = owner_at(a + (0.5 * (s0 + s1)) * dir);
            tau += medium_kt(owner) * ((s1 - s0) * len);
        }
    }
    return tau;
}

// The media pieces of a view ray from the camera up to x_end, with the optical depth from the
// camera to each piece's start (crates/cpu world::view_pieces). Consecutive sub-intervals with
// the same owner are merged; clear space is left out.
struct Pieces {
    count: u32,
    x_a: array<f32, 17>,
    x_b: array<f32, 17>,
    owner: array<i32, 17>,
    tau_a: array<vec3<f32>, 17>,
    // τ(O, X(x_end)).
    tau_end: vec3<f32>,
}

fn view_pieces(origin: vec3<f32>, dir: vec3<f32>, x_end: f32) -> Pieces {
    var p: Pieces;
    p.count = 0u;
    let br = line_breaks(origin, dir, 0.0, x_end);
    var tau = vec3<f32>(0.0);
    for (var i = 0u; i + 1u < br.count; i++) {
        let s0 = br.s[i];
        let s1 = br.s[i + 1u];
        if !(s1 > s0) {
            continue;
        }
        var owner: i32;
        if frame.counts.y <= 1u {
            owner = select(-1, 0, frame.counts.z == 1u);
        } else {
            // Any interior point has the owner of the whole sub-interval; stay near s0 when s1 is
            // the 'infinite' end.
            owner = owner_at(origin + (s0 + min(0.5 * (s1 - s0), 1.0)) * dir);
        }
        if owner >= 0 {
            if p.count > 0u && p.owner[p.count - 1u] == owner && p.x_b[p.count - 1u] == s0 {
                p.x_b[p.count - 1u] = s1;
            } else {
                p.x_a[p.count] = s0;
                p.x_b[p.count] = s1;
                p.owner[p.count] = owner;
                p.tau_a[p.count] = tau;
                p.count++;
            }
        }
        tau += medium_kt(owner) * (s1 - s0);
    }
    p.tau_end = tau;
    return p;
}

// Σ_pieces A T(O, x_a) (1 − e^{−kt (x_b − x_a)}): the ambient fog of a view ray.
fn ambient_fog(p: Pieces) -> vec3<f32> {
    var out = vec3<f32>(0.0);
    for (var i = 0u; i < p.count; i++) {
        let m = media[p.owner[i]];
        let len = p.x_b[i] - p.x_a[i];
        out += m.ambient.xyz * exp(-p.tau_a[i]) * one_minus_exp(-m.kt.xyz * len);
    }
    return out;
}

// Distance from p to the triangle (a, b, c): closest point by the triangle's Voronoi regions
// (Ericson, Real-Time Collision Detection, §5.1.5; crates/cpu analytic twin).
fn triangle_point_distance(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, p: vec3<f32>) -> f32 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return length(ap);
    }
    let bp = p - b;
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return length(bp);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return length(p - (a + (d1 / (d1 - d3)) * ab));
    }
    let cp = p - c;
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return length(cp);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return length(p - (a + (d2 / (d2 - d6)) * ac));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return length(p - (b + w * (c - b)));
    }
    let den = va + vb + vc;
    if !(abs(den) > 0.0) {
        // Degenerate (collinear) triangle: the nearest of its three edges, as on the CPU.
        let ab_d = segment_point_distance(a, b, p);
        return min(min(ab_d, segment_point_distance(b, c, p)), segment_point_distance(a, c, p));
    }
    return length(p - (a + ab * (vb / den) + ac * (vc / den)));
}

fn segment_point_distance(u: vec3<f32>, v: vec3<f32>, p: vec3<f32>) -> f32 {
    let d = v - u;
    let l2 = dot(d, d);
    var t = 0.0;
    if l2 > 0.0 {
        t = clamp(dot(p - u, d) / l2, 0.0, 1.0);
    }
    return length(p - (u + t * d));
}

// Whether a bounded medium other than slot `skip` may meet the light paths from the segment
// [a, b] to the light s: its bounding sphere against the triangle (s, a, b); a medium without
// a known bounding sphere always counts (crates/cpu analytic `classify`, conservatively).
fn other_media_touched(s: vec3<f32>, a: vec3<f32>, b: vec3<f32>, skip: i32) -> bool {
    let n = min(frame.counts.y, MAX_MEDIA);
    for (var m = 1u; m < n; m++) {
        if i32(m) == skip {
            continue;
        }
        let shape = media[m].shape;
        if shape.sphere.w < 0.0 {
            return true;
        }
        let r = shape.sphere.w;
        if triangle_point_distance(s, a, b, shape.sphere.xyz) <= r * (1.0 + 1.0e-6) + 1.0e-6 {
            return true;
        }
    }
    return false;
}

// The paper's Taylor-4 evaluation of piece i over [x_a, x_b] (frame.counts.w == 4), where its
// assumptions hold (crates/cpu analytic `Kind::Global` and `Kind::Bounded`): a global-medium
// piece whose light paths meet no bounded medium, with the view transmittance from the camera;
// or a bounded-medium piece with no extinction outside it on its light paths, with the paper's
// constant in-medium light path R (the light's mean over the medium, or for a polyhedron r_M at
// the middle of [x_a, x_b]). Returns used = false where
// neither holds (the caller integrates by Gauss–Legendre with exact light paths).
struct Taylor4Result {
    used: bool,
    value: vec3<f32>,
}

fn inscatter_taylor4(
    p: Pieces,
    i: u32,
    x_a: f32,
    x_b: f32,
    origin: vec3<f32>,
    dir: vec3<f32>,
    light: LightGpu,
) -> Taylor4Result {
    var out: Taylor4Result;
    out.used = false;
    out.value = vec3<f32>(0.0);
    let owner = p.owner[i];
    let m = media[owner];
    let s_pos = light.position.xyz;
    // Classified over the whole piece, as crates/cpu does.
    let xa_p = origin + p.x_a[i] * dir;
    let xb_p = origin + p.x_b[i] * dir;
    if other_media_touched(s_pos, xa_p, xb_p, owner) {
        return out;
    }
    let v = s_pos - origin;
    let d = dot(v, dir);
    let h = length(cross(v, dir));
    if owner == 0 {
        for (var c = 0; c < 3; c++) {
            let kt = m.kt[c];
            let s = seg_from_dh(kt, d, h, x_a, x_b);
            var g = 0.0;
            if s.delta > 0.0 {
                g = gamma_taylor4(s, m.phase);
            }
            // scatter::gamma counts the view path from x = 0 in this medium: replace that by
            // the optical depth from the camera to the piece's start.
            out.value[c] = g * exp(-(p.tau_a[i][c] - kt * p.x_a[i]));
        }
    } else {
        let global_matters = frame.counts.z == 1u && any(media[0].kt.xyz != vec3<f32>(0.0));
        if global_matters {
            return out;
        }
        let k = u32(owner - 1);
        var r = light.constant_r[k / 4u][k % 4u];
        if r < 0.0 {
            let mid = origin + (0.5 * (x_a + x_b)) * dir;
            r = shape_segment_length(m.shape, mid, s_pos);
        }
        for (var c = 0; c < 3; c++) {
            let s = seg_from_dh(m.kt[c], d, h, x_a, x_b);
            var g = 0.0;
            if s.delta > 0.0 {
                g = gamma_taylor4_constant_r(s, m.phase, r, p.x_a[i]);
            }
            out.value[c] = g * exp(-p.tau_a[i][c]);
        }
    }
    out.used = true;
    out.value *= m.sigma_s.xyz * light.intensity.xyz;
    return out;
}

// σs I ∫_{x_a}^{x_b} e p T(S, X) T(O, X) / r² dx over part of piece i of the ray, by
// Gauss–Legendre in the φ-form (16 or 8 nodes): dx / r² = dφ / h, nodes φ_k in [φ_b, φ_a],
// with the exact optical depth of every light path. `band`: a soft spot's band, where the
// emission factor e is evaluated at every node (crates/cpu analytic `gl_phi`); elsewhere e = 1
// and, with the Taylor-4 evaluator, `inscatter_taylor4` is used where the paper's assumptions
// hold.
fn inscatter_piece(
    p: Pieces,
    i: u32,
    x_a: f32,
    x_b: f32,
    origin: vec3<f32>,
    dir: vec3<f32>,
    light: LightGpu,
    band: bool,
) -> vec3<f32> {
    if !(x_b > x_a) {
        return vec3<f32>(0.0);
    }
    if is_directional(light) {
        return inscatter_sun(p, i, x_a, x_b, origin, dir, light);
    }
    if frame.counts.w == 4u && !band {
        let t = inscatter_taylor4(p, i, x_a, x_b, origin, dir, light);
        if t.used {
            return t.value;
        }
    }
    let m = media[p.owner[i]];
    let s_pos = light.position.xyz;
    let v = s_pos - origin;
    let s = seg_from_dh(0.0, dot(v, dir), length(cross(v, dir)), x_a, x_b);
    if !(s.delta > 0.0) {
        return vec3<f32>(0.0);
    }
    let half = 0.5 * s.delta;
    let global_only = frame.counts.y <= 1u;
    let kt = m.kt.xyz;
    // τ(O, X) = tau_a + kt (x − piece start).
    let tau_piece = p.tau_a[i] - kt * p.x_a[i];
    var sum = vec3<f32>(0.0);
    let n = select(16u, 8u, frame.counts.w == 8u);
    var nodes16 = GL16_NODES;
    var weights16 = GL16_WEIGHTS;
    var nodes8 = GL8_NODES;
    var weights8 = GL8_WEIGHTS;
    for (var k = 0u; k < n; k++) {
        var xk: f32;
        var wk: f32;
        if n == 8u {
            xk = nodes8[k];
            wk = weights8[k];
        } else {
            xk = nodes16[k];
            wk = weights16[k];
        }
        let phi = s.phi_b + half * (1.0 + xk);
        let psi = s.psi_a + half * (1.0 - xk);
        let sh = sin_acc(0.5 * phi);
        let ch = sin_acc(0.5 * psi);
        var sin_phi = sin_acc(phi);
        var cos_phi = cos_acc(phi);
        if phi > 0.5 * PI {
            sin_phi = sin_acc(psi);
            cos_phi = -cos_acc(psi);
        }
        let x = s.d + s.h * cos_phi / sin_phi;
        var tau: vec3<f32>;
        if global_only {
            // x + r = d + h cot(φ/2) (docs/math.md §3).
            tau = kt * (s.d + s.h * (cos_acc(0.5 * phi) / sh));
        } else {
            let xp = origin + x * dir;
            tau = tau_piece + kt * x + optical_depth(xp, s_pos);
        }
        var emission = 1.0;
        if band {
            emission = spot_falloff(light, origin + x * dir);
        }
        sum += (wk * emission) * phase_w(m.phase, sh * sh, ch * ch) * exp(-tau);
    }
    return m.sigma_s.xyz * light.intensity.xyz * (half * sum / s.h);
}

// Whether `light` is a directional light (the sun): LightGpu.position = (t, 0).
fn is_directional(light: LightGpu) -> bool {
    return light.position.w == 0.0;
}

// The optical depth of the path from `a` toward a light at infinity in the unit direction
// `toward`: the bounded media it crosses; the global medium does not attenuate the sun's path
// (docs/scene-format.md; crates/cpu media::sun_optical_depth).
fn sun_optical_depth(a: vec3<f32>, toward: vec3<f32>) -> vec3<f32> {
    if frame.counts.y <= 1u {
        return vec3<f32>(0.0);
    }
    let br = line_breaks(a, toward, 0.0, INFINITE_LENGTH);
    var tau = vec3<f32>(0.0);
    for (var i = 0u; i + 1u < br.count; i++) {
        let s0 = br.s[i];
        let s1 = br.s[i + 1u];
        if s1 > s0 && s1 < INFINITE_LENGTH {
            let owner = owner_at(a + (0.5 * (s0 + s1)) * toward);
            if owner > 0 {
                tau += medium_kt(owner) * (s1 - s0);
            }
        }
    }
    return tau;
}

// σs E p(−t·ω) ∫_{x_a}^{x_b} T_sun(X) T(O, X) dx over part of piece i of the ray, for a
// directional light (crates/cpu sun.rs): the phase angle is constant along the ray. With no
// bounded medium T_sun = 1 and the integral is the closed form
// e^{−τ(O, X(x_a))} (1 − e^{−kt (x_b − x_a)}) / kt; otherwise Gauss–Legendre (16 or 8 nodes) on
// four panels growing by 4× with the exact optical depth toward the sun at every node (a piece
// is cut where its slowest channel has decayed by e^{−50}).
fn inscatter_sun(
    p: Pieces,
    i: u32,
    x_a: f32,
    x_b: f32,
    origin: vec3<f32>,
    dir: vec3<f32>,
    light: LightGpu,
) -> vec3<f32> {
    let m = media[p.owner[i]];
    let t = light.position.xyz;
    // w = (1 + cos α)/2 = |ω − t|²/4 and w̄ = |ω + t|²/4 keep the forward peak precise.
    let ph = phase_w(m.phase, 0.25 * dot(dir - t, dir - t), 0.25 * dot(dir + t, dir + t));
    let kt = m.kt.xyz;
    // τ(O, X) = tau_piece + kt x.
    let tau_piece = p.tau_a[i] - kt * p.x_a[i];
    var integral = vec3<f32>(0.0);
    if frame.counts.y <= 1u {
        let len = x_b - x_a;
        for (var c = 0; c < 3; c++) {
            let k = kt[c];
            // kt = 0: σs = 0 too, and the span may be infinite (0 · ∞ is NaN).
            var span = 0.0;
            if k > 0.0 {
                let y = k * len;
                if y < 1e-3 {
                    span = len * (1.0 - y * (0.5 - y / 6.0));
                } else {
                    span = (1.0 - exp(-y)) / k;
                }
            }
            integral[c] = exp(-(tau_piece[c] + k * x_a)) * span;
        }
    } else {
        // Beyond 50 optical depths of the slowest decaying channel the tail weighs below
        // e^{−50}: cut there (finite and infinite pieces alike).
        var kmin = INFINITE_LENGTH;
        for (var c = 0; c < 3; c++) {
            if kt[c] > 0.0 {
                kmin = min(kmin, kt[c]);
            }
        }
        if kmin >= INFINITE_LENGTH {
            return vec3<f32>(0.0);
        }
        let b = min(x_b, x_a + 50.0 / kmin);
        let n = select(16u, 8u, frame.counts.w == 8u);
        var nodes16 = GL16_NODES;
        var weights16 = GL16_WEIGHTS;
        var nodes8 = GL8_NODES;
        var weights8 = GL8_WEIGHTS;
        // Four panels growing by 4× (1, 4, 16, 64 / 85 of the piece): short ones where the
        // faster channels decay, long ones for the slowest.
        var lo = x_a;
        var len = (b - x_a) / 85.0;
        for (var q = 0u; q < 4u; q++) {
            let mid = lo + 0.5 * len;
            for (var k = 0u; k < n; k++) {
                var xk: f32;
                var wk: f32;
                if n == 8u {
                    xk = nodes8[k];
                    wk = weights8[k];
                } else {
                    xk = nodes16[k];
                    wk = weights16[k];
                }
                let x = mid + 0.5 * len * xk;
                let tau = tau_piece + kt * x + sun_optical_depth(origin + x * dir, -t);
                integral += (wk * 0.5 * len) * exp(-tau);
            }
            lo += len;
            len *= 4.0;
        }
    }
    return m.sigma_s.xyz * light.intensity.xyz * (ph * integral);
}

// The emission factor of light toward the point q (scene::FrameSpot::falloff): 1 for point
// lights and hard spots (the cone mesh bounds those), for a soft spot 1 inside the inner cone,
// 0 outside the cone, a smoothstep on the cosine between.
fn spot_falloff(light: LightGpu, q: vec3<f32>) -> f32 {
    if light.spot_edge.y < 0.5 {
        return 1.0;
    }
    let c = dot(normalize(q - light.position.xyz), light.spot_axis.xyz);
    let cos_half = light.spot_axis.w;
    let cos_inner = light.spot_edge.x;
    if c < cos_half {
        return 0.0;
    }
    if c >= cos_inner {
        return 1.0;
    }
    let t = (c - cos_half) / (cos_inner - cos_half);
    return t * t * (3.0 - 2.0 * t);
}

// Crossings of the line origin + x dir with a spot's circular cone of cosine `cos_angle` about
// its axis at the light (scene::FrameSpot::cone_crossings): roots of
// (v·a)² = cos² |v|², v = origin − S + x dir, by the cancellation-free quadratic formula, front
// nappe only (v·a > 0). Returns the count and up to two ascending distances.
struct ConeCuts {
    count: u32,
    x: array<f32, 4>,
}

fn add_cone_crossings(cuts: ptr<function, ConeCuts>, light: LightGpu, cos_angle: f32, origin: vec3<f32>, dir: vec3<f32>) {
    if !(cos_angle > 0.0 && cos_angle <= 1.0) {
        return;
    }
    let axis = light.spot_axis.xyz;
    let c = origin - light.position.xyz;
    let k = cos_angle * cos_angle;
    let dv = dot(dir, axis);
    let cv = dot(c, axis);
    let qa = dv * dv - k * dot(dir, dir);
    let qb = cv * dv - k * dot(c, dir);
    let qc = cv * cv - k * dot(c, c);
    let disc = qb * qb - qa * qc;
    if !(disc >= 0.0) {
        return;
    }
    var sq = sqrt(disc);
    if qb < 0.0 {
        sq = -sq;
    }
    let q = -(qb + sq);
    var roots: array<f32, 2>;
    var n = 0u;
    if q == 0.0 {
        if qa != 0.0 {
            roots[0] = 0.0;
            n = 1u;
        }
    } else {
        roots[0] = qc / q;
        n = 1u;
        if qa != 0.0 {
            roots[1] = q / qa;
            n = 2u;
        }
    }
    for (var j = 0u; j < n; j++) {
        let x = roots[j];
        if abs(x) < INFINITE_LENGTH && cv + x * dv > 0.0 && (*cuts).count < 4u {
            (*cuts).x[(*cuts).count] = x;
            (*cuts).count++;
        }
    }
}

// The view line's crossings with a soft spot's inner and outer cones, ascending.
fn soft_spot_cuts(light: LightGpu, origin: vec3<f32>, dir: vec3<f32>) -> ConeCuts {
    var cuts: ConeCuts;
    cuts.count = 0u;
    add_cone_crossings(&cuts, light, light.spot_edge.x, origin, dir);
    add_cone_crossings(&cuts, light, light.spot_axis.w, origin, dir);
    for (var a = 1u; a < cuts.count; a++) {
        let v = cuts.x[a];
        var b = a;
        while b > 0u && cuts.x[b - 1u] > v {
            cuts.x[b] = cuts.x[b - 1u];
            b--;
        }
        cuts.x[b] = v;
    }
    return cuts;
}

// Γ(O → X(x)) for light `light`: the in-scattered radiance over [0, x] ∩ media.
fn inscatter_upto(p: Pieces, x: f32, origin: vec3<f32>, dir: vec3<f32>, light: LightGpu) -> vec3<f32> {
    return inscatter_between(p, 0.0, x, origin, dir, light, false);
}

// The in-scattered radiance of light `light` over [x0, x] ∩ media. With `direct`, each
// sub-piece is integrated over itself (crates/cpu analytic's `LitIntegration::Direct`, the
// compute mode's lit intervals); without, as below from each piece's start (with x0 = 0 the
// sum of differences of the other modes).
fn inscatter_between(
    p: Pieces,
    x0: f32,
    x: f32,
    origin: vec3<f32>,
    dir: vec3<f32>,
    light: LightGpu,
    direct: bool,
) -> vec3<f32> {
    // A soft spot (crates/cpu analytic, soft spots): each piece is split at the view line's
    // crossings with the inner and outer cones, and each sub-piece [lo, hi] sorted by the
    // direction from S to its midpoint: inside the inner cone, the evaluator as
    // Γ(x_a → hi) − Γ(x_a → lo) from the piece's start x_a; in the band, Gauss–Legendre with the
    // emission factor at every node; outside the cone, nothing. Other lights: one sub-piece
    // [x_a, x], a single term.
    //
    // Written with one call of `inscatter_piece` inside the loops: every call site is inlined
    // by the driver's compiler, and lavapipe's compile time grows with each copy.
    var out = vec3<f32>(0.0);
    let soft = light.spot_edge.y > 0.5;
    var cuts: ConeCuts;
    cuts.count = 0u;
    if soft {
        cuts = soft_spot_cuts(light, origin, dir);
    }
    for (var i = 0u; i < p.count; i++) {
        let xa = p.x_a[i];
        if xa >= x {
            break;
        }
        let x_end = min(p.x_b[i], x);
        var lo = max(xa, x0);
        if !(x_end > lo) {
            continue;
        }
        for (var j = 0u; j <= cuts.count; j++) {
            var hi = x_end;
            if j < cuts.count {
                hi = cuts.x[j];
                if !(hi > lo && hi < x_end) {
                    continue;
                }
            }
            var band = false;
            var terms = 0u;
            if hi > lo {
                terms = select(2u, 1u, lo <= xa || direct);
                if soft {
                    let mid = origin + (0.5 * (lo + hi)) * dir;
                    let c = dot(normalize(mid - light.position.xyz), light.spot_axis.xyz);
                    if c < light.spot_axis.w {
                        terms = 0u;
                    } else if c < light.spot_edge.x {
                        band = true;
                        terms = 1u;
                    }
                }
            }
            for (var t = 0u; t < terms; t++) {
                var a = xa;
                var b = hi;
                var sign = 1.0;
                if band || direct {
                    a = lo;
                } else if t == 1u {
                    b = lo;
                    sign = -1.0;
                }
                out += sign * inscatter_piece(p, i, a, b, origin, dir, light, band);
            }
            lo = hi;
        }
    }
    return out;
}

// The far end of a background ray for light S: 1e6 (1 + |OS|) (crates/cpu analytic).
// A directional light's closed form integrates to infinity itself.
fn far_distance(origin: vec3<f32>, light: LightGpu) -> f32 {
    if is_directional(light) {
        return INFINITE_LENGTH;
    }
    return FAR_FACTOR * (1.0 + length(light.position.xyz - origin));
}

// scene::Material::reflect: energy-normalised Blinn–Phong f · cos θi.
fn blinn_phong(mat: MaterialGpu, n: vec3<f32>, l: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    let cos_i = dot(n, l);
    if cos_i <= 0.0 || dot(n, v) <= 0.0 {
        return vec3<f32>(0.0);
    }
    let hv = l + v;
    let hl = length(hv);
    var cos_h = 0.0;
    if hl > 0.0 {
        cos_h = max(dot(n, hv / hl), 0.0);
    }
    let shininess = mat.diffuse.w;
    let spec = (shininess + 8.0) * 0.125 * (1.0 / PI) * pow(cos_h, shininess);
    return (mat.diffuse.xyz * (1.0 / PI) + mat.specular.xyz * spec) * cos_i;
}

@vertex
fn vs_fullscreen(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let x = f32((index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(index & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}
