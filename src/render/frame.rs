//! The frame: a prepared scene + render request in; the requested image layers, the plan that ran and every pass with why and time out.
//!
//! Read `frame` top to bottom: it is the whole frame, pass by pass, in data-flow order, each pass a function of
//! render/passes/ with a typed output. What runs is decided before any GPU work, by the `FramePlan` (plan.rs).

use super::context::{Gpu, GpuError};
use super::passes::{
    self, deep, floor, fragment_lists, hair, interpolate, interpolate::Interpolate, light_maps, occlusion, peel,
    readback, scalp, shade, shadow_lookup, shadow_view, weighted, FrameCtx, Pipelines,
};
use super::plan::{Caps, FramePlan, HairPath, Rasterizer};
use super::record::{Frame, Pass, PassId, Request};
use super::scene::{ScalpMesh, SceneGpu};
use super::shadow;
use super::timeline::Timeline;
use crate::groom::schema::Groom;
use crate::groom::Scene;
use crate::twin::interpolate::InterpolateParams;
use std::sync::Mutex;
use std::time::Instant;

/// How far past its guides a strand reaches, in units of `noise_amplitude x max_length` (the interpolation's noise
/// displacement peaks below it; the bounds only need to hold every strand).
const NOISE_REACH: f32 = 1.5;

/// Pipelines and the device.
pub struct Renderer {
    /// The device.
    pub gpu: Gpu,
    pipes: Pipelines,
    /// Strand-chunk cap (None: the adapter's binding limit decides).
    pub max_chunk_strands: Option<u32>,
    timeline: Mutex<Timeline>,
}

impl Renderer {
    /// Build every pipeline on `gpu`.
    pub fn new(gpu: Gpu) -> Result<Renderer, GpuError> {
        let pipes = gpu.scoped("pipelines", || Pipelines::new(&gpu))?;
        let timeline = Mutex::new(Timeline::new(&gpu));
        Ok(Renderer {
            gpu,
            pipes,
            timeline,
            max_chunk_strands: None,
        })
    }

    /// What the adapter can do that changes a frame's plan.
    pub fn caps(&self) -> Caps {
        Caps {
            int64_atomics: self.pipes.compute_raster.is_some(),
            max_binding_bytes: self.gpu.max_binding_bytes(),
        }
    }

    /// The plan of a frame, without running it (`--explain` and the tests read it; `render` runs it).
    pub fn plan(&self, groom: &Groom, scene: &SceneGpu, request: &Request) -> FramePlan {
        FramePlan::new(groom, request, &scene.shape(), &self.caps())
    }

    /// Upload a scene and interpolate its strands (the `interpolate` pass).
    pub fn prepare(&self, scene: &Scene) -> Result<(SceneGpu, Pass), GpuError> {
        let t = Instant::now();
        let guides = Interpolate::upload(&self.gpu, &scene.guides);
        let (strands, interpolation) = Interpolate::allocate(
            &self.gpu,
            &guides,
            &InterpolateParams::from_groom(&scene.loaded.groom),
            self.max_chunk_strands,
        )?;
        self.gpu.wait();
        let why = format!(
            "{} guides uploaded, {} strands x {} vertices allocated in {} chunk(s): each frame interpolates the prefix \
             of the rank order it draws",
            guides.count,
            strands.strands,
            strands.vertices_per_strand,
            strands.chunks.len()
        );
        let pass = Pass::wall(PassId::Interpolate, why, t.elapsed().as_secs_f64() * 1e3);
        let scalp = ScalpMesh::upload(&self.gpu, &scene.mesh);
        let s = &scene.loaded.groom.strands;
        let set = &scene.guides;
        // The widest strand: the groom's radius, or an imported file's widths (per guide, per point).
        let max_radius = set
            .radius
            .iter()
            .chain(&set.point_radius)
            .copied()
            .filter(|r| r.is_finite())
            .fold(s.radius, f32::max);
        let grow = s.spread + s.noise_amplitude * s.max_length * NOISE_REACH + max_radius;
        let (lo, hi) = scene.guides.bounds();
        let hair_bounds = (lo - grow, hi + grow);
        let scene_bounds = shadow::bounds(
            [hair_bounds.0, hair_bounds.1]
                .into_iter()
                .chain(scene.mesh.positions.iter().copied()),
        );
        let g = &scene.loaded.groom;
        let mean_length = if set.lengths.is_empty() {
            0.0
        } else {
            set.lengths.iter().map(|&l| l as f64).sum::<f64>() as f32 / set.lengths.len() as f32
        };
        let curl = if g.curl.radius > 0.0 { g.curl.frequency } else { 0.0 };
        let frizz = if g.frizz.amplitude > 0.0 {
            g.frizz.frequency
        } else {
            0.0
        };
        let turn = crate::twin::lod::guide_turn(&set.points, set.control_points, s.vertices);
        let wave_turn = crate::twin::lod::wave_turn(curl.max(frizz), s.vertices);
        let max_guide = set.lengths.iter().copied().fold(0.0f32, f32::max);
        let wave_amplitude = g.curl.radius.max(0.0) + g.frizz.amplitude.max(0.0) * max_guide;
        // A strand follows its guide within `grow` and the waves' amplitude: its path is at most the guide's plus twice
        // that, over its segments, doubled for what noise and curl add between two vertices.
        let segment_reach =
            2.0 * (max_guide + 2.0 * (grow + wave_amplitude)) / s.vertices.saturating_sub(1).max(1) as f32;
        Ok((
            SceneGpu {
                guides,
                strands,
                interpolation,
                scalp,
                hair_bounds,
                scene_bounds,
                mean_length,
                turn,
                wave_turn,
                wave_amplitude,
                max_radius,
                segment_reach,
            },
            pass,
        ))
    }

