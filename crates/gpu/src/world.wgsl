// The frame as every renderer pass sees it: camera, lights, media, materials, and the pieces of
// the radiance model of crates/cpu (its crate documentation), mirrored in f32:
//
//   L = L_surface(P) T(O, P)
//     + Σ_lights Σ_pieces σs I ∫_piece p(cos α) V_S(X) T(S, X) T(O, X) / r(X)² dx
//     + Σ_pieces A T(O, X(x_a)) (1 − e^{−τ_piece})
//
// Media rule: a point belongs to the first listed bounded medium containing it, otherwise to
// the global medium (slot 0 of `media`, when `has_global`). Each medium is homogeneous or an
// exponential height fog (σt = kt ρ(X), σs = σs0 ρ(X), docs/math.md §12). T = e^{−τ} with τ the
// exact optical depth through this field, per RGB channel, for view and light paths: per media
// piece kt · length (homogeneous) or kt · column (height fog, `fog_column` in gamma.wgsl).
//
// Compiled after the scatter constant prelude and gamma.wgsl.

// MAX_MEDIA (slot 0 = global medium, then the bounded media), MAX_BREAKS (2 per bounded
// medium + the two ends) and FAR_FACTOR (background rays end at FAR_FACTOR (1 + |OS|), as in
// crates/cpu analytic) come from border.rs through the prelude.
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
    // evaluator: EVAL_GL16, EVAL_GL8 or EVAL_TAYLOR4 (GpuMethod::code)
    counts: vec4<u32>,
    // exact mode: capacity of the crossing-list pool (nodes), work counters wanted (0/1), 0, 0
    lists: vec4<u32>,
}

// Rust twin: `MediumGpu` in frame_data.rs.
struct MediumGpu {
    // extinction kt (xyz; at the base height for a height fog), scale height H (w; 0 for a
    // homogeneous medium)
    kt: vec4<f32>,
    // scattering σs (xyz; at the base height for a height fog), base height (w)
    sigma_s: vec4<f32>,
    // ambient radiance A (xyz), 0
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

// Whether the medium is an exponential height fog (its scale height is stored in kt.w).
fn is_fog(m: MediumGpu) -> bool {
    return m.kt.w > 0.0;
}

// kt · column of [x0, x1] of the ray origin + x dir (|dir| = 1) in medium `owner`, per channel:
// kt (x1 − x0) for a homogeneous medium, 0 for clear space.
fn medium_depth(owner: i32, origin: vec3<f32>, dir: vec3<f32>, x0: f32, x1: f32) -> vec3<f32> {
    if owner < 0 {
        return vec3<f32>(0.0);
    }
    let m = media[owner];
    if is_fog(m) {
        return m.kt.xyz * fog_column(m.sigma_s.w, m.kt.w, origin + x0 * dir, dir.y, x1 - x0);
    }
    return m.kt.xyz * (x1 - x0);
}

// Breakpoints in [s0, s1] of the line origin + s·dir against every bounded medium, sorted.
struct Breaks {
    count: u32,
    s: array<f32, MAX_BREAKS>,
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
    // With the global medium alone, one sub-interval [0, 1] (its owner is the same everywhere).
    let br = line_breaks(a, dir, 0.0, 1.0);
    var tau = vec3<f32>(0.0);
    for (var i = 0u; i + 1u < br.count; i++) {
        let s0 = br.s[i];
        let s1 = br.s[i + 1u];
        if s1 > s0 {
            let owner = owner_at(a + (0.5 * (s0 + s1)) * dir);
            // The length, or a height fog's column.
            var column = (s1 - s0) * len;
            if owner >= 0 && is_fog(media[owner]) {
                let m = media[owner];
                column = fog_column(m.sigma_s.w, m.kt.w, a + s0 * dir, dir.y / len, column);
            }
            tau += medium_kt(owner) * column;
        }
    }
    return tau;
}

// The media pieces of a view ray from the camera up to x_end, with the optical depth from the
// camera to each piece's start (crates/cpu world::view_pieces). Consecutive sub-intervals with
// the same owner are merged; clear space is left out.
struct Pieces {
    count: u32,
    x_a: array<f32, MAX_PIECES>,
    x_b: array<f32, MAX_PIECES>,
    owner: array<i32, MAX_PIECES>,
    tau_a: array<vec3<f32>, MAX_PIECES>,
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
        tau += medium_depth(owner, origin, dir, s0, s1);
    }
    p.tau_end = tau;
    return p;
}

