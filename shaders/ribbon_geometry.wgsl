// Ribbon geometry: interpolated strand vertices (vertex pulling) + frame uniforms in, one camera-facing ribbon corner with its attributes out.
// Shared by the raster ribbon passes (ribbon.wgsl) and the compute peel (compute_raster.wgsl), so both see the same ribbons.
// Strands narrower than min_width_px are widened to it and their alpha scaled by true coverage (TressFX, vkhr).

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(0) var<storage, read> strand_vertices: array<StrandVertex>;
@group(1) @binding(1) var<storage, read> strand_attrs: array<StrandAttr>;
@group(1) @binding(2) var<storage, read> strand_transmittance: array<f32>;
@group(1) @binding(3) var<storage, read> strand_colors: array<vec4<f32>>;
// Where this chunk's strands stand (a crowd's placement; identity for a single groom) and their level of detail.
@group(1) @binding(4) var<storage, read> strand_instance: StrandInstance;
// Every strand vertex's own look when the guides carry one along them (an imported file's colour or roughness per
// point); one unused element otherwise (passes/interpolate.rs), which strand_look tells by the length.
@group(1) @binding(5) var<storage, read> strand_looks: array<VertexLook>;
// One bit per strand: not drawn by the camera (the occlusion pass's verdict: thinned out, outside the view or wholly
// behind the scalp; lod.wgsl camera_exponent).
@group(1) @binding(6) var<storage, read> strand_hidden: array<u32>;

struct RibbonOut {
    // Invariant: the peel depth pass and the shade-at-equal-depth pass must compute bit-identical depths.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) tangent: vec3<f32>,
    @location(2) side: f32,
    @location(3) coverage: f32,
    @location(4) @interpolate(flat) strand: u32,
    @location(5) view_depth: f32,
    // The light's direct transmittance (shadow_lookup.wgsl).
    @location(6) transmittance: f32,
    // shading.rate = vertex: the shade_strands stage's radiance, interpolated along the strand.
    @location(7) color: vec3<f32>,
    // Where along the strand: 0 at the root, 1 at the tip (the look's root-to-tip change).
    @location(8) along: f32,
}

// What both ribbon corners at vertex k of a strand share: the attributes of RibbonOut but the corner's own (clip, world,
// side, view depth), the vertex's position and the half width's offset across it. `drawn` is false for a strand the
// level of detail drops, whose bounds lie outside this view, or that lies wholly behind the scalp.
struct RibbonVertex {
    out: RibbonOut,
    position: vec3<f32>,
    // Half the drawn width, as a world-space offset across the strand (facing the camera).
    half_across: vec3<f32>,
    drawn: bool,
}

fn ribbon_centre(strand: u32, k: u32) -> RibbonVertex {
    let v = frame.vertices;
    let attr = strand_attrs[strand];
    var r: RibbonVertex;
    r.out.strand = strand;
    let inst = strand_instance;
    let e = camera_exponent(attr, inst, strand_hidden[strand >> 5u], strand);
    if (e <= 0.0) {
        r.drawn = false;
        return r;
    }
    r.drawn = true;
    var sv = strand_vertices[strand * v + k];
    sv.position = instance_point(inst, sv.position);
    sv.tangent = instance_direction(inst, sv.tangent);
    let u = f32(k) / f32(v - 1u);
    // The file's radius at this vertex, else the root radius tapered to the tip.
    let radius = select(attr.radius * (1.0 - u), sv.radius, attr.vertex_radius != 0u) * inst.scale;
    let to_camera = frame.camera_position - sv.position;
    let view_dir = to_camera * inverseSqrt(max(dot(to_camera, to_camera), 1e-30));
    var across = cross(sv.tangent, view_dir);
    let across_len2 = dot(across, across);
    across = select(shading_perpendicular(view_dir), across * inverseSqrt(max(across_len2, 1e-30)), across_len2 > 1e-12);
    let depth = max(-(frame.view * vec4<f32>(sv.position, 1.0)).z, 1e-7);
    // The level of detail widens a kept strand by its exponent e: sub-pixel, its alpha grows by e (each strand kept
    // with probability f, so the expected transmittance is every strand's: Cook et al. 2007 scale area by 1 / f);
    // wider than a pixel, it covers e times the pixels.
    let width_px = 2.0 * radius * frame.focal_px / depth * e;
    let drawn_px = max(width_px, frame.min_width_px);
    r.position = sv.position;
    r.half_across = across * (0.5 * drawn_px * depth / frame.focal_px);
    r.out.tangent = sv.tangent;
    r.out.coverage = clamp(width_px / max(drawn_px, 1e-30), 0.0, 1.0);
    r.out.along = u;
    if (frame.shadow_enabled != 0u) {
        let span = transmittance_span(k, v);
        r.out.transmittance = mix(strand_transmittance[strand * v + span.lo], strand_transmittance[strand * v + span.hi], span.t);
    } else {
        r.out.transmittance = 1.0;
    }
    if (SHADING_RATE == 1u) {
        r.out.color = strand_colors[strand * v + k].xyz;
    }
    return r;
}

// Ribbon corner `side` (-1 or 1) of a centre: a strand that is not drawn puts every corner outside the clip volume (no
// triangle of it is rasterized).
fn ribbon_corner(r: RibbonVertex, side: f32) -> RibbonOut {
    var out = r.out;
    if (!r.drawn) {
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
        return out;
    }
    let world = r.position + r.half_across * side;
    out.clip = frame.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    out.side = side;
    out.view_depth = -(frame.view * vec4<f32>(world, 1.0)).z;
    return out;
}

// Ribbon corner `side` (-1 or 1) at vertex k of a strand: the vertex stage of every ribbon pass, and the corners the
// compute peel (compute_raster.wgsl) rasterizes itself (which takes both corners of a centre at once).
fn ribbon_vertex(strand: u32, k: u32, side: f32) -> RibbonOut {
    return ribbon_corner(ribbon_centre(strand, k), side);
}

// Linear radiance of a hair fragment (before opacity): the vertex stage's colour, or the model evaluated here.
fn shade_hair(in: RibbonOut) -> vec3<f32> {
    if (SHADING_RATE == 1u) {
        return in.color;
    }
    let look = strand_look(in.strand, in.along);
    return shade_point(in.world, in.tangent, in.side, look, in.transmittance) + shade_multiple(in.world, in.tangent, look, in.transmittance);
}


// The look of `strand` at `u` along it (0 root, 1 tip): its vertices' own, linear between the two around u, where the
// guides carry a look along them (a uniform branch: every fragment of a frame takes the same side), else its strand's;
// with the root-to-tip change. Mirror of src/twin/hair.rs look_between.
fn strand_look(strand: u32, u: f32) -> StrandLook {
    if (arrayLength(&strand_looks) > 1u) {
        let v = frame.vertices;
        let x = clamp(u, 0.0, 1.0) * f32(v - 1u);
        let k0 = min(u32(x), v - 2u);
        let a = strand_looks[strand * v + k0];
        let b = strand_looks[strand * v + k0 + 1u];
        let t = x - f32(k0);
        return tip_look(StrandLook(mix(a.color, b.color, t), mix(a.sigma_a, b.sigma_a, t), mix(a.roughness, b.roughness, t)), u);
    }
    return look_at(strand_attrs[strand], u);
}
