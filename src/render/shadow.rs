//! Deep opacity map setup: light position + hair and scalp bounds + what the frame's visible pixels read + groom shadow settings in, the light camera (an off-centre frustum fitted to those), layer boundaries and map textures out.
//!
//! The light looks at the centre of the scene's bounding sphere, its near and far planes bound the sphere (so the
//! depth layout and the scalp's bias do not depend on the fit), and its frustum is the square window, off centre, that
//! holds the receivers (`LightFit`) plus the PCF footprint: texels go only where a visible pixel reads them.
//!
//! Layer boundaries are relative to the hair's depth extent seen from the light, so a
//! groom scaled by 100 shadows the same way: layer k ends at
//! `(2^(k+1) - 1) x layer_size x extent` beyond Z0 (the seed's {1, 3, 7} x 0.0005 at its scale),
//! or, for many_layers, at `(k + 1) x extent / 64`. The passes run in render/passes/light_maps.rs.

use super::camera::Camera;
use super::context::Gpu;
use super::targets::{Target, TexturePool, COLOR_FORMAT, DEPTH_FORMAT};
use crate::groom::schema::{Groom, MapSize, ShadowMethod};
use glam::{Mat4, Vec3};

/// Layers of the many_layers opacity map.
pub const REFERENCE_LAYERS: u32 = crate::groom::schema::MANY_LAYERS_SHADOW_LAYERS;
/// Layers written per opacity pass (two RGBA targets).
pub const LAYERS_PER_PASS: u32 = 8;

/// The light's camera and the layer layout.
#[derive(Clone, Copy, Debug)]
pub struct LightSetup {
    /// Camera at the light looking at the scene's bounding sphere, its frustum off centre over the window the frame's
    /// visible pixels read (`light_setup`).
    pub camera: Camera,
    /// Hair depth extent from the light (light-space distance).
    pub extent: f32,
    /// Layer count.
    pub layers: u32,
    /// 0 geometric, 1 uniform.
    pub spacing: u32,
    /// First-layer size (geometric) or layer size (uniform), light-space distance.
    pub step: f32,
    /// Map width and height.
    pub map_size: u32,
    /// The window's width over the scene's cone's (1: the whole cone, what the frustum was before it was fitted).
    pub cone_share: f32,
}

/// Deep opacity layers a groom's shadows use (many_layers: [`REFERENCE_LAYERS`]).
pub fn layer_count(g: &Groom) -> u32 {
    match g.shadows.method {
        ShadowMethod::DeepOpacity => g.shadows.layers,
        ShadowMethod::ManyLayers => REFERENCE_LAYERS,
    }
}

/// Strand vertices between two the light draws: `shadows.vertex_step`, but every vertex for many_layers (what the
/// approximations are scored against).
pub fn vertex_step(g: &Groom) -> u32 {
    if g.shadows.method == ShadowMethod::ManyLayers {
        1
    } else {
        g.shadows.vertex_step.max(1)
    }
}

/// Axis-aligned bounds (min, max) of a set of points.
pub fn bounds(points: impl IntoIterator<Item = Vec3>) -> (Vec3, Vec3) {
    points
        .into_iter()
        .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        })
}