    /// Read back the vertex shading stage's radiance per strand vertex (written by the last frame rendered with shading.rate = vertex).
    pub fn read_strand_colors(&self, scene: &SceneGpu) -> Result<Vec<[f32; 4]>, GpuError> {
        let mut colors = Vec::new();
        for c in &scene.strands.chunks {
            colors.extend(bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(
                &self.gpu.read_buffer(&c.colors, c.colors.size())?,
            ));
        }
        Ok(scene
            .strands
            .in_groom_order(&colors, scene.strands.vertices_per_strand as usize))
    }

    /// Read back the shadow_strands stage's transmittance per strand vertex (only the vertices the light drew are written; the rest keep their last value, 1 at first).
    pub fn read_strand_transmittance(&self, scene: &SceneGpu) -> Result<Vec<f32>, GpuError> {
        let mut t = Vec::new();
        for c in &scene.strands.chunks {
            t.extend(bytemuck::pod_collect_to_vec::<u8, f32>(
                &self.gpu.read_buffer(&c.transmittance, c.transmittance.size())?,
            ));
        }
        Ok(scene
            .strands
            .in_groom_order(&t, scene.strands.vertices_per_strand as usize))
    }

    /// Read back every interpolated strand (tests compare it with the CPU twin).
    pub fn read_strands(
        &self,
        scene: &SceneGpu,
    ) -> Result<(Vec<crate::gpu::types::StrandVertex>, Vec<crate::gpu::types::StrandAttr>), GpuError> {
        self.pipes.interpolate.fill_all(&self.gpu, scene);
        Interpolate::read_back(&self.gpu, &scene.strands)
    }

    /// Read back every strand vertex's look (empty when the guides carry none along them; tests compare it with the CPU
    /// twin).
    pub fn read_strand_looks(&self, scene: &SceneGpu) -> Result<Vec<crate::gpu::types::VertexLook>, GpuError> {
        self.pipes.interpolate.fill_all(&self.gpu, scene);
        Interpolate::read_looks(&self.gpu, &scene.strands)
    }

    /// Run a frame's scalp and occlusion passes only and read back what the occlusion pass computed (the scalp's depth,
    /// the pyramid, each chunk's hidden bits: tests compare them with the CPU twin, src/twin/occlusion.rs).
    pub fn read_occlusion(
        &self,
        groom: &Groom,
        scene: &SceneGpu,
        req: &Request,
    ) -> Result<occlusion::Readback, GpuError> {
        self.gpu.scoped("occlusion", || {
            let plan = self.plan(groom, scene, req);
            let ctx = FrameCtx::begin(&self.gpu, &self.pipes, &self.timeline, groom, scene, &plan, req);
            interpolate::run(&ctx);
            let scalp = scalp::run(&ctx, &self.pipes.no_shadows);
            let read = occlusion::run(&ctx, &scalp).read_back(&ctx, &scalp);
            ctx.finish()?;
            read
        })?
    }

    /// Render one frame of a prepared scene.
    pub fn render(&self, groom: &Groom, scene: &SceneGpu, request: &Request) -> Result<Frame, GpuError> {
        self.gpu.scoped("frame", || self.frame(groom, scene, request))?
    }

