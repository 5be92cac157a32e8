// The scene passes (paper stage 3, and stage 4 "Γ on lit surfaces"): depth pre-pass into a
// G-buffer, ambient fog, shadow-volume stencil, Blinn–Phong per light, and Γ(O→P) on lit pixels.
// Compiled after the scatter prelude, gamma.wgsl and world.wgsl.

// ---- depth pre-pass / G-buffer -------------------------------------------------------------

struct ObjectVertex {
    // w = 1 (the same input layout and transform as the shadow-volume caps, so a caster's
    // front cap rasterizes to exactly the depth of its surface).
    @location(0) position: vec4<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) material: u32,
}

struct GbufferVarying {
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) normal: vec3<f32>,
    @location(2) @interpolate(flat) material: u32,
}

struct GbufferOut {
    // P (xyz), distance |OP| along the primary ray (w); w = −1 for background.
    @location(0) position: vec4<f32>,
    // unit geometric normal turned toward the camera (xyz), material index (w).
    @location(1) normal: vec4<f32>,
}

@vertex
fn vs_object(v: ObjectVertex) -> GbufferVarying {
    var out: GbufferVarying;
    out.clip = frame.clip_from_world * v.position;
    out.world = v.position.xyz;
    out.normal = v.normal;
    out.material = v.material;
    return out;
}

@fragment
fn fs_gbuffer(in: GbufferVarying) -> GbufferOut {
    let o = camera_pos();
    let dir = primary_dir(in.clip.xy);
    // The point of the triangle on the pixel-centre ray: intersect the ray with the
    // triangle's plane (exact; the interpolated position only picks the plane's offset).
    var n = in.normal;
    let denom = dot(n, dir);
    var t = length(in.world - o);
    if abs(denom) > 1.0e-6 {
        t = dot(n, in.world - o) / denom;
    }
    if dot(n, dir) > 0.0 {
        n = -n;
    }
    var out: GbufferOut;
    out.position = vec4<f32>(o + t * dir, t);
    out.normal = vec4<f32>(n, f32(in.material));
    return out;
}

// ---- shadow volumes (stencil only) ----------------------------------------------------------

@vertex
fn vs_volume(@location(0) position: vec4<f32>) -> @invariant @builtin(position) vec4<f32> {
    return frame.clip_from_world * position;
}

// ---- full-screen passes reading the G-buffer ------------------------------------------------

@group(1) @binding(0) var gbuffer_position: texture_2d<f32>;
@group(1) @binding(1) var gbuffer_normal: texture_2d<f32>;

struct ViewSample {
    dir: vec3<f32>,
    // distance to P, or the far end for background
    x_end: f32,
    background: bool,
    position: vec3<f32>,
    normal: vec3<f32>,
    material: u32,
}

fn view_sample(pixel: vec2<f32>, light: LightGpu) -> ViewSample {
    let texel = vec2<i32>(pixel);
    let gp = textureLoad(gbuffer_position, texel, 0);
    let gn = textureLoad(gbuffer_normal, texel, 0);
    var s: ViewSample;
    s.dir = primary_dir(pixel);
    s.background = gp.w < 0.0;
    if s.background {
        s.x_end = far_distance(camera_pos(), light);
    } else {
        s.x_end = gp.w;
    }
    s.position = gp.xyz;
    s.normal = gn.xyz;
    s.material = u32(gn.w);
    return s;
}

// The ambient fog along the primary ray of `pixel` (its centre) up to its G-buffer point
// `gp`; a background ray (gp.w < 0) extends to infinity. The fog pass and the compute and
// march passes, which fold the fog in, all call this.
fn primary_fog(pixel: vec2<f32>, gp: vec4<f32>) -> vec3<f32> {
    let dir = primary_dir(pixel);
    var x_end = gp.w;
    if gp.w < 0.0 {
        x_end = INFINITE_LENGTH;
    }
    let pieces = view_pieces(camera_pos(), dir, x_end);
    return ambient_fog(pieces, camera_pos(), dir);
}

// Stage 3: the ambient fog of every view ray.
@fragment
fn fs_fog(@builtin(position) pixel: vec4<f32>) -> @location(0) vec4<f32> {
    let gp = textureLoad(gbuffer_position, vec2<i32>(pixel.xy), 0);
    return vec4<f32>(primary_fog(pixel.xy, gp), 1.0);
}

// Blinn–Phong of one light at a surface sample, attenuated on the light path and on the view
// path: f I e(P) T(S, P) / r² · T(O, P), e the soft-spot emission factor (0 where the light is
// behind the surface or at it).
fn surface_light(light: LightGpu, s: ViewSample) -> vec3<f32> {
    if is_directional(light) {
        // E f(n, −t, v) T_sun(P) T(O, P): no falloff, only bounded media on the sun's path.
        let t = light.position.xyz;
        let f = blinn_phong(materials[s.material], s.normal, -t, -s.dir);
        let tau = sun_optical_depth(s.position, -t) + optical_depth(camera_pos(), s.position);
        return f * light.intensity.xyz * exp(-tau);
    }
    let to_light = light.position.xyz - s.position;
    let r2 = dot(to_light, to_light);
    if !(r2 > 0.0) {
        return vec3<f32>(0.0);
    }
    let l = to_light / sqrt(r2);
    let f = blinn_phong(materials[s.material], s.normal, l, -s.dir);
    let tau = optical_depth(s.position, light.position.xyz) + optical_depth(camera_pos(), s.position);
    let emission = spot_falloff(light, s.position);
    return f * (emission * light.intensity.xyz) * exp(-tau) / r2;
}

// Stage 3: Blinn–Phong of one light on lit surfaces (stencil = 0).
@fragment
fn fs_surface_light(@builtin(position) pixel: vec4<f32>) -> @location(0) vec4<f32> {
    let light = lights[light_params.index];
    let s = view_sample(pixel.xy, light);
    if s.background {
        discard;
    }
    return vec4<f32>(surface_light(light, s), 0.0);
}

// Stage 4: Γ(O → P) of one light on lit pixels (stencil = 0), background included (its far
// end is lit when the stencil, counted through the dark caps at infinity, is 0).
@fragment
fn fs_lit_gamma(@builtin(position) pixel: vec4<f32>) -> @location(0) vec4<f32> {
    let light = lights[light_params.index];
    let s = view_sample(pixel.xy, light);
    let o = camera_pos();
    let pieces = view_pieces(o, s.dir, s.x_end);
    return vec4<f32>(inscatter_upto(pieces, s.x_end, o, s.dir, light), 0.0);
}
