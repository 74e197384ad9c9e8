// Shared hair-shading helpers: in, scalars and unit vectors; out, NaN-safe sqrt/asin/pow, clamped cosines and a perpendicular vector. Concatenate first, before kajiya_kay.wgsl, seed_marschner.wgsl and physical.wgsl.
//
// CPU twin: src/twin/shading/mod.rs (keep in sync with src/twin/shading/*.rs:
// same names with the `shading_` prefix, same order of operations, same constants).

const SHADING_PI: f32 = 3.14159265358979323846;
const SHADING_TWO_PI: f32 = 6.28318530717958647692;
const SHADING_DEG_TO_RAD: f32 = 0.017453292519943295;

// sqrt(max(x, 0)).
fn shading_safe_sqrt(x: f32) -> f32 {
    return sqrt(max(x, 0.0));
}

// asin(clamp(x, -1, 1)).
fn shading_safe_asin(x: f32) -> f32 {
    return asin(clamp(x, -1.0, 1.0));
}

// A cosine clamped to [-1, 1].
fn shading_clamp_cos(x: f32) -> f32 {
    return clamp(x, -1.0, 1.0);
}

// x^e with the base clamped to >= 0: e <= 0 gives 1 (0^0 = 1), x <= 0 gives 0
// (WGSL's pow is undefined for x < 0 and for x = 0, e <= 0).
fn shading_safe_pow(x: f32, e: f32) -> f32 {
    if (e <= 0.0) {
        return 1.0;
    }
    if (x <= 0.0) {
        return 0.0;
    }
    return pow(x, e);
}

// A unit vector perpendicular to the unit vector n (Duff et al. 2017).
fn shading_perpendicular(n: vec3<f32>) -> vec3<f32> {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    return vec3<f32>(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
}
