// Stage 5, exact mode: order-independent shadow planes. Every crossing of a pixel's view ray
// with a flip surface (shadow plane, or front cap of an undrawn caster) in front of the visible
// point is appended to a per-pixel linked list (storage buffer + atomic counter); the resolve
// pass sorts each pixel's crossings and walks the shadow count from the visible point's state
// (the stencil of the shadow volumes) back to the camera, adding +Γ(O→X) where a lit segment
// ends and −Γ(O→X) where one starts (the sum of differences, docs/math.md §5).
// Compiled after the scatter prelude, gamma.wgsl, world.wgsl and passes.wgsl.

// A head or link is 0 for "no node", else the node's index + 1 (so a cleared buffer is a set of
// empty lists).
const LINK_MASK: u32 = 0x7fffffffu;
const SIGN_BIT: u32 = 0x80000000u;
// MAX_PIXEL_CROSSINGS comes from border.rs through the prelude.

// Per-pixel heads, node pool, and counters: [0] nodes used, [1] nodes dropped (pool full),
// [2] pixels with more than MAX_PIXEL_CROSSINGS crossings, [3] walks that went negative.
@group(2) @binding(0) var<storage, read_write> heads: array<atomic<u32>>;
@group(2) @binding(1) var<storage, read_write> nodes: array<vec2<u32>>;
@group(2) @binding(2) var<storage, read_write> counters: array<atomic<u32>, 4>;
// Resolve: the stencil (shadow count at P). Append: the depth buffer, so that a crossing is
// listed exactly when the stencil pass counted its surface as in front of P (same fragments,
// same strict depth comparison): the walk then starts from a count consistent with its list.
@group(2) @binding(3) var stencil: texture_2d<u32>;
@group(2) @binding(4) var scene_depth: texture_depth_2d;
// Work counters (frame.lists.y = 1): per pixel, summed over lights, the flip-surface fragments
// rasterized, the crossing-list length resolved and the Γ evaluations of stages 4 and 5.
@group(2) @binding(5) var<storage, read_write> pixel_work: array<atomic<u32>>;

fn work_index(texel: vec2<i32>) -> u32 {
    return 3u * (u32(texel.y) * u32(frame.up.w) + u32(texel.x));
}

struct FlipVertex {
    // homogeneous world position (w = 0 at infinity)
    @location(0) position: vec4<f32>,
    // plane: unit normal toward the lit side (xyz), n·Q for a point Q of it (w)
    @location(1) plane: vec4<f32>,
}

struct FlipVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) plane: vec4<f32>,
}

@vertex
fn vs_flip(v: FlipVertex) -> FlipVarying {
    var out: FlipVarying;
    out.clip = frame.clip_from_world * v.position;
    out.plane = v.plane;
    return out;
}

@fragment
fn fs_append(in: FlipVarying) {
    let pixel = in.clip.xy;
    let texel = vec2<i32>(pixel);
    if frame.lists.y == 1u {
        atomicAdd(&pixel_work[work_index(texel)], 1u);
    }
    let o = camera_pos();
    let dir = primary_dir(pixel);
    let n = in.plane.xyz;
    let denom = dot(n, dir);
    if denom == 0.0 {
        return;
    }
    // The exact crossing of the pixel's ray with the surface's plane.
    let t_plane = (in.plane.w - dot(n, o)) / denom;
    // In front of the visible point by the depth test of the stencil pass (reversed-Z,
    // `Greater`).
    if !(in.clip.z > textureLoad(scene_depth, texel, 0)) {
        return;
    }
    let light = lights[light_params.index];
    let gp = textureLoad(gbuffer_position, texel, 0);
    var x_end = gp.w;
    if gp.w < 0.0 {
        x_end = far_distance(o, light);
    }
    // Order and Γ use the exact crossing, clamped into the view segment.
    let t = clamp(t_plane, 0.0, x_end);
    let index = atomicAdd(&counters[0], 1u);
    if index >= frame.lists.x {
        atomicAdd(&counters[1], 1u);
        return;
    }
    let width = u32(frame.up.w);
    let head = u32(texel.y) * width + u32(texel.x);
    let next = atomicExchange(&heads[head], index + 1u);
    // Entering shadow (walking away from the camera) when the ray runs against the normal;
    // the sign bit marks leaving.
    var link = next & LINK_MASK;
    if denom > 0.0 {
        link |= SIGN_BIT;
    }
    nodes[index] = vec2<u32>(bitcast<u32>(t), link);
}

@fragment
fn fs_resolve(@builtin(position) pixel: vec4<f32>) -> @location(0) vec4<f32> {
    let texel = vec2<i32>(pixel.xy);
    let width = u32(frame.up.w);
    var cursor = atomicLoad(&heads[u32(texel.y) * width + u32(texel.x)]);
    let counting = frame.lists.y == 1u;
    if cursor == 0u && !counting {
        discard;
    }
    var ts: array<f32, MAX_PIXEL_CROSSINGS>;
    var signs: array<i32, MAX_PIXEL_CROSSINGS>;
    var count = 0u;
    var overflow = false;
    loop {
        if cursor == 0u {
            break;
        }
        if count >= MAX_PIXEL_CROSSINGS {
            overflow = true;
            break;
        }
        let node = nodes[cursor - 1u];
        ts[count] = bitcast<f32>(node.x);
        signs[count] = select(1, -1, (node.y & SIGN_BIT) != 0u);
        count++;
        cursor = node.y & LINK_MASK;
    }
    if overflow {
        atomicAdd(&counters[2], 1u);
    }
    // Insertion sort by distance.
    for (var i = 1u; i < count; i++) {
        let t = ts[i];
        let s = signs[i];
        var j = i;
        while j > 0u && ts[j - 1u] > t {
            ts[j] = ts[j - 1u];
            signs[j] = signs[j - 1u];
            j--;
        }
        ts[j] = t;
        signs[j] = s;
    }
    let light = lights[light_params.index];
    let s = view_sample(pixel.xy, light);
    let o = camera_pos();
    let pieces = view_pieces(o, s.dir, s.x_end);
    // The count beyond the last crossing: the number of shadow volumes containing P (or the
    // far end of a background ray), from the z-fail stencil.
    var after = i32(textureLoad(stencil, texel, 0).r);
    if after > 127 {
        after = 0;
    }
    var sum = vec3<f32>(0.0);
    var negative = false;
    // Stage 4 evaluated Γ(O → P) where the stencil is 0.
    var gammas = select(0u, 1u, textureLoad(stencil, texel, 0).r == 0u);
    var k = count;
    while k > 0u {
        k--;
        var before = after - signs[k];
        if before < 0 {
            negative = true;
            before = 0;
        }
        // Entering lit space toward the camera adds Γ(O → X_k), leaving it subtracts; one call
        // site, since the driver inlines each (lavapipe's compile time grows with the copies).
        var sign = 0.0;
        if before == 0 && after > 0 {
            sign = 1.0;
        } else if before > 0 && after == 0 {
            sign = -1.0;
        }
        if sign != 0.0 {
            sum += sign * inscatter_upto(pieces, ts[k], o, s.dir, light);
            gammas++;
        }
        after = before;
    }
    if negative {
        atomicAdd(&counters[3], 1u);
    }
    if counting {
        let w = work_index(texel);
        atomicAdd(&pixel_work[w + 1u], count);
        atomicAdd(&pixel_work[w + 2u], gammas);
    }
    return vec4<f32>(sum, 0.0);
}