// Σ_pieces A T(O, x_a) (1 − e^{−τ_piece}): the ambient fog of the view ray origin + x dir, τ_piece
// the piece's optical depth (kt (x_b − x_a) for a homogeneous medium).
fn ambient_fog(p: Pieces, origin: vec3<f32>, dir: vec3<f32>) -> vec3<f32> {
    var out = vec3<f32>(0.0);
    for (var i = 0u; i < p.count; i++) {
        let m = media[p.owner[i]];
        let depth = medium_depth(p.owner[i], origin, dir, p.x_a[i], p.x_b[i]);
        out += m.ambient.xyz * exp(-p.tau_a[i]) * one_minus_exp(-depth);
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

// The paper's Taylor-4 evaluation of piece i over [x_a, x_b] (frame.counts.w == EVAL_TAYLOR4), where its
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

// The in-scattered radiance of `light` over [x_a, x_b] of piece i of the ray:
// * a point light: σs I ∫ e p ρ T(S, X) T(O, X) / r² dx by Gauss–Legendre in the φ-form (16 or 8
//   nodes): dx / r² = dφ / h, nodes φ_k in [φ_b, φ_a], with the exact optical depth of every
//   light path. `band`: a soft spot's band, where the emission factor e is evaluated at every
//   node (crates/cpu analytic `gl_phi`); elsewhere e = 1 and, with the Taylor-4 evaluator,
//   `inscatter_taylor4` is used where the paper's assumptions hold (homogeneous pieces only);
// * the sun (crates/cpu sun.rs): σs E p(−t·ω) ∫ ρ T_sun(X) T(O, X) dx, the phase angle constant
//   along the ray; in closed form when the global medium is the only one (`inscatter_sun_closed`),
//   otherwise by Gauss–Legendre in x with the exact optical depth toward the sun at every node:
//   on four panels growing by 4× in a homogeneous piece (cut where its slowest channel has
//   decayed by e^{−50}).
// A height-fog piece (ρ = e^{−(X_y − base)/H}, docs/math.md §12; ρ = 1 otherwise) is first cut
// into the parts of `fog_plan` (gamma.wgsl), one rule on each (16 nodes under Taylor-4, which has
// no height form), with τ(O, X) = τ at the piece's start + kt · column from it and each node's
// value exp(ln ρ − τ_o − τ_s), so that an overflowing ρ makes no NaN.
//
// One node loop serves every case: the driver inlines every call site, and lavapipe's compile
// time grows with each copy of optical_depth and sun_optical_depth.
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
    let m = media[p.owner[i]];
    let fog = is_fog(m);
    let sun = is_directional(light);
    let global_only = frame.counts.y <= 1u;
    if sun && global_only {
        return inscatter_sun_closed(p, i, x_a, x_b, origin, dir, light);
    }
    if !sun && !fog && frame.counts.w == EVAL_TAYLOR4 && !band {
        let t = inscatter_taylor4(p, i, x_a, x_b, origin, dir, light);
        if t.used {
            return t.value;
        }
    }
    let kt = m.kt.xyz;
    // A point light's position S, or the sun's travel direction t.
    let s_pos = light.position.xyz;
    var d = 0.0;
    var h = 1.0;
    if !sun {
        let v = s_pos - origin;
        d = dot(v, dir);
        h = length(cross(v, dir));
    }
    // The parts: a height fog's plan; four panels for the sun in a homogeneous piece (their
    // bounds below); the whole of [x_a, x_b] for a point light in a homogeneous piece.
    var parts: FogParts;
    parts.count = 0u;
    var b_sun = x_b;
    if fog {
        // The plan's tail follows the least extinguishing channel that scatters, its column
        // parts the most extinguishing one.
        var kt_min = INFINITE_LENGTH;
        var kt_max = 0.0;
        for (var c = 0; c < 3; c++) {
            if m.sigma_s[c] > 0.0 && kt[c] > 0.0 {
                kt_min = min(kt_min, kt[c]);
            }
            kt_max = max(kt_max, kt[c]);
        }
        if kt_min >= INFINITE_LENGTH {
            return vec3<f32>(0.0);
        }
        parts = fog_plan(m.sigma_s.w, m.kt.w, kt_min, kt_max, origin, dir, x_a, x_b, !sun, d,
            max(h, H_MIN));
    } else if sun {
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
        b_sun = min(x_b, x_a + 50.0 / kmin);
        parts.count = 5u;
    } else {
        parts.count = 2u;
        parts.x[0] = x_a;
        parts.x[1] = x_b;
    }
    // τ(O, X) = tau_piece + kt x in a homogeneous piece.
    let tau_piece = p.tau_a[i] - kt * p.x_a[i];
    let piece_start = origin + p.x_a[i] * dir;
    let n = select(16u, 8u, frame.counts.w == EVAL_GL8);
    var nodes16 = GL16_NODES;
    var weights16 = GL16_WEIGHTS;
    var nodes8 = GL8_NODES;
    var weights8 = GL8_WEIGHTS;
    var out = vec3<f32>(0.0);
    // The sun's panels in a homogeneous piece: 1, 4, 16, 64 / 85 of it, short ones where the
    // faster channels decay, long ones for the slowest.
    var lo = x_a;
    var len = (b_sun - x_a) / 85.0;
    for (var j = 0u; j + 1u < parts.count; j++) {
        let pa = parts.x[j];
        let pb = parts.x[j + 1u];
        var s: Seg;
        var half: f32;
        var mid = 0.0;
        if !sun {
            s = seg_from_dh(0.0, d, h, pa, pb);
            half = 0.5 * s.delta;
        } else if fog {
            mid = 0.5 * (pa + pb);
            half = 0.5 * (pb - pa);
        } else {
            mid = lo + 0.5 * len;
            half = 0.5 * len;
            lo += len;
            len *= 4.0;
        }
        if !(half > 0.0) {
            continue;
        }
        var sum = vec3<f32>(0.0);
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
            var x: f32;
            var wt: f32;
            var phi = 0.0;
            var sh = 1.0;
            if sun {
                x = mid + half * xk;
                wt = wk * half;
            } else {
                let node = phi_node(s, m.phase, half, xk);
                phi = node.phi;
                sh = node.sh;
                x = phi_node_x(s, node);
                if fog {
                    x = clamp(x, pa, pb);
                }
                var emission = 1.0;
                if band {
                    emission = spot_falloff(light, origin + x * dir);
                }
                wt = (wk * emission) * phase_w(m.phase, node.w, node.w_bar);
            }
            let q = origin + x * dir;
            var tau_s = vec3<f32>(0.0);
            if sun {
                tau_s = sun_optical_depth(q, -s_pos);
            } else if fog || !global_only {
                tau_s = optical_depth(q, s_pos);
            }
            var value: vec3<f32>;
            if fog {
                let tau_o = p.tau_a[i]
                    + kt * fog_column(m.sigma_s.w, m.kt.w, piece_start, dir.y, x - p.x_a[i]);
                value = exp(fog_log_density(m.sigma_s.w, m.kt.w, q) - tau_o - tau_s);
            } else if !sun && global_only {
                // x + r = d + h cot(φ/2) (docs/math.md §3).
                value = exp(-(kt * (s.d + s.h * (cos_acc(0.5 * phi) / sh))));
            } else {
                value = exp(-(tau_piece + kt * x + tau_s));
            }
            if sun {
                out += wt * value;
            } else {
                sum += wt * value;
            }
        }
        if !sun {
            out += half * sum / s.h;
        }
    }
    if sun {
        // w = (1 + cos α)/2 = |ω − t|²/4 and w̄ = |ω + t|²/4 keep the forward peak precise.
        let t = s_pos;
        let ph = phase_w(m.phase, 0.25 * dot(dir - t, dir - t), 0.25 * dot(dir + t, dir + t));
        return m.sigma_s.xyz * light.intensity.xyz * (ph * out);
    }
    return m.sigma_s.xyz * light.intensity.xyz * out;
}

