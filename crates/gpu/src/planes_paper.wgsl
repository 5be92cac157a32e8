// Stage 5, paper mode (Biri et al. 2006, §5.1.4–5.1.5): the flip surfaces drawn back to front
// in the paper's order (ascending cos(S→O, S→M)), each meshed shadow plane carrying Γ(O→X)
// evaluated per vertex and interpolated by the rasterizer; front-facing fragments add, back-
// facing ones subtract, and the stencil rule (front faces pass where the stencil is 1, back
// faces where it is 0; front faces always decrement it, back faces always increment it, so
// the stencil follows the shadow count toward the camera) removes shadows in shadows.
// Compiled after the scatter prelude, gamma.wgsl, world.wgsl and passes.wgsl.

struct PaperVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) gamma: vec3<f32>,
}

@vertex
fn vs_paper(@location(0) position: vec4<f32>) -> PaperVarying {
    var out: PaperVarying;
    out.clip = frame.clip_from_world * position;
    let light = lights[light_params.index];
    let o = camera_pos();
    var dir: vec3<f32>;
    var x: f32;
    if position.w > 0.0 {
        let p = position.xyz / position.w;
        x = length(p - o);
        dir = (p - o) / max(x, 1.0e-30);
    } else {
        // A point at infinity is seen along its direction from any finite camera.
        dir = normalize(position.xyz);
        x = far_distance(o, light);
    }
    let pieces = view_pieces(o, dir, x);
    out.gamma = inscatter_upto(pieces, x, o, dir, light);
    return out;
}

@fragment
fn fs_paper(in: PaperVarying, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    return vec4<f32>(select(-in.gamma, in.gamma, front), 0.0);
}
