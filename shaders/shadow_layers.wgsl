// Deep opacity layers: the frame uniforms' light settings in; where layer k ends beyond Z0 and the light-space distance of a light depth-buffer value out.
// Shared by the lookup (shadow_lookup.wgsl), the raster opacity pass (ribbon.wgsl) and the compute one (compute_raster.wgsl). The step and spacing come from src/render/shadow.rs light_setup (there is no CPU twin of the boundaries yet).

// End of layer k as a light-space distance beyond Z0.
fn shadow_boundary(k: u32) -> f32 {
    if (frame.shadow_spacing == 0u) {
        return frame.shadow_step * (exp2(f32(k + 1u)) - 1.0);
    }
    return frame.shadow_step * f32(k + 1u);
}

// The ends of layers base .. base + 3 beyond Z0 (shadow_boundary four at once, 2^(k+1) by a shift: the raster
// opacity pass takes them per fragment, where four exp2 cost more than the rest of its shading).
fn shadow_boundaries4(base: u32) -> vec4<f32> {
    let k = vec4<u32>(base) + vec4<u32>(0u, 1u, 2u, 3u);
    if (frame.shadow_spacing == 0u) {
        let pow2 = vec4<f32>(vec4<u32>(1u) << min(k + 1u, vec4<u32>(31u)));
        return frame.shadow_step * (pow2 - 1.0);
    }
    return frame.shadow_step * vec4<f32>(k + 1u);
}

// Light-space distance of a light depth-buffer value.
fn light_linear_depth(d: f32) -> f32 {
    let n = frame.shadow_near;
    let f = frame.shadow_far;
    return n * f / (f - clamp(d, 0.0, 1.0) * (f - n));
}

// The light depth-buffer value of a light-space distance (inverse of light_linear_depth; below the near plane gives a
// negative value, beyond the far plane one above 1, so comparisons against stored values keep their sense).
fn light_buffer_depth(z: f32) -> f32 {
    let n = frame.shadow_near;
    let f = frame.shadow_far;
    return (f - n * f / max(z, 1e-30)) / (f - n);
}

// What one fragment of alpha = opacity x coverage adds to the light's opacity maps: its optical depth -ln(1 - alpha)
// (shadows.transmittance = strands: exp(-sum) is then the product of what each crossing lets through), or alpha itself
// (the seed's intensity constant scales the sum). Alpha is capped below 1 so that an opaque strand's depth stays finite.
fn light_opacity(alpha: f32) -> f32 {
    if (frame.shadow_optical_depth != 0u) {
        return -log(1.0 - min(alpha, 0.9999));
    }
    return alpha;
}
