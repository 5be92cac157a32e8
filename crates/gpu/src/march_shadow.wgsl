// March mode's shadow maps: the casters' world triangles drawn depth-only into one layer of the
// shadow-map array, with the layer's reversed-depth projection (march.rs builds them; march.wgsl
// reads them).

// Rust twin: the 256-byte records of `MarchPass::layer_uniforms` in march.rs.
struct ShadowLayer {
    clip_from_world: mat4x4<f32>,
}

@group(0) @binding(0) var<uniform> shadow_layer: ShadowLayer;

@vertex
fn vs_shadow(@location(0) position: vec4<f32>) -> @builtin(position) vec4<f32> {
    return shadow_layer.clip_from_world * position;
}
