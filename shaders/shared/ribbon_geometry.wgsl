// Ribbon geometry: one strand vertex (position, tangent), its strand's root radius, its place along the strand and a side in, one camera-facing ribbon corner (world and clip position, coverage) out.
// Shared by the ribbon vertex stage (vs_ribbon) and the expansion stage (expand_strands); needs a `frame: FrameUniforms` global. CPU twin: src/reference/ribbon.rs.
// Strands narrower than min_width_px are widened to it and their alpha scaled by true coverage (TressFX, vkhr).

struct RibbonCorner {
    world: vec3<f32>,
    clip: vec4<f32>,
    // Fraction of the drawn width the strand covers (1 unless widened to min_width_px).
    coverage: f32,
}

// `u` in [0, 1] from root to tip (the radius tapers to 0 at the tip); `side` is -1 or 1.
fn ribbon_corner(sv: StrandVertex, root_radius: f32, u: f32, side: f32) -> RibbonCorner {
    let radius = root_radius * (1.0 - u);
    let to_camera = frame.camera_position - sv.position;
    let view_dir = to_camera * inverseSqrt(max(dot(to_camera, to_camera), 1e-30));
    var across = cross(sv.tangent, view_dir);
    let across_len2 = dot(across, across);
    across = select(shading_perpendicular(view_dir), across * inverseSqrt(max(across_len2, 1e-30)), across_len2 > 1e-12);
    let depth = max(-(frame.view * vec4<f32>(sv.position, 1.0)).z, 1e-7);
    let width_px = 2.0 * radius * frame.focal_px / depth;
    let drawn_px = max(width_px, frame.min_width_px);
    var c: RibbonCorner;
    c.world = sv.position + across * (side * 0.5 * drawn_px * depth / frame.focal_px);
    c.clip = frame.view_proj * vec4<f32>(c.world, 1.0);
    c.coverage = clamp(width_px / max(drawn_px, 1e-30), 0.0, 1.0);
    return c;
}
