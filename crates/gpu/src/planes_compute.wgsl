// Stage 5, compute mode: the analytic CPU renderer's method (crates/cpu analytic.rs) as compute
// passes, after the raster depth pre-pass. No stencil, no per-pixel lists, no atomic per
// crossing:
//   0. cs_tile_depth: one workgroup per 16 × 16 screen tile finds the farthest visible point
//      of its pixels;
//   1. cs_bin_count: one thread per flip surface (shadow plane or front cap of an undrawn
//      caster, all lights) finds the 16 × 16 screen tiles its footprint may cover and counts
//      itself into each (one atomic per tile–surface pair), except the tiles whose farthest
//      visible point is nearer than any crossing of their pixel rays with the surface's plane
//      (none of them can cross it in front of its visible point);
//   2. cs_scan: one workgroup turns the per-tile counts into list offsets;
//   3. cs_bin_fill: the same footprint walk writes each surface's index into its tiles' lists;
//   4. cs_shade: one workgroup per tile and one thread per pixel (all threads of a workgroup
//      read the same list). Per light each thread intersects its primary ray with its tile's
//      surfaces exactly (the watertight edge predicates of geometry::shadow::CameraFlip), keeps
//      the crossings in front of the visible point P, sorts them, and walks the shadow count
//      from the camera's exact count (computed on the CPU) out to P, collecting the lit
//      intervals (count 0). Γ is integrated over each lit interval directly, so it is evaluated
//      only between lit↔shadowed transitions, once per lit interval; the count at P decides
//      the surface's shadow, so surface and volumetric shadows come from the same crossings.
//      The pass also adds the ambient fog and writes the pixel's radiance once.
// Compiled after the scatter prelude, gamma.wgsl, world.wgsl and passes.wgsl; the radiance
// target's format replaces RADIANCE_FORMAT.

// TILE and MAX_CROSSINGS (crossings kept per pixel and light; more are counted in work[2], the
// walk then misses some) come from border.rs through the prelude.
// Lit intervals of a walk: at most one per two crossings, plus one.
const MAX_LIT: u32 = MAX_CROSSINGS / 2u + 1u;
// Header of `work`: [0] tile–surface pairs, [1] pairs dropped (list capacity), [2] pixel-light
// walks with more than MAX_CROSSINGS crossings, [3] walks whose count went below 0 where the
// arithmetic is to blame (inconsistent), [4] walks whose count went below 0 at the shadow
// plane of a caster edge that the ray passes within RASTER_EDGE of (the raster's coverage of
// the caster decided the visible point, see cs_shade).
// The walk's count point stands this fraction of |OP| in front of P (crates/cpu analytic's
// count point, scaled to f32: P's distance and the crossings carry ~1e-7 relative rounding,
// and grazing incidence multiplies it). Measured on complex at 256 × 192 against the CPU
// renderer: 1e-5 dropped a real crossing just in front of one pixel's P (relative RMSE 2.1e-3,
// 76% of it that pixel), 2e-6 gives 1.0e-3, as the exact mode.
const COUNT_BACKOFF: f32 = 2.0e-6;
// Crossings whose distances agree to this fraction are taken as simultaneous where their order
// matters: a walk that would go below 0 at a leaving crossing takes an entering one within it
// first. The two crossings of planes that fold back at a shared line are at the same point to
// within the f32 rounding of x = n_dot/(n·d) (about 10⁻⁷ relative each, more at grazing
// incidence), and in exact arithmetic the count cannot go below 0, so only an order that
// rounding swapped is changed. valley-fog at 1280 × 720 has such a pair at equal f32 distances.
// docs/math.md §5b.
const TIE: f32 = 1.0e-5;
// A ray that passes this close (pixels) to a shadow plane's caster edge A → B, as seen from the
// camera, is one whose hit or miss of the caster the rasterizer decides: Vulkan and WebGPU
// guarantee 4 bits of sub-pixel precision (1/16 pixel), and the depth pre-pass's coverage
// there need not be the exact geometry's.
const RASTER_EDGE: f32 = 0.0625;