/// The 8 corners of the box (lo, hi).
pub fn corners((lo, hi): (Vec3, Vec3)) -> [Vec3; 8] {
    std::array::from_fn(|i| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// What the light's frustum is fitted to and the maps' size (built by plan.rs `light_fit`).
#[derive(Clone, Debug)]
pub struct LightFit {
    /// Every placement's hair bounds: the layers' depth extent.
    pub hair: (Vec3, Vec3),
    /// Every placement's hair and scalp bounds: the light's view direction, near and far planes (and so the scalp's
    /// depth bias), the cone the window lies in.
    pub scene: (Vec3, Vec3),
    /// Points whose convex hull holds every point a visible pixel reads its shadow at: the drawn hair inside the
    /// camera's view grown by the strand vertices a visible ribbon segment interpolates its transmittance from, and the
    /// scalp inside it. Whatever shadows such a point, or is shadowed by the hair there, lies on its ray to the light, so
    /// inside the same window. Empty: the window is the scene's whole cone.
    pub receivers: Vec<Vec3>,
    /// Map width and height, texels.
    pub map_size: u32,
    /// The window's side is at least this, at unit depth (0: as tight as the receivers): a fixed map size larger than
    /// the image needs keeps its texels as sparse on the hair as the image can show, not denser (plan.rs `light_fit`).
    pub min_side: f32,
}

impl LightFit {
    /// The whole scene's cone (what every frame had before the fit): no receivers, maps of `map_size`.
    pub fn whole(hair: (Vec3, Vec3), scene: (Vec3, Vec3), map_size: u32) -> LightFit {
        LightFit {
            hair,
            scene,
            receivers: Vec::new(),
            map_size,
            min_side: 0.0,
        }
    }
}

/// The light's view of the scene's bounding sphere: the view matrix, the symmetric cone's half-width at unit depth,
/// near and far.
#[derive(Clone, Copy, Debug)]
pub struct Cone {
    /// World to light view (looking at the scene's centre).
    pub view: Mat4,
    /// tan of the cone's half angle: the window [-t, t]² at unit depth.
    pub tan_half: f32,
    /// Near plane, light-space distance.
    pub near: f32,
    /// Far plane.
    pub far: f32,
}

/// The cone of the scene's bounding sphere from the light (near and far bound the sphere).
pub fn cone(g: &Groom, scene: (Vec3, Vec3)) -> Cone {
    let center = 0.5 * (scene.0 + scene.1);
    let radius = (0.5 * (scene.1 - scene.0).length()).max(1e-6);
    let light = Vec3::from(g.light.position);
    let mut to_center = center - light;
    if to_center.length() < 1e-6 * radius {
        to_center = Vec3::NEG_Y * radius;
    }
    let distance = to_center.length();
    let dir = to_center / distance;
    let up = if dir.cross(Vec3::Y).length() > 1e-3 {
        Vec3::Y
    } else {
        Vec3::Z
    };
    let view = Mat4::look_at_rh(light, light + dir, up);
    let half_angle = if distance > radius * 1.001 {
        (radius / distance).asin()
    } else {
        85f32.to_radians()
    };
    let fov = (2.0 * half_angle * 1.02).min(170f32.to_radians());
    let near = (distance - radius).max(distance * 1e-4).max(1e-6);
    let far = (distance + radius).max(near * 1.001);
    Cone {
        view,
        tan_half: (fov * 0.5).tan(),
        near,
        far,
    }
}

/// Texels of margin the window keeps around the receivers on each side: the PCF footprint and one texel for the
/// rounding of a lookup's centre texel.
pub fn window_margin(g: &Groom) -> f32 {
    g.shadows.pcf_radius as f32 + 1.0
}

/// The square window (x0, x1, y0, y1) at unit depth in the cone's view that holds `points`, at least `min_side` wide,
/// grown by `margin` texels of a `size` map on each side and kept inside the cone; the cone's whole window when there
/// are no points, when one lies behind (or too near) the light, or when the grown window would be as wide as the cone.
pub fn window(cone: &Cone, points: &[Vec3], size: u32, margin: f32, min_side: f32) -> [f32; 4] {
    let t = cone.tan_half;
    let whole = [-t, t, -t, t];
    let (mut lo, mut hi) = (glam::Vec2::MAX, glam::Vec2::MIN);
    for p in points {
        let v = cone.view.transform_point3(*p);
        let z = -v.z;
        // Not beyond half the near plane, or not a number.
        if z.partial_cmp(&(0.5 * cone.near)) != Some(std::cmp::Ordering::Greater) {
            return whole;
        }
        let q = glam::Vec2::new(v.x, v.y) / z;
        (lo, hi) = (lo.min(q), hi.max(q));
    }
    if points.is_empty() || !(lo.is_finite() && hi.is_finite()) {
        return whole;
    }
    let (lo, hi) = (lo.max(glam::Vec2::splat(-t)), hi.min(glam::Vec2::splat(t)));
    let side = (hi - lo).max_element().max(2e-4 * t).max(min_side);
    let texels = size as f32 - 2.0 * margin;
    if texels < 1.0 {
        return whole;
    }
    let side = side * size as f32 / texels;
    if side.partial_cmp(&(2.0 * t)) != Some(std::cmp::Ordering::Less) {
        return whole;
    }
    let h = 0.5 * side;
    let c = (0.5 * (lo + hi)).clamp(glam::Vec2::splat(-t + h), glam::Vec2::splat(t - h));
    [c.x - h, c.x + h, c.y - h, c.y + h]
}

/// The share of a window's side the points span (the larger of their two extents over it), or 0 without points.
pub fn window_share(cone: &Cone, window: [f32; 4], points: &[Vec3]) -> f32 {
    let (mut lo, mut hi) = (glam::Vec2::MAX, glam::Vec2::MIN);
    for p in points {
        let v = cone.view.transform_point3(*p);
        let z = (-v.z).max(0.5 * cone.near);
        let q = glam::Vec2::new(v.x, v.y) / z;
        (lo, hi) = (lo.min(q), hi.max(q));
    }
    if points.is_empty() {
        return 0.0;
    }
    let lo = lo.max(glam::Vec2::new(window[0], window[2]));
    let hi = hi.min(glam::Vec2::new(window[1], window[3]));
    ((hi - lo).max_element() / (window[1] - window[0]).max(1e-30)).clamp(0.0, 1.0)
}

/// `shadows.map_size = auto`: the hair spans `hair_px` pixels across the image and `share` of the window's side; the
/// size that puts at most [`MapSize::AUTO_TEXELS_PER_PIXEL`] texels across it per pixel, rounded down to a power of two
/// (sizes stay put over small camera moves, and the texture pool keeps them) and clamped to
/// [`MapSize::AUTO_MAP_SIZES`].
pub fn auto_map_size(hair_px: f32, share: f32) -> u32 {
    let (lo, hi) = MapSize::AUTO_MAP_SIZES;
    let want = MapSize::AUTO_TEXELS_PER_PIXEL * hair_px / share.max(1e-6);
    if want.is_nan() || want < lo as f32 {
        return lo;
    }
    let pow2 = 1u32 << (want.min(hi as f32).log2().floor() as u32);
    pow2.clamp(lo, hi)
}

/// An off-centre perspective projection (wgpu's depth 0..1, right-handed) over the window (x0, x1, y0, y1) at unit depth.
pub fn off_centre(w: [f32; 4], near: f32, far: f32) -> Mat4 {
    let [x0, x1, y0, y1] = w;
    let (sx, sy) = (2.0 / (x1 - x0), 2.0 / (y1 - y0));
    let (ox, oy) = ((x1 + x0) / (x1 - x0), (y1 + y0) / (y1 - y0));
    let r = far / (near - far);
    Mat4::from_cols(
        glam::Vec4::new(sx, 0.0, 0.0, 0.0),
        glam::Vec4::new(0.0, sy, 0.0, 0.0),
        glam::Vec4::new(ox, oy, r, -1.0),
        glam::Vec4::new(0.0, 0.0, r * near, 0.0),
    )
}

/// The light camera and layers for a groom: the light's view of the scene's bounding sphere (its near and far planes),
/// an off-centre frustum over the window the fit's receivers need, and layers over the hair's depth extent.
pub fn light_setup(g: &Groom, fit: &LightFit) -> LightSetup {
    let cone = cone(g, fit.scene);
    let size = fit.map_size.max(1);
    let w = window(&cone, &fit.receivers, size, window_margin(g), fit.min_side);
    let (view, near, far) = (cone.view, cone.near, cone.far);
    let proj = off_centre(w, near, far);
    let camera = Camera {
        view,
        proj,
        eye: Vec3::from(g.light.position),
        focal_px: size as f32 / (w[1] - w[0]),
        near,
        far,
    };
    // Depth extent of the hair's bounding box corners along the light's view axis.
    let depths = corners(fit.hair).map(|c| -(view.transform_point3(c)).z).into_iter();
    let (dmin, dmax) = depths.fold((f32::MAX, f32::MIN), |(a, b), d| (a.min(d), b.max(d)));
    let extent = (dmax - dmin).max(1e-9);
    let layers = layer_count(g);
    let share = (w[1] - w[0]) / (2.0 * cone.tan_half);
    match g.shadows.method {
        ShadowMethod::DeepOpacity => LightSetup {
            camera,
            extent,
            layers,
            spacing: 0,
            step: g.shadows.layer_size * extent,
            map_size: size,
            cone_share: share,
        },
        ShadowMethod::ManyLayers => LightSetup {
            camera,
            extent,
            layers,
            spacing: 1,
            step: extent / layers as f32,
            map_size: size,
            cone_share: share,
        },
    }
}

/// Where a convex box and a view volume (six planes n . p + d >= 0 inside, each moved out by `grow`) overlap: points
/// whose convex hull is their intersection (the box's faces clipped by the planes, and the volume's corners inside the
/// box); empty when they do not meet.
pub fn clip_box(b: (Vec3, Vec3), planes: &[[f32; 4]; 6], grow: f32) -> Vec<Vec3> {
    let planes: Vec<glam::Vec4> = planes
        .iter()
        .map(|p| glam::Vec4::from(*p) + glam::Vec4::new(0.0, 0.0, 0.0, grow.max(0.0)))
        .collect();
    let c = corners(b);
    // The box's faces as corner index quads (bits: x, y, z).
    const FACES: [[usize; 4]; 6] = [
        [0, 2, 6, 4],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 3, 7, 6],
        [0, 1, 3, 2],
        [4, 5, 7, 6],
    ];
    let mut out = Vec::new();
    for face in FACES {
        let mut poly: Vec<Vec3> = face.iter().map(|&i| c[i]).collect();
        for p in &planes {
            let side = |v: Vec3| p.truncate().dot(v) + p.w;
            let mut next = Vec::with_capacity(poly.len() + 2);
            for (i, &a) in poly.iter().enumerate() {
                let b = poly[(i + 1) % poly.len()];
                let (da, db) = (side(a), side(b));
                if da >= 0.0 {
                    next.push(a);
                }
                if (da >= 0.0) != (db >= 0.0) {
                    next.push(a + (b - a) * (da / (da - db)));
                }
            }
            poly = next;
            if poly.is_empty() {
                break;
            }
        }
        out.extend(poly);
    }
    // The volume's corners inside the box: each meets one of left/right, bottom/top and near/far.
    let eps = 1e-5 * (b.1 - b.0).length().max(1e-30);
    for i in 0..8 {
        let rows = [planes[i & 1], planes[2 + ((i >> 1) & 1)], planes[4 + ((i >> 2) & 1)]];
        let m = glam::Mat3::from_cols(rows[0].truncate(), rows[1].truncate(), rows[2].truncate()).transpose();
        if m.determinant().abs() < 1e-12 {
            continue;
        }
        let p = m.inverse() * -Vec3::new(rows[0].w, rows[1].w, rows[2].w);
        if p.is_finite() && p.cmpge(b.0 - eps).all() && p.cmple(b.1 + eps).all() {
            out.push(p);
        }
    }
    out
}

/// The maps a frame's shading reads.
pub struct ShadowMaps {
    /// Hair Z0 from the light.
    pub z0: Target,
    /// Scalp depth from the light.
    pub scalp: Target,
    /// Cumulative opacity, 4 layers per array layer (RGBA).
    pub opacity: Target,
    /// Layers in use.
    pub layers: u32,
    /// The lookup bind group (group 3).
    pub bind: wgpu::BindGroup,
}

/// Bind group layout of the lookup (group 3): Z0, scalp depth, opacity array.
pub fn layout(gpu: &Gpu) -> wgpu::BindGroupLayout {
    let depth = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Depth,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    };
    gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("comb.shadow.lookup"),
        entries: &[
            depth(0),
            depth(1),
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2Array,
                    multisampled: false,
                },
                count: None,
            },
        ],
    })
}

