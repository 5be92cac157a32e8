// Evaluates Γ for a batch of segments in a compute shader: the agreement test of the WGSL
// evaluators with the Rust f32 ones (compiled after the constant prelude and gamma.wgsl).

// Rust twin: `GammaQuery` in gamma.rs.
struct GammaQuery {
    origin: vec3<f32>,
    kt: f32,
    dir: vec3<f32>,
    x_a: f32,
    light: vec3<f32>,
    x_b: f32,
}

// Rust twin: `BatchUniform` in gamma.rs.
struct BatchParams {
    phase: PhaseParams,
    // 0 = gl16, 1 = gl8, 2 = taylor4.
    method: u32,
    count: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> params: BatchParams;
@group(0) @binding(1) var<storage, read> queries: array<GammaQuery>;
@group(0) @binding(2) var<storage, read_write> results: array<f32>;

@compute @workgroup_size(64)
fn cs_gamma_batch(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.count {
        return;
    }
    let q = queries[i];
    let s = seg_new(q.kt, q.origin, q.dir, q.x_a, q.x_b, q.light);
    var value: f32;
    switch params.method {
        case EVAL_GL8: { value = gamma_gl8(s, params.phase); }
        case EVAL_TAYLOR4: { value = gamma_taylor4(s, params.phase); }
        default: { value = gamma_gl16(s, params.phase); }
    }
    results[i] = value;
}

// Rust twin: `HeightQuery` in gamma.rs: a segment in a height fog (base, scale) filling space.
struct HeightQuery {
    origin: vec3<f32>,
    kt: f32,
    dir: vec3<f32>,
    x_a: f32,
    light: vec3<f32>,
    x_b: f32,
    base: f32,
    scale: f32,
    _pad0: f32,
    _pad1: f32,
}

@group(0) @binding(3) var<storage, read> height_queries: array<HeightQuery>;

// Γ of a point light in a height fog (gamma_height_gl16; gl8 for method 1).
@compute @workgroup_size(64)
fn cs_gamma_height_batch(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.count {
        return;
    }
    let q = height_queries[i];
    var value: f32;
    if params.method == EVAL_GL8 {
        value = gamma_height(params.phase, q.kt, q.base, q.scale, q.origin, q.dir, q.x_a, q.x_b,
            q.light, 8u);
    } else {
        value = gamma_height_gl16(params.phase, q.kt, q.base, q.scale, q.origin, q.dir, q.x_a,
            q.x_b, q.light);
    }
    results[i] = value;
}