// Rust twin: `ComputeParams` in planes_compute.rs.
struct ComputeParams {
    // tiles across, tiles down, tiles per light (across × down), flip surfaces (all lights)
    tiles: vec4<u32>,
    // capacity of the tile lists (entries), per-pixel work counters wanted (0/1), lights, 0
    lists: vec4<u32>,
    // binning: clip half-slopes tan(fov/2)·aspect and tan(fov/2), grown by the guard band
    // (x, y); the true ones (z, w)
    clip: vec4<f32>,
    // binning margin in pixels (x), 0, 0, 0
    margin: vec4<f32>,
}

// Rust twin: `SurfaceGpu` in frame_data.rs.
struct Surface {
    // normal n, unnormalised (xyz), and n_dot (w): the crossing is at x = n_dot / (n·d)
    n: vec4<f32>,
    // edge vectors of the predicates e_k·d; e[0].w = 1 for a shadow plane's quad, 0 for a
    // cap triangle
    e: array<vec4<f32>, 3>,
    // corners relative to O (X − w·O, w), in polygon order
    polygon: array<vec4<f32>, 4>,
    // light index, number of corners, 0, 0
    info: vec4<u32>,
}

// The part of a surface the per-pixel test reads.
struct SurfaceTest {
    n: vec4<f32>,
    e0: vec4<f32>,
    e1: vec4<f32>,
    e2: vec4<f32>,
}

@group(2) @binding(0) var<uniform> params: ComputeParams;
@group(2) @binding(1) var<storage, read> surfaces: array<Surface>;
// [0, M): per-tile counts (M = lights × tiles per light), then reused as fill cursors;
// [M, 2M]: list offsets (exclusive scan; [2M] = total); [2M + 1, 2M + 1 + T): per tile (T
// tiles, the same for every light), the bits of the largest distance |OP| of its pixels'
// visible points (+∞ where a pixel sees the background), which the binning culls by.
@group(2) @binding(2) var<storage, read_write> bins: array<atomic<u32>>;
@group(2) @binding(3) var<storage, read_write> entries: array<u32>;
// WORK_HEADER counters, then per pixel (when params.lists.y = 1): surfaces tested, crossings
// in front of P, Γ evaluations (sums over lights).
@group(2) @binding(4) var<storage, read_write> work: array<atomic<u32>>;
@group(2) @binding(5) var radiance: texture_storage_2d<RADIANCE_FORMAT, write>;

// ---- binning --------------------------------------------------------------------------------

struct Footprint {
    // projected, clipped polygon in pixels (x right, y down)
    points: array<vec2<f32>, 8>,
    count: u32,
    // the surface reaches the camera's position: it may cover every tile
    everywhere: bool,
}

// The surface's corners in view coordinates (x right, y up, z forward), clipped to the view
// frustum grown by the guard band (Sutherland–Hodgman on the four side planes, which also
// keep z ≥ 0; exact through corners at infinity, since X − w·O is linear in the homogeneous
// point), then projected to pixels. The side planes bound every kept corner, so the polygon
// is finite; a corner at z = 0 is the camera itself.
fn footprint(s: Surface) -> Footprint {
    var out: Footprint;
    out.count = 0u;
    out.everywhere = false;
    var poly: array<vec3<f32>, 8>;
    var n = s.info.y;
    let r = frame.right.xyz;
    let u = frame.up.xyz;
    let f = frame.forward.xyz;
    for (var k = 0u; k < n; k++) {
        let q = s.polygon[k].xyz;
        poly[k] = vec3<f32>(dot(q, r), dot(q, u), dot(q, f));
    }
    let a = params.clip.x;
    let b = params.clip.y;
    for (var plane = 0u; plane < 4u; plane++) {
        var clipped: array<vec3<f32>, 8>;
        var m = 0u;
        for (var k = 0u; k < n; k++) {
            let p = poly[k];
            let q = poly[(k + 1u) % n];
            let dp = side_distance(p, plane, a, b);
            let dq = side_distance(q, plane, a, b);
            if dp >= 0.0 && m < 8u {
                clipped[m] = p;
                m++;
            }
            if (dp >= 0.0) != (dq >= 0.0) && m < 8u {
                clipped[m] = p + (dp / (dp - dq)) * (q - p);
                m++;
            }
        }
        poly = clipped;
        n = m;
        if n == 0u {
            return out;
        }
    }
    let width = frame.up.w;
    let height = frame.forward.w;
    for (var k = 0u; k < n; k++) {
        let p = poly[k];
        if !(p.z > 0.0) {
            out.everywhere = true;
            return out;
        }
        let ndc = vec2<f32>(p.x / (p.z * params.clip.z), p.y / (p.z * params.clip.w));
        out.points[k] = vec2<f32>((ndc.x + 1.0) * 0.5 * width, (1.0 - ndc.y) * 0.5 * height);
    }
    out.count = n;
    return out;
}

