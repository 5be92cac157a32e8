// Stage 5, paper mode (Biri et al. 2006, §5.1.4–5.1.5): the flip surfaces drawn back to front
// in the paper's order (ascending cos(S→O, S→M)), Γ(O→X) evaluated per fragment at the pixel
// ray's crossing with the surface; front-facing fragments add, back-facing ones subtract, and
// the stencil rule (front faces pass where the stencil is 1, back faces where it is 0) removes
// shadows in shadows; front faces then decrement the count and back faces increment it. A
// fragment that fails the stencil test never reaches the depth test, so hidden fragments (behind
// the visible point) are discarded here, before the stencil operations, instead of by the depth
// test (the problem of the paper's §5.1.5).
// Compiled after the scatter prelude, gamma.wgsl, world.wgsl and passes.wgsl.

struct PaperVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) plane: vec4<f32>,
}

@vertex
fn vs_paper(@location(0) position: vec4<f32>, @location(1) plane: vec4<f32>) -> PaperVarying {
    var out: PaperVarying;
    out.clip = frame.clip_from_world * position;
    out.plane = plane;
    return out;
}

// Work counters (RenderOptions::work), per pixel, summed over lights: the flip-surface
// fragments rasterized, and the Γ evaluations of stages 4 and 5. Bound only by the counting
// passes, which run before the planes' pass: `paper_stencil` is the shadow count at P that
// stage 4 tested.
@group(2) @binding(0) var<storage, read_write> paper_work: array<atomic<u32>>;
@group(2) @binding(1) var paper_stencil: texture_2d<u32>;

fn paper_work_index(texel: vec2<u32>) -> u32 {
    return 2u * (texel.y * u32(frame.up.w) + texel.x);
}

// The distance along the pixel's ray of its crossing with the fragment's plane, when it lies
// between the camera and the visible point (else 0: no crossing to evaluate Γ at).
fn paper_crossing(in: PaperVarying, s: ViewSample) -> f32 {
    let o = camera_pos();
    let n = in.plane.xyz;
    let denom = dot(n, s.dir);
    if denom == 0.0 {
        return 0.0;
    }
    let t = (in.plane.w - dot(n, o)) / denom;
    return select(0.0, t, t > 0.0 && t < s.x_end);
}

// Γ(O → X) at the fragment's own crossing X of the pixel's ray with the surface, signed by the
// facing: + for front faces (a lit segment ends here), − for back faces (one starts).
@fragment
fn fs_paper(in: PaperVarying, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let light = lights[light_params.index];
    let s = view_sample(in.clip.xy, light);
    let t = paper_crossing(in, s);
    if t == 0.0 {
        discard;
    }
    let o = camera_pos();
    let pieces = view_pieces(o, s.dir, t);
    let gamma = inscatter_upto(pieces, t, o, s.dir, light);
    return vec4<f32>(select(-gamma, gamma, front), 0.0);
}

// The work of fs_paper on the same fragments: each is counted, and each that it does not
// discard as one Γ evaluation. fs_paper runs for every rasterized fragment whether or not it
// then passes the stencil test: the test cannot run before it, since a discarded fragment must
// not take the stencil's fail operation. So it evaluates Γ on every fragment it keeps.
@fragment
fn fs_paper_count(in: PaperVarying) {
    let w = paper_work_index(vec2<u32>(in.clip.xy));
    atomicAdd(&paper_work[w], 1u);
    let s = view_sample(in.clip.xy, lights[light_params.index]);
    if paper_crossing(in, s) != 0.0 {
        atomicAdd(&paper_work[w + 1u], 1u);
    }
}

// Stage 4's Γ(O → P) evaluations of one light: one on every pixel whose stencil is 0.
@compute @workgroup_size(8, 8)
fn cs_paper_lit_count(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= u32(frame.up.w) || id.y >= u32(frame.forward.w) {
        return;
    }
    if textureLoad(paper_stencil, vec2<i32>(id.xy), 0).r == 0u {
        atomicAdd(&paper_work[paper_work_index(id.xy) + 1u], 1u);
    }
}