    /// The frame, pass by pass.
    fn frame(&self, groom: &Groom, scene: &SceneGpu, req: &Request) -> Result<Frame, GpuError> {
        let compiled_at_start = self.pipes.compiles.snapshot();
        let plan = self.plan(groom, scene, req);
        let ctx = FrameCtx::begin(&self.gpu, &self.pipes, &self.timeline, groom, scene, &plan, req);

        // The strands this frame draws that no earlier frame interpolated.
        interpolate::run(&ctx);

        // Light: the deep opacity maps (every strand drawn, hidden ones too: they still shadow).
        let maps = plan
            .light
            .as_ref()
            .map(|light| light_maps::run(&ctx, light))
            .transpose()?;
        let shadows = maps.as_ref().unwrap_or(&self.pipes.no_shadows);

        // Camera: the scalp bounds every hair layer, and the strands wholly behind it skip every pass below.
        let scalp = scalp::run(&ctx, shadows);
        let occluded = plan.occlusion.then(|| occlusion::run(&ctx, &scalp));
        // What every hair pass reads per strand vertex; then the hair by the planned transparency path.
        if plan.shadow_lookup {
            shadow_lookup::run(&ctx, shadows);
        }
        if plan.shade_vertices {
            shade::run(&ctx, shadows);
        }
        // The deep image's exact samples: read before a hair path draws into the scalp's colour.
        let deep_exact = if plan.deep_exact {
            Some(deep::exact(&ctx, &scalp)?)
        } else {
            None
        };
        // The deep image from the peel's layers needs the scalp's own depth, which the peel's targets overwrite.
        let peel_scalp = if plan.deep_peel {
            Some(deep::ScalpDepth::read(&ctx, &scalp)?)
        } else {
            None
        };
        let hair = match &plan.hair {
            HairPath::Opaque => hair::run(&ctx, true, scalp, shadows),
            HairPath::AlphaBlend => hair::run(&ctx, false, scalp, shadows),
            HairPath::Weighted => weighted::run(&ctx, scalp, shadows),
            HairPath::FragmentLists => match deep_exact.as_ref().filter(|_| plan.exact_from_deep) {
                Some(image) => fragment_lists::from_deep(&ctx, scalp, image),
                None => fragment_lists::run(&ctx, scalp, shadows)?,
            },
            HairPath::DepthPeel { layers, raster } => match (raster.raster, &self.pipes.compute_raster) {
                (Rasterizer::Compute, Some(stage)) => peel::compute(&ctx, stage, *layers, scalp),
                _ => peel::raster(
                    &ctx,
                    peel::Loop::DepthPeel {
                        layers: *layers,
                        why_raster: raster.reason(),
                    },
                    scalp,
                    shadows,
                )?,
            },
        };
        let hair = hair::depth(&ctx, hair);

        // Outside the frame's time: the raster floor, alone.
        let floor_ms = plan.floor.then(|| floor::run(&ctx));

        // Extra layers: the exact composite and the shadow view.
        let exact = match (plan.exact_layer, deep_exact.as_ref().filter(|_| plan.exact_from_deep)) {
            (true, Some(image)) => Some(fragment_lists::composite_deep(&ctx, image)),
            (true, None) => Some(fragment_lists::exact_layer(&ctx, shadows)?),
            _ => None,
        };
        let shadow_view = if plan.shadow_view {
            maps.as_ref().map(|m| shadow_view::run(&ctx, m))
        } else {
            None
        };

        // Read back and composite what was asked for.
        let read = readback::run(
            &ctx,
            readback::Outputs {
                hair,
                exact,
                shadow_view,
                maps: maps.as_ref(),
                peel_scalp,
            },
        )?;
        let occluded = occluded.map(|o| o.read(&ctx)).transpose()?;
        let mut passes = ctx.finish()?;
        if let (Some(hidden), Some(pass)) = (&occluded, passes.iter_mut().find(|p| p.id == PassId::Occlusion)) {
            pass.why = format!(
                "{} of {} drawn strands wholly behind the scalp, skipped by the camera's hair passes; {}",
                hidden.iter().sum::<u64>(),
                plan.lod.drawn(),
                pass.why
            );
        }
        let (built, compiled_ms) = self.pipes.compiles.snapshot();
        if built > compiled_at_start.0 {
            let why = format!("{} pipeline variant(s) built on first use (once per renderer, for this frame's shading model and rate)", built - compiled_at_start.0);
            passes.push(Pass::wall(PassId::Compile, why, compiled_ms - compiled_at_start.1));
        }
        let shadow_map_size = plan.light.as_ref().map_or(0, |l| l.map_size);
        Ok(Frame {
            width: req.width,
            height: req.height,
            layers: read.layers,
            shadow_map_size,
            passes,
            floor_ms,
            peel_layers: read.peel_layers,
            deep_exact,
            deep_peel: read.deep_peel,
            occluded,
            plan: Some(plan),
        })
    }
}

/// The CPU composites (re-exported for tests).
pub use passes::composite::{composite_under, composite_weighted};