// Signed distance (≥ 0 inside) of a view-space point from side plane `plane` of the frustum
// with half-slopes a (x) and b (y).
fn side_distance(p: vec3<f32>, plane: u32, a: f32, b: f32) -> f32 {
    switch plane {
        case 0u: { return a * p.z - p.x; }
        case 1u: { return a * p.z + p.x; }
        case 2u: { return b * p.z - p.y; }
        default: { return b * p.z + p.y; }
    }
}

// The x-extent (pixels) of the footprint's polygon within the band y0 ≤ y ≤ y1: its corners in
// the band and its edges' crossings with the band's two lines. Empty: x > y.
fn band_extent(fp: Footprint, y0: f32, y1: f32) -> vec2<f32> {
    var lo = 1.0e30;
    var hi = -1.0e30;
    let n = fp.count;
    for (var k = 0u; k < n; k++) {
        let p = fp.points[k];
        let q = fp.points[(k + 1u) % n];
        if p.y >= y0 && p.y <= y1 {
            lo = min(lo, p.x);
            hi = max(hi, p.x);
        }
        for (var side = 0u; side < 2u; side++) {
            let y = select(y1, y0, side == 0u);
            if (p.y - y) * (q.y - y) < 0.0 {
                let x = p.x + (y - p.y) / (q.y - p.y) * (q.x - p.x);
                lo = min(lo, x);
                hi = max(hi, x);
            }
        }
    }
    return vec2<f32>(lo, hi);
}

// Where the tiles' largest visible distances start in `bins`.
fn tile_depth_base() -> u32 {
    return 2u * params.tiles.z * params.lists.z + 1u;
}

var<workgroup> tile_far: atomic<u32>;

// The largest distance |OP| of the tile's visible points, +∞ if one of its pixels sees the
// background (as f32 bits: non-negative floats order as their bits).
@compute @workgroup_size(TILE, TILE)
fn cs_tile_depth(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    if lid == 0u {
        atomicStore(&tile_far, 0u);
    }
    workgroupBarrier();
    if gid.x < u32(frame.up.w) && gid.y < u32(frame.forward.w) {
        let x_end = textureLoad(gbuffer_position, vec2<i32>(gid.xy), 0).w;
        var bits = 0x7f800000u;
        if x_end >= 0.0 {
            bits = bitcast<u32>(x_end);
        }
        atomicMax(&tile_far, bits);
    }
    workgroupBarrier();
    if lid == 0u {
        atomicStore(&bins[tile_depth_base() + wid.y * params.tiles.x + wid.x], atomicLoad(&tile_far));
    }
}

// A lower bound on the distance x of the crossing of the surface's plane by any pixel ray of
// tile (tx, ty). The ray through a point (u, v) of the image plane at distance 1 is
// D = f + u·r + v·up, and x = n_dot / (n·D/|D|). n·D is linear in (u, v), so |n·D| is largest
// at a corner of the tile's rectangle (of which every pixel centre is inside), and |D| ≥ the
// smallest √(1 + u² + v²) over the rectangle. `k` holds n·f, n·r·sx and n·up·sy. The
// denominator carries 10⁻⁵ |n| for the f32 rounding of the pixel's n·d (about 10⁻⁷ |n|), and
// the result loses 10⁻⁴ of itself for that of its own and the pixel's x. Infinite (cull) only
// where no ray of the tile meets the plane.
fn tile_reach(k: vec3<f32>, n_dot: f32, n_len: f32, tx: u32, ty: u32) -> f32 {
    let width = frame.up.w;
    let height = frame.forward.w;
    let tile = f32(TILE);
    let x0 = 2.0 * f32(tx) * tile / width - 1.0;
    let x1 = 2.0 * f32(tx + 1u) * tile / width - 1.0;
    let y0 = 1.0 - 2.0 * f32(ty + 1u) * tile / height;
    let y1 = 1.0 - 2.0 * f32(ty) * tile / height;
    let c00 = abs(k.x + x0 * k.y + y0 * k.z);
    let c10 = abs(k.x + x1 * k.y + y0 * k.z);
    let c01 = abs(k.x + x0 * k.y + y1 * k.z);
    let c11 = abs(k.x + x1 * k.y + y1 * k.z);
    let most = max(max(c00, c10), max(c01, c11));
    let u = clamp(0.0, x0, x1) * params.clip.z;
    let v = clamp(0.0, y0, y1) * params.clip.w;
    let least = sqrt(1.0 + u * u + v * v);
    return (1.0 - 1.0e-4) * n_dot / (most / least + 1.0e-5 * n_len);
}

