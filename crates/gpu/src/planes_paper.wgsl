// Stage 5, paper mode (Biri et al. 2006, §5.1.4–5.1.5): the flip surfaces drawn back to front
// in the paper's order (ascending cos(S→O, S→M)), Γ(O→X) evaluated per fragment at the pixel
// ray's crossing with the surface; front-facing fragments add, back-facing ones subtract, and
// the stencil rule (front faces pass where the stencil is 1, back
// faces where it is 0; front faces always decrement it, back faces always increment it, so
// the stencil follows the shadow count toward the camera) removes shadows in shadows.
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
    var t = 0.0;
    if denom != 0.0 {
        t = clamp((in.plane.w - dot(n, o)) / denom, 0.0, s.x_end);
    }
    let pieces = view_pieces(o, s.dir, t);
    let gamma = inscatter_upto(pieces, t, o, s.dir, light);
    return vec4<f32>(select(-gamma, gamma, front), 0.0);
}
