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

// Γ(O → X) at the fragment's own crossing X of the pixel's ray with the surface, signed by the
// facing: + for front faces (a lit segment ends here), − for back faces (one starts).
@fragment
fn fs_paper(in: PaperVarying, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let light = lights[light_params.index];
    let s = view_sample(in.clip.xy, light);
    let o = camera_pos();
    let n = in.plane.xyz;
    let denom = dot(n, s.dir);
    if denom == 0.0 {
        discard;
    }
    let t = (in.plane.w - dot(n, o)) / denom;
    if !(t > 0.0 && t < s.x_end) {
        discard;
    }
    let pieces = view_pieces(o, s.dir, t);
    let gamma = inscatter_upto(pieces, t, o, s.dir, light);
    return vec4<f32>(select(-gamma, gamma, front), 0.0);
}