// The distance from O (the origin of the surface's corners) to the point p + t·q, t ≥ 0 (a ray;
// t ≤ 1 too for a segment), less 10⁻⁵ |p| for its f32 rounding.
fn piece_distance(p: vec3<f32>, q: vec3<f32>, segment: bool) -> f32 {
    let qq = dot(q, q);
    var t = 0.0;
    if qq > 0.0 {
        t = max(-dot(p, q) / qq, 0.0);
        if segment {
            t = min(t, 1.0);
        }
    }
    return length(p + t * q) - 1.0e-5 * length(p);
}

// A lower bound on the distance from O of every point of the surface (a convex polygon whose
// corners at infinity are directions): the distance of its plane where O's foot on the plane
// is inside the polygon (the ray from O along the normal crosses it), else of its boundary:
// the finite edges, and the rays from a finite corner toward a corner at infinity (an edge
// between two corners at infinity is at infinity). Less 10⁻⁴ of itself for f32 rounding.
// n_len: |n|.
fn surface_distance(s: Surface, test: SurfaceTest, n_len: f32) -> f32 {
    let n = s.n.xyz;
    if !(n_len > 0.0) {
        return 0.0;
    }
    let plane = abs(s.n.w) / n_len;
    if crossing(test, sign(s.n.w) * n / n_len) != 0.0 {
        return (1.0 - 1.0e-4) * plane;
    }
    var least = 1.0e30;
    let count = s.info.y;
    for (var k = 0u; k < count; k++) {
        let a = s.polygon[k];
        let b = s.polygon[(k + 1u) % count];
        if a.w > 0.5 && b.w > 0.5 {
            least = min(least, piece_distance(a.xyz, b.xyz - a.xyz, true));
        } else if a.w > 0.5 {
            least = min(least, piece_distance(a.xyz, b.xyz, false));
        } else if b.w > 0.5 {
            least = min(least, piece_distance(b.xyz, a.xyz, false));
        }
    }
    return (1.0 - 1.0e-4) * max(least, plane);
}