// Whether `light` is a directional light (the sun): LightGpu.position = (t, 0).
fn is_directional(light: LightGpu) -> bool {
    return light.position.w == 0.0;
}

// The optical depth of the path from `a` toward a light at infinity in the unit direction
// `toward`: the bounded media it crosses, and the global medium only when it is a height fog
// (its column toward the sun is finite, ρ(X) H / t_y for t_y > 0, FOG_OPAQUE for a sun at or
// below the horizon); a homogeneous global medium does not attenuate the sun's path
// (docs/scene-format.md; crates/cpu media::sun_optical_depth).
fn sun_optical_depth(a: vec3<f32>, toward: vec3<f32>) -> vec3<f32> {
    let global_fog = frame.counts.z == 1u && is_fog(media[0]);
    if frame.counts.y <= 1u && !global_fog {
        return vec3<f32>(0.0);
    }
    let br = line_breaks(a, toward, 0.0, INFINITE_LENGTH);
    var tau = vec3<f32>(0.0);
    for (var i = 0u; i + 1u < br.count; i++) {
        let s0 = br.s[i];
        let s1 = br.s[i + 1u];
        if !(s1 > s0) {
            continue;
        }
        // The owner of the sub-interval: bounded media on finite ones; the global fog on any,
        // the unbounded last one (beyond every bounded medium) included.
        var owner = -1;
        if s1 < INFINITE_LENGTH {
            owner = owner_at(a + (0.5 * (s0 + s1)) * toward);
        } else if global_fog && owner_at(a + (s0 + 1.0) * toward) == 0 {
            owner = 0;
        }
        if owner > 0 || (owner == 0 && global_fog) {
            tau += medium_depth(owner, a, toward, s0, s1);
        }
    }
    return tau;
}

