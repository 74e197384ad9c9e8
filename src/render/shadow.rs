//! Deep opacity map setup: light position + hair and scalp bounds + groom shadow settings in, the light camera, layer boundaries and map textures out.
//!
//! Layer boundaries are relative to the hair's depth extent seen from the light, so a
//! groom scaled by 100 shadows the same way: layer k ends at
//! `(2^(k+1) - 1) x layer_size x extent` beyond Z0 (the seed's {1, 3, 7} x 0.0005 at its scale),
//! or, for many_layers, at `(k + 1) x extent / 64`. The passes run in render/passes/light_maps.rs.

use super::camera::Camera;
use super::context::Gpu;
use super::targets::{Target, TexturePool, COLOR_FORMAT, DEPTH_FORMAT};
use crate::groom::schema::{Groom, ShadowMethod};
use glam::{Mat4, Vec3};

/// Layers of the many_layers opacity map.
pub const REFERENCE_LAYERS: u32 = crate::groom::schema::MANY_LAYERS_SHADOW_LAYERS;
/// Layers written per opacity pass (two RGBA targets).
pub const LAYERS_PER_PASS: u32 = 8;

/// The light's camera and the layer layout.
#[derive(Clone, Copy, Debug)]
pub struct LightSetup {
    /// Camera at the light looking at the scene's bounding sphere.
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

/// The light camera and layers for a groom, from the hair bounds and the scene (hair + scalp) bounds.
pub fn light_setup(g: &Groom, hair: (Vec3, Vec3), scene: (Vec3, Vec3)) -> LightSetup {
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
    let view = Mat4::look_at_rh(light, center, up);
    let half_angle = if distance > radius * 1.001 {
        (radius / distance).asin()
    } else {
        85f32.to_radians()
    };
    let fov = (2.0 * half_angle * 1.02).min(170f32.to_radians());
    let near = (distance - radius).max(distance * 1e-4).max(1e-6);
    let far = (distance + radius).max(near * 1.001);
    let proj = Mat4::perspective_rh(fov, 1.0, near, far);
    let size = g.shadows.map_size;
    let camera = Camera {
        view,
        proj,
        eye: light,
        focal_px: size as f32 / (2.0 * (fov * 0.5).tan()),
        near,
        far,
    };
    // Depth extent of the hair's bounding box corners along the light's view axis.
    let depths = corners(hair).map(|c| -(view.transform_point3(c)).z).into_iter();
    let (dmin, dmax) = depths.fold((f32::MAX, f32::MIN), |(a, b), d| (a.min(d), b.max(d)));
    let extent = (dmax - dmin).max(1e-9);
    let layers = layer_count(g);
    match g.shadows.method {
        ShadowMethod::DeepOpacity => LightSetup {
            camera,
            extent,
            layers,
            spacing: 0,
            step: g.shadows.layer_size * extent,
            map_size: size,
        },
        ShadowMethod::ManyLayers => LightSetup {
            camera,
            extent,
            layers,
            spacing: 1,
            step: extent / layers as f32,
            map_size: size,
        },
    }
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