// Counts (fill = false) or lists (fill = true) surface `index` in every tile its footprint,
// grown by the margin, may cover: conservative (a tile may list a surface that misses it, never
// miss one that a pixel ray of it crosses in front of its visible point). A tile whose
// farthest visible point is nearer than the surface (surface_distance), or than every
// crossing of its rays with the surface's plane (tile_reach), is skipped: no crossing of its
// rays with the surface is in front of any of its visible points. The same
// arithmetic runs in both passes, so the fill writes exactly the entries the count made room
// for.
fn bin_surface(index: u32, fill: bool) {
    let s = surfaces[index];
    let fp = footprint(s);
    if fp.count == 0u && !fp.everywhere {
        return;
    }
    let n = s.n.xyz;
    let k = vec3<f32>(dot(n, frame.forward.xyz), dot(n, frame.right.xyz) * params.clip.z,
        dot(n, frame.up.xyz) * params.clip.w);
    let n_dot = abs(s.n.w);
    let n_len = length(n);
    let depths = tile_depth_base();
    let near = surface_distance(s, SurfaceTest(s.n, s.e[0], s.e[1], s.e[2]), n_len);
    let tx_n = params.tiles.x;
    let ty_n = params.tiles.y;
    let base = s.info.x * params.tiles.z;
    let margin = params.margin.x;
    let tile = f32(TILE);
    var ty0 = 0u;
    var ty1 = ty_n - 1u;
    if !fp.everywhere {
        var ylo = 1.0e30;
        var yhi = -1.0e30;
        for (var k = 0u; k < fp.count; k++) {
            ylo = min(ylo, fp.points[k].y);
            yhi = max(yhi, fp.points[k].y);
        }
        let a = floor((ylo - margin) / tile);
        let b = floor((yhi + margin) / tile);
        if b < 0.0 || a > f32(ty_n - 1u) {
            return;
        }
        ty0 = u32(max(a, 0.0));
        ty1 = u32(min(b, f32(ty_n - 1u)));
    }
    for (var ty = ty0; ty <= ty1; ty++) {
        var tx0 = 0u;
        var tx1 = tx_n - 1u;
        if !fp.everywhere {
            let ext = band_extent(fp, f32(ty) * tile - margin, f32(ty + 1u) * tile + margin);
            if ext.x > ext.y {
                continue;
            }
            let a = floor((ext.x - margin) / tile);
            let b = floor((ext.y + margin) / tile);
            if b < 0.0 || a > f32(tx_n - 1u) {
                continue;
            }
            tx0 = u32(max(a, 0.0));
            tx1 = u32(min(b, f32(tx_n - 1u)));
        }
        for (var tx = tx0; tx <= tx1; tx++) {
            let far = bitcast<f32>(atomicLoad(&bins[depths + ty * tx_n + tx]));
            if far < INFINITE_LENGTH && max(near, tile_reach(k, n_dot, n_len, tx, ty)) > far {
                continue;
            }
            let slot = base + ty * tx_n + tx;
            if fill {
                let m = params.tiles.z * params.lists.z;
                let k = atomicLoad(&bins[m + slot]) + atomicAdd(&bins[slot], 1u);
                if k < params.lists.x {
                    entries[k] = index;
                } else {
                    atomicAdd(&work[1], 1u);
                }
            } else {
                atomicAdd(&bins[slot], 1u);
            }
        }
    }
}

@compute @workgroup_size(BIN_GROUP)
fn cs_bin_count(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x < params.tiles.w {
        bin_surface(id.x, false);
    }
}

@compute @workgroup_size(BIN_GROUP)
fn cs_bin_fill(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x < params.tiles.w {
        bin_surface(id.x, true);
    }
}

var<workgroup> partial: array<u32, 256>;

// Exclusive prefix sum of the M per-tile counts into bins[M..2M], the total into bins[2M] and
// work[0]; the counts are reset to 0 for the fill's cursors. One workgroup: each thread sums a
// contiguous chunk, the 256 chunk sums are scanned in workgroup memory, then each chunk is
// written.
@compute @workgroup_size(256)
fn cs_scan(@builtin(local_invocation_index) lid: u32) {
    let m = params.tiles.z * params.lists.z;
    let chunk = (m + 255u) / 256u;
    let start = min(lid * chunk, m);
    let end = min(start + chunk, m);
    var sum = 0u;
    for (var i = start; i < end; i++) {
        sum += atomicLoad(&bins[i]);
    }
    partial[lid] = sum;
    workgroupBarrier();
    for (var step = 1u; step < 256u; step = step << 1u) {
        var v = partial[lid];
        if lid >= step {
            v += partial[lid - step];
        }
        workgroupBarrier();
        partial[lid] = v;
        workgroupBarrier();
    }
    var offset = partial[lid] - sum;
    for (var i = start; i < end; i++) {
        let c = atomicLoad(&bins[i]);
        atomicStore(&bins[m + i], offset);
        atomicStore(&bins[i], 0u);
        offset += c;
    }
    if lid == 255u {
        atomicStore(&bins[2u * m], partial[255]);
        atomicStore(&work[0], partial[255]);
    }
}

// ---- per pixel ------------------------------------------------------------------------------