/// Allocate maps of `size` for `layers` layers from `pool` (the textures hold old frames' maps or nothing; passes clear them).
pub fn allocate(gpu: &Gpu, pool: &TexturePool, layout: &wgpu::BindGroupLayout, size: u32, layers: u32) -> ShadowMaps {
    let z0 = pool.target(gpu, "comb.shadow.z0", DEPTH_FORMAT, size, size);
    let scalp = pool.target(gpu, "comb.shadow.scalp", DEPTH_FORMAT, size, size);
    let array_layers = layers.div_ceil(4).max(1).div_ceil(2) * 2; // whole passes of two targets
    let opacity = pool.texture(
        &gpu.device,
        &wgpu::TextureDescriptor {
            label: Some("comb.shadow.opacity"),
            size: wgpu::Extent3d {
                width: size,
                height: size,
                depth_or_array_layers: array_layers,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: COLOR_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        },
    );
    let array_view = opacity.texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    });
    let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("comb.shadow.lookup"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&z0.view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&scalp.view),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::TextureView(&array_view),
            },
        ],
    });
    ShadowMaps {
        z0,
        scalp,
        opacity,
        layers,
        bind,
    }
}

/// A view of one array layer of the opacity texture (a render target of an opacity pass).
pub fn opacity_layer_view(maps: &ShadowMaps, array_layer: u32) -> wgpu::TextureView {
    maps.opacity.texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2),
        base_array_layer: array_layer,
        array_layer_count: Some(1),
        ..Default::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn groom(o: &[&str]) -> Groom {
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        crate::groom::load::load_default(&o).unwrap().groom
    }

    const SCENE: (Vec3, Vec3) = (Vec3::splat(-1.5), Vec3::splat(1.5));

    #[test]
    fn without_receivers_the_frustum_is_the_scene_spheres_cone() {
        let g = groom(&[]);
        let l = light_setup(&g, &LightFit::whole(SCENE, SCENE, 1024));
        let c = cone(&g, SCENE);
        let fov = 2.0 * c.tan_half.atan();
        let sphere = Mat4::perspective_rh(fov, 1.0, c.near, c.far);
        assert!(
            l.camera.proj.abs_diff_eq(sphere, 1e-5),
            "{:?} against {sphere:?}",
            l.camera.proj
        );
        assert!((l.cone_share - 1.0).abs() < 1e-6);
        assert!((l.camera.focal_px - 1024.0 / (2.0 * c.tan_half)).abs() < 1e-3);
    }

    #[test]
    fn the_window_holds_every_receiver_and_the_pcf_margin() {
        let g = groom(&[]);
        let receivers: Vec<Vec3> = corners((Vec3::new(-0.2, 0.5, -0.3), Vec3::new(0.4, 1.2, 0.1))).to_vec();
        let fit = LightFit {
            receivers: receivers.clone(),
            ..LightFit::whole(SCENE, SCENE, 512)
        };
        let l = light_setup(&g, &fit);
        assert!(l.cone_share < 0.5, "a small box takes a small window: {}", l.cone_share);
        let m = l.camera.proj * l.camera.view;
        let margin = 2.0 * window_margin(&g) / 512.0;
        for p in &receivers {
            let clip = m * p.extend(1.0);
            let ndc = glam::Vec2::new(clip.x, clip.y) / clip.w;
            assert!(ndc.abs().max_element() <= 1.0 - margin + 1e-4, "{p} at {ndc}");
            assert!(
                (0.0..=1.0).contains(&(clip.z / clip.w)),
                "{p} depth {}",
                clip.z / clip.w
            );
        }
        // The depth layout is the sphere's: the same near, far and layers whatever the window.
        let whole = light_setup(&g, &LightFit::whole(SCENE, SCENE, 512));
        assert_eq!(
            (l.camera.near, l.camera.far, l.step),
            (whole.camera.near, whole.camera.far, whole.step)
        );
        assert!(l.camera.view.abs_diff_eq(whole.camera.view, 1e-6));
    }

    #[test]
    fn a_receiver_behind_the_light_keeps_the_whole_cone() {
        let g = groom(&["light.position=(0, 0, 0)"]);
        let fit = LightFit {
            receivers: vec![Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0)],
            ..LightFit::whole(SCENE, SCENE, 256)
        };
        assert_eq!(light_setup(&g, &fit).cone_share, 1.0);
    }

    #[test]
    fn a_box_clipped_by_a_view_volume_keeps_the_part_inside() {
        let camera = Camera::orbit(&groom(&[]).camera, 320, 180);
        let planes = crate::render::camera::view_planes(camera.proj * camera.view);
        let inside = (Vec3::splat(-0.1), Vec3::splat(0.1));
        let mut got = clip_box(inside, &planes, 0.0);
        got.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
        got.dedup_by(|a, b| a.abs_diff_eq(*b, 1e-6));
        assert_eq!(got.len(), 8, "a box inside is its own corners: {got:?}");
        // A box reaching far to one side: no point of the clip lies outside the volume.
        let wide = (Vec3::new(-100.0, -0.1, -0.1), Vec3::new(0.1, 0.1, 0.1));
        let clipped = clip_box(wide, &planes, 0.0);
        assert!(!clipped.is_empty());
        for p in &clipped {
            for q in &planes {
                assert!(Vec3::from_slice(&q[..3]).dot(*p) + q[3] >= -1e-3, "{p} outside {q:?}");
            }
        }
        let lo = clipped.iter().map(|p| p.x).fold(f32::MAX, f32::min);
        assert!(lo > -10.0, "the clip ends where the view does: {lo}");
        // A box wholly outside: nothing; grown planes take it back in.
        let beside = (Vec3::new(-100.0, -0.1, -0.1), Vec3::new(-99.0, 0.1, 0.1));
        assert!(clip_box(beside, &planes, 0.0).is_empty());
        assert!(!clip_box(beside, &planes, 1000.0).is_empty());
    }

    #[test]
    fn auto_puts_at_most_the_stated_texels_across_the_hair() {
        let (lo, hi) = MapSize::AUTO_MAP_SIZES;
        for (px, share) in [
            (600.0, 0.8),
            (1080.0, 1.0),
            (60.0, 0.9),
            (300.0, 0.1),
            (1.0, 1.0),
            (5000.0, 0.5),
        ] {
            let n = auto_map_size(px, share);
            assert!(n.is_power_of_two() && (lo..=hi).contains(&n), "{px} px, {share}: {n}");
            let texels = n as f32 * share;
            assert!(
                n == lo || texels <= MapSize::AUTO_TEXELS_PER_PIXEL * px,
                "{px} px, {share}: {n}² puts {texels} texels across"
            );
            assert!(
                n == hi || 2.0 * texels > MapSize::AUTO_TEXELS_PER_PIXEL * px,
                "{px} px: {n}² is not the largest"
            );
        }
        assert_eq!(auto_map_size(0.0, 0.0), lo);
        assert_eq!(auto_map_size(f32::NAN, 1.0), lo);
    }
}
