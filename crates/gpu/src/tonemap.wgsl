// Display transform of the HDR radiance target: exposure, tone map, sRGB encode.
// Mirrors crates/scene/src/tonemap.rs exactly (Narkowicz ACES fit, Reinhard, clamp;
// IEC 61966-2-1 sRGB). NaN and negative values map to 0, +inf to 1.

// Rust twin: `ToneMapUniform` in tonemap.rs.
struct ToneMapUniform {
    scale: f32,        // 2^exposure
    tone_operator: u32, // 0 = ACES, 1 = Reinhard, 2 = clamp
    encode_srgb: u32,  // 1: write sRGB-encoded values (to a non-sRGB target), 0: display-linear
    _pad: u32,
}

@group(0) @binding(0) var<uniform> params: ToneMapUniform;
@group(0) @binding(1) var hdr: texture_2d<f32>;

@vertex
fn vs_fullscreen(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    // One triangle covering the viewport: (-1,-1), (3,-1), (-1,3).
    let x = f32((index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(index & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

fn tone_map(x: f32) -> f32 {
    // `!(x > 0)` also catches NaN.
    if !(x > 0.0) {
        return 0.0;
    }
    let big = x > 3.0e38;
    var y: f32;
    switch params.tone_operator {
        case 0u: {
            if big { return 1.0; }
            y = (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
        }
        case 1u: {
            if big { return 1.0; }
            y = x / (1.0 + x);
        }
        default: {
            y = x;
        }
    }
    return clamp(y, 0.0, 1.0);
}

fn srgb_encode(v: f32) -> f32 {
    let x = clamp(v, 0.0, 1.0);
    if x <= 0.0031308 {
        return 12.92 * x;
    }
    return 1.055 * pow(x, 1.0 / 2.4) - 0.055;
}

@fragment
fn fs_tonemap(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let radiance = textureLoad(hdr, vec2<i32>(position.xy), 0).rgb;
    var display = vec3<f32>(
        tone_map(radiance.r * params.scale),
        tone_map(radiance.g * params.scale),
        tone_map(radiance.b * params.scale),
    );
    if params.encode_srgb == 1u {
        display = vec3<f32>(srgb_encode(display.r), srgb_encode(display.g), srgb_encode(display.b));
    }
    return vec4<f32>(display, 1.0);
}