// geometry::shadow::edge_side in f32: the Plücker product p = e·d of an edge line with the ray,
// or where it is 0 (the ray meets the line) the sign of e's first non-zero coordinate, so that
// every surface on the line (holding e or −e, exactly: rounding is symmetric) decides the ray
// as it decides one turned by the same infinitesimal.
fn edge_side(e: vec3<f32>, d: vec3<f32>) -> f32 {
    let p = dot(e, d);
    if p != 0.0 {
        return p;
    }
    if e.x != 0.0 {
        return sign(e.x);
    }
    if e.y != 0.0 {
        return sign(e.y);
    }
    return sign(e.z);
}

// The signed crossing distance of the ray O + x·d with surface `s`: +x where it enters shadow
// (walking away from the camera), −x where it leaves, 0 for none (x > 0 for a crossing).
// geometry::shadow::CameraFlip::crossing in f32: inside a quad's wedge and beyond its line
// A → B (e2), or inside a triangle's three edges.
fn crossing(s: SurfaceTest, d: vec3<f32>) -> f32 {
    let nd = dot(s.n.xyz, d);
    if nd == 0.0 {
        return 0.0;
    }
    let sigma = sign(nd);
    let a = sigma * edge_side(s.e0.xyz, d);
    let b = sigma * edge_side(s.e1.xyz, d);
    let c = sigma * edge_side(s.e2.xyz, d);
    let quad = s.e0.w > 0.5;
    let inside = a > 0.0 && b > 0.0 && select(c > 0.0, (c < 0.0), quad);
    let x = s.n.w / nd;
    if !inside || !(x > 0.0) || x > 3.0e38 {
        return 0.0;
    }
    return select(x, -x, nd > 0.0);
}

// Why a walk went below 0 at the leaving crossing `x` (signed) of its ray `d`: 1 where a
// surface of the tile list `range` that gives that crossing is a shadow plane whose caster edge
// A → B the ray passes within RASTER_EDGE pixels of (seen from O; the line's vector e2 is
// (A − O) × (B − O), so |e2·d| / |e2| is the sine of the angle between the ray and the plane
// through O and the edge). Such a ray grazes its caster: where the exact geometry has it enter
// the caster through its light-facing side (into the shadow volume, whose front cap is the drawn
// caster itself and no flip surface) and leave through the plane, the depth pre-pass may have
// found no hit on it, so the walk sees the leaving without the entering; clamping the count at
// 0 is then the raster's answer (the ray missed the caster). 2 otherwise: the crossings and the
// camera's count disagree. Runs only for walks that went below 0.
fn below_zero_cause(range: vec2<u32>, d: vec3<f32>, x: f32) -> u32 {
    let pixel_angle = 2.0 * params.clip.w / frame.forward.w;
    for (var k = range.x; k < range.y; k++) {
        let i = entries[k];
        let e = surfaces[i].e;
        // The same crossing (to rounding: this call site may be compiled apart from the
        // walk's) of a shadow plane's quad, near its edge.
        let c = crossing(SurfaceTest(surfaces[i].n, e[0], e[1], e[2]), d);
        if c * x > 0.0 && abs(c - x) <= 1.0e-6 * abs(x) && e[0].w > 0.5
            && abs(dot(e[2].xyz, d)) <= RASTER_EDGE * pixel_angle * length(e[2].xyz) {
            return 1u;
        }
    }
    return 2u;
}