// ∫_a^b ρ e^{−τ(O, X) − τ_sun(X)} dx for a global height fog with nothing else on the sun's paths,
// in closed form (scatter height::sun_height_closed): along the ray d(τ + τ_sun)/dx = c ρ with
// c = kt (1 − ω_y / t_up), so with T(a) = e^{−τ(O, X(a)) − τ_sun(X(a))}, the column C(a, b) and
// ΔE = c C, the integral is T(a) C (1 − e^{−ΔE})/ΔE (T(a)/c for an infinite column, which is
// then level or descending, c > 0). ln_t_a = ln T(a); computed without overflow for ΔE < 0
// (T(a) e^{−ΔE} = T(b) ≤ 1).
fn sun_fog_closed(kt: f32, ln_t_a: f32, column: f32, dir_y: f32, t_up: f32) -> f32 {
    if !(column > 0.0) || !(t_up > 0.0) {
        return 0.0;
    }
    let c = kt * (1.0 - dir_y / t_up);
    let de = c * column;
    if de >= -0.5 {
        // fog_factor's series covers −0.5 ≤ ΔE < 0.5.
        return exp(ln_t_a) * column * fog_factor(de);
    }
    return column / -de * (exp(ln_t_a - de) - exp(ln_t_a));
}

// σs E p(−t·ω) ∫_{x_a}^{x_b} T_sun(X) T(O, X) dx over part of piece i of the ray when the global
// medium is the only one (frame.counts.y ≤ 1), in closed form: homogeneous, T_sun = 1 and the
// integral is e^{−τ(O, X(x_a))} (1 − e^{−kt (x_b − x_a)}) / kt; a height fog, `sun_fog_closed`
// with T_sun(X(x_a)) = e^{−kt ρ H / t_up}.
fn inscatter_sun_closed(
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
    var integral = vec3<f32>(0.0);
    if is_fog(m) {
        let base = m.sigma_s.w;
        let scale = m.kt.w;
        let xa_p = origin + x_a * dir;
        // τ(O, X(x_a)) + τ_sun(X(x_a)), the column toward the sun ρ H / t_up (a sun at or
        // below the horizon gives 0 below).
        let sun_column = exp(min(fog_log_density(base, scale, xa_p) - log(max(-t.y, 1e-30) / scale),
            FOG_LN_OPAQUE));
        let tau = p.tau_a[i] + kt * fog_column(base, scale, origin + p.x_a[i] * dir, dir.y,
            x_a - p.x_a[i]) + kt * sun_column;
        let column = fog_column(base, scale, xa_p, dir.y, x_b - x_a);
        for (var c = 0; c < 3; c++) {
            integral[c] = sun_fog_closed(kt[c], -tau[c], column, dir.y, -t.y);
        }
    } else {
        // τ(O, X) = tau_piece + kt x.
        let tau_piece = p.tau_a[i] - kt * p.x_a[i];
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
// (v·a)² = cos² |v|², v = c + y dir, with c = origin + x0 dir − S measured from the line's
// closest point to S (x = x0 + y), by the cancellation-free quadratic formula, front nappe only
// (v·a > 0). From the camera, |c| would be the distance to the light: for a line passing
// millimetres from S, b'² − AC then cancels below f32's spacing at b'² and the crossings are
// lost (bunny-fog's pixel on its spot). Returns the count and up to two ascending distances.
struct ConeCuts {
    count: u32,
    x: array<f32, 4>,
}

fn add_cone_crossings(cuts: ptr<function, ConeCuts>, light: LightGpu, cos_angle: f32, origin: vec3<f32>, dir: vec3<f32>) {
    if !(cos_angle > 0.0 && cos_angle <= 1.0) {
        return;
    }
    let axis = light.spot_axis.xyz;
    let to_light = light.position.xyz - origin;
    let x0 = dot(to_light, dir) / dot(dir, dir);
    let c = x0 * dir - to_light;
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
        let y = roots[j];
        if abs(y) < INFINITE_LENGTH && cv + y * dv > 0.0 && (*cuts).count < 4u {
            (*cuts).x[(*cuts).count] = x0 + y;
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