@compute @workgroup_size(TILE, TILE)
fn cs_shade(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let width = u32(frame.up.w);
    let height = u32(frame.forward.w);
    let inside = gid.x < width && gid.y < height;
    let texel = vec2<i32>(min(gid.xy, vec2<u32>(width - 1u, height - 1u)));
    let pixel = vec2<f32>(texel) + vec2<f32>(0.5);
    let o = camera_pos();
    var total = primary_fog(pixel, textureLoad(gbuffer_position, texel, 0));
    let tile = wid.y * params.tiles.x + wid.x;
    let m = params.tiles.z * params.lists.z;
    var tested = 0u;
    var found_total = 0u;
    var gammas = 0u;
    for (var li = 0u; li < frame.counts.x; li++) {
        let light = lights[li];
        let s = view_sample(pixel, light);
        var x_count = s.x_end;
        if !s.background {
            x_count = s.x_end * (1.0 - COUNT_BACKOFF);
        }
        let slot = li * params.tiles.z + tile;
        let cap = params.lists.x;
        let first = min(atomicLoad(&bins[m + slot]), cap);
        let last = min(atomicLoad(&bins[m + slot + 1u]), cap);
        let range = vec2<u32>(first, last);
        // Crossings in front of the count point, signed (+x entering shadow, −x leaving).
        var xs: array<f32, MAX_CROSSINGS>;
        var n = 0u;
        var found = 0u;
        if inside {
            for (var k = first; k < last; k++) {
                // Only the test's four vectors (a whole-struct load would read the polygon too).
                let i = entries[k];
                let e = surfaces[i].e;
                let x = crossing(SurfaceTest(surfaces[i].n, e[0], e[1], e[2]), s.dir);
                if x != 0.0 && abs(x) < x_count {
                    found++;
                    if n < MAX_CROSSINGS {
                        xs[n] = x;
                        n++;
                    }
                }
            }
        }
        tested += range.y - range.x;
        found_total += found;
        if inside {
            if found > MAX_CROSSINGS {
                atomicAdd(&work[2], 1u);
            }
            // Insertion sort by distance, entering before leaving at equal distances.
            for (var i = 1u; i < n; i++) {
                let v = xs[i];
                var j = i;
                while j > 0u && (abs(xs[j - 1u]) > abs(v)
                    || (abs(xs[j - 1u]) == abs(v) && xs[j - 1u] < 0.0 && v > 0.0)) {
                    xs[j] = xs[j - 1u];
                    j--;
                }
                xs[j] = v;
            }
            // Walk from the camera's count to P, collecting the lit intervals (count 0);
            // the count at P decides the surface's shadow.
            var lit_a: array<f32, MAX_LIT>;
            var lit_b: array<f32, MAX_LIT>;
            var lit = 0u;
            var count = i32(light.shadow.x);
            var start = 0.0;
            var x = 0.0;
            // 0: none; 1: the count went below 0 at the plane of a caster edge the ray grazes;
            // 2: elsewhere (inconsistent).
            var negative = 0u;
            for (var k = 0u; k < n; k++) {
                if count == 0 && xs[k] < 0.0 {
                    // Going below 0: an entering crossing within TIE is taken first.
                    let reach = abs(xs[k]) * (1.0 + TIE);
                    for (var j = k + 1u; j < n && abs(xs[j]) <= reach; j++) {
                        if xs[j] > 0.0 {
                            let leave = xs[k];
                            xs[k] = xs[j];
                            xs[j] = leave;
                            break;
                        }
                    }
                }
                // Non-decreasing where TIE reordered.
                x = max(x, abs(xs[k]));
                let before = count;
                count += select(-1, 1, xs[k] > 0.0);
                if count < 0 {
                    negative = max(negative, below_zero_cause(range, s.dir, xs[k]));
                    count = 0;
                }
                if before == 0 && count > 0 && lit < MAX_LIT {
                    lit_a[lit] = start;
                    lit_b[lit] = x;
                    lit++;
                } else if before > 0 && count == 0 {
                    start = x;
                }
            }
            if count == 0 && lit < MAX_LIT {
                lit_a[lit] = start;
                lit_b[lit] = s.x_end;
                lit++;
            }
            // Γ over each lit interval, integrated directly (crates/cpu's default): one
            // evaluation per interval, at one call site (the driver inlines each), in a loop
            // of its own so that the pixels of a SIMD group evaluate together.
            let pieces = view_pieces(o, s.dir, s.x_end);
            for (var j = 0u; j < lit; j++) {
                total += inscatter_between(pieces, lit_a[j], lit_b[j], o, s.dir, light, true);
            }
            gammas += lit;
            if negative == 2u {
                atomicAdd(&work[3], 1u);
            } else if negative == 1u {
                atomicAdd(&work[4], 1u);
            }
            if count == 0 && !s.background {
                total += surface_light(light, s);
            }
        }
    }
    if inside {
        textureStore(radiance, texel, vec4<f32>(total, 1.0));
        if params.lists.y == 1u {
            let p = WORK_HEADER + WORK_PER_PIXEL * (u32(texel.y) * width + u32(texel.x));
            atomicStore(&work[p], tested);
            atomicStore(&work[p + 1u], found_total);
            atomicStore(&work[p + 2u], gammas);
        }
    }
}
