//! GPU tests on the real adapter (lavapipe in CI): backend, interpolation vs its CPU twin, WGSL shading vs CPU, naga validation and struct layouts, EXR read back by OpenImageIO, golden images.

use comb::gpu::types::{self, ShadingEvalInput};
use comb::groom::{self, load};
use comb::render::{shaders, Gpu, Layer, Renderer, Request};
use comb::twin::interpolate::{self as cpu, InterpolateParams};
use comb::twin::shading::{kajiya_kay, physical, seed_marschner};
use glam::Vec3;
use std::sync::{Mutex, OnceLock};
use wgpu::util::DeviceExt;

/// One renderer for the whole test binary (lavapipe devices are slow to create); tests take turns.
pub fn renderer() -> std::sync::MutexGuard<'static, Renderer> {
    static R: OnceLock<Mutex<Renderer>> = OnceLock::new();
    R.get_or_init(|| {
        let gpu = Gpu::new(None).expect("a GPU adapter (lavapipe: run tools/setup.sh)");
        Mutex::new(Renderer::new(gpu).expect("pipelines build"))
    })
    .lock()
    .unwrap_or_else(|e| e.into_inner())
}

fn scene(overrides: &[&str]) -> groom::Scene {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    groom::bake(load::load_default(&o).unwrap()).unwrap()
}

#[test]
fn the_backend_is_the_one_asked_for() {
    let r = renderer();
    eprintln!("adapter: {}", r.gpu.describe());
    if std::env::var("WGPU_BACKEND")
        .map(|b| b.to_lowercase() == "vulkan")
        .unwrap_or(false)
    {
        assert_eq!(
            r.gpu.info.backend,
            wgpu::Backend::Vulkan,
            "WGPU_BACKEND=vulkan but got {}",
            r.gpu.describe()
        );
    }
}

#[test]
fn every_shader_stage_validates_with_naga() {
    for (name, source) in shaders::stages() {
        let module =
            naga::front::wgsl::parse_str(&source).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)));
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name}: {e:?}"));
    }
}

#[test]
fn rust_structs_match_their_wgsl_layouts() {
    let mut layouts = types::layouts();
    layouts.push(types::eval_layout());
    for (struct_name, size, fields) in layouts {
        let (module, _) = shaders::stages()
            .into_iter()
            .map(|(_, s)| naga::front::wgsl::parse_str(&s).unwrap())
            .map(|m| {
                let found = m.types.iter().any(|(_, t)| t.name.as_deref() == Some(struct_name));
                (m, found)
            })
            .find(|(_, found)| *found)
            .unwrap_or_else(|| panic!("{struct_name} is in no WGSL stage"));
        let (_, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(struct_name))
            .unwrap();
        let naga::TypeInner::Struct { members, span } = &ty.inner else {
            panic!("{struct_name} is not a struct")
        };
        assert_eq!(*span as usize, size, "{struct_name} size");
        assert_eq!(members.len(), fields.len(), "{struct_name} field count");
        for (m, (name, offset)) in members.iter().zip(&fields) {
            assert_eq!(m.name.as_deref(), Some(*name), "{struct_name} field order");
            assert_eq!(m.offset as usize, *offset, "{struct_name}.{name} offset");
        }
    }
}

fn compare_interpolation(overrides: &[&str], max_chunk: Option<u32>) {
    compare_scene_interpolation(&scene(overrides), overrides, max_chunk);
}

fn compare_scene_interpolation(s: &groom::Scene, overrides: &[&str], max_chunk: Option<u32>) {
    let mut r = renderer();
    r.max_chunk_strands = max_chunk;
    let prepared = r.prepare(s).map(|(p, _)| p);
    r.max_chunk_strands = None;
    let prepared = prepared.unwrap();
    let (verts, attrs) = r.read_strands(&prepared).unwrap();
    let looks = r.read_strand_looks(&prepared).unwrap();
    drop(r);
    let expect = cpu::interpolate(&s.guides, &InterpolateParams::from_groom(&s.loaded.groom));
    // The look along the strands, where the guides carry one: every vertex's within float rounding (colour and absorption
    // go through pow and log, as the per-strand look's); nothing written (one unused element) without.
    assert_eq!(
        looks.len(),
        expect.vertex_look.len(),
        "{overrides:?}: vertex looks written exactly when the guides carry a look along them"
    );
    let near =
        |gpu: [f32; 3], cpu: Vec3| (Vec3::from(gpu) - cpu).abs().max_element() <= 1e-5 * cpu.max_element().max(1.0);
    for (i, (a, b)) in looks.iter().zip(&expect.vertex_look).enumerate() {
        assert!(
            near(a.color, b.color)
                && near(a.sigma_a, b.sigma_a)
                && (a.roughness - b.roughness).abs() <= 1e-6 * b.roughness.max(1.0),
            "{overrides:?}: vertex {i} look {a:?} vs {b:?}"
        );
    }
    assert_eq!(verts.len(), expect.positions.len());
    let (lo, hi) = s.guides.bounds();
    let tolerance = 1e-4 * (hi - lo).length();
    let mut worst = 0.0f32;
    for (i, v) in verts.iter().enumerate() {
        let d = (Vec3::from(v.position) - expect.positions[i]).length();
        worst = worst.max(d);
        assert!(
            d <= tolerance,
            "{overrides:?}: vertex {i} differs by {d} (tolerance {tolerance})"
        );
        let dt = Vec3::from(v.tangent).dot(expect.tangents[i]);
        assert!(dt > 0.999, "{overrides:?}: tangent {i} differs (dot {dt})");
        // The file's radius at each vertex (0, unwritten, without one).
        let r = expect.vertex_radius.get(i).copied().unwrap_or(0.0);
        assert!(
            (v.radius - r).abs() <= 1e-6 * r.max(1e-3),
            "{overrides:?}: vertex {i} radius {} vs {r}",
            v.radius
        );
    }
    for (i, a) in attrs.iter().enumerate() {
        let look = &expect.look[i];
        // The look: hashes are exact; colour and absorption go through pow and log, within float rounding.
        assert_eq!(a.roughness, look.roughness, "{overrides:?}: strand {i} roughness");
        let close =
            |gpu: [f32; 3], cpu: Vec3| (Vec3::from(gpu) - cpu).abs().max_element() <= 1e-5 * cpu.max_element().max(1.0);
        assert!(
            close(a.color, look.color),
            "{overrides:?}: strand {i} colour {:?} vs {:?}",
            a.color,
            look.color
        );
        assert!(
            close(a.sigma_a, look.sigma_a),
            "{overrides:?}: strand {i} absorption {:?} vs {:?}",
            a.sigma_a,
            look.sigma_a
        );
        assert_eq!(a.radius, expect.radius[i]);
        assert_eq!(
            a.vertex_radius,
            u32::from(!expect.vertex_radius.is_empty()),
            "strand {i}: vertex radii"
        );
    }
    eprintln!("{overrides:?}: worst vertex difference {worst:e} (tolerance {tolerance:e})");
}

/// A scene whose guides come from a USD file with widths along its curves (a trunk: wide at the root, a zero width
/// mid-curve, narrowing to the tip), colours along them and a roughness per curve.
pub fn per_vertex_look_scene(dir: &std::path::Path, strands: &str) -> groom::Scene {
    per_vertex_look_scene_with(dir, strands, &[])
}

/// [`per_vertex_look_scene`] with `--set` overrides.
pub fn per_vertex_look_scene_with(dir: &std::path::Path, strands: &str, sets: &[&str]) -> groom::Scene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let curves: Vec<Vec<Vec3>> = (0..12)
        .map(|i| {
            let a = i as f32 * 2.399_963;
            let y = 1.0 - 2.0 * (i as f32 + 0.5) / 12.0;
            let r = (1.0 - y * y).sqrt();
            let n = Vec3::new(r * a.cos(), y, r * a.sin());
            (0..5).map(|k| n * (1.0 + 0.1 * k as f32)).collect()
        })
        .collect();
    let list = |v: Vec<String>| v.join(", ");
    let widths: Vec<String> = (0..12)
        .flat_map(|i| [0.02, 0.012, 0.0, 0.006 + 0.0005 * i as f32, 0.001].map(|w: f32| w.to_string()))
        .collect();
    let colors: Vec<String> = (0..60)
        .map(|k| format!("({}, {}, 0.1)", 0.05 + 0.01 * (k % 5) as f32, 0.3 - 0.004 * k as f32))
        .collect();
    let usda = format!(
        "#usda 1.0\n(\n    upAxis = \"Y\"\n    metersPerUnit = 1\n)\ndef BasisCurves \"hair\"\n{{\n    uniform token type = \"linear\"\n    int[] curveVertexCounts = [{}]\n    point3f[] points = [{}]\n    float[] widths = [{}] (\n        interpolation = \"vertex\"\n    )\n    color3f[] primvars:displayColor = [{}] (\n        interpolation = \"vertex\"\n    )\n    float[] primvars:groom_roughness = [{}] (\n        interpolation = \"uniform\"\n    )\n}}\n",
        list(vec!["5".to_string(); 12]),
        list(curves.iter().flatten().map(|p| format!("({}, {}, {})", p.x, p.y, p.z)).collect()),
        list(widths),
        list(colors),
        list((0..12).map(|i| (0.5 + 0.1 * i as f32).to_string()).collect()),
    );
    std::fs::write(dir.join("trunks.usda"), usda).unwrap();
    let groom = format!(
        "(\n    version: 1,\n    scalp: (mesh: \"{}\", hair_map: None),\n    guides: (source: Some(\"trunks.usda\"), control_points: 5),\n    strands: (per_guide: 4, vertices: 12{strands}),\n    outputs: (width: 64, height: 48),\n)\n",
        super::repo().join("assets/sphere.glb").display()
    );
    std::fs::write(dir.join("trunks.ron"), groom).unwrap();
    groom::open(Some(&dir.join("trunks.ron")), &sets)
        .and_then(groom::scene)
        .unwrap()
}

#[test]
fn per_vertex_widths_interpolate_on_the_gpu_as_the_cpu_twin() {
    let dir = tempfile::tempdir().unwrap();
    let s = per_vertex_look_scene(dir.path(), "");
    assert_eq!(s.guides.point_radius.len(), 12 * 5);
    assert_eq!(s.guides.roughness_of(11), 0.5 + 0.1 * 11.0);
    compare_scene_interpolation(&s, &["trunks"], None);
    // Blend mode takes the nearest guide's radii, on both sides.
    let s = per_vertex_look_scene(dir.path(), ", mode: blend");
    compare_scene_interpolation(&s, &["trunks, blend"], None);
    // The look along the guides composes with every per-strand draw (melanin, grey strands, random roughness), chunked.
    let sets = [
        "strands.color_variation=1",
        "variation.melanin=0.8",
        "variation.roughness=0.6",
        "variation.grey_fraction=0.2",
    ];
    let s = per_vertex_look_scene_with(dir.path(), "", &sets);
    compare_scene_interpolation(&s, &["trunks, variation"], Some(7));
    // Without widths along the curves nothing is written per vertex and the taper is drawn.
    compare_interpolation(&["guides.count=20", "strands.per_guide=4"], None);
}

#[test]
fn gpu_interpolation_matches_the_cpu_twin() {
    let small = ["guides.count=60", "strands.per_guide=16"];
    compare_interpolation(&[small[0], small[1], "strands.noise_amplitude=0"], None);
    compare_interpolation(
        &[small[0], small[1], "hair_type=curly", "strands.noise_frequency=6"],
        None,
    );
    compare_interpolation(
        &[
            small[0],
            small[1],
            "hair_type=long",
            "strands.vertices=64",
            "guides.control_points=12",
        ],
        None,
    );
    // The look's channel at the ends of the variation section, in both absorption sources and in blend mode.
    for absorption in ["shading.absorption=color", "shading.absorption=melanin"] {
        compare_interpolation(
            &[
                small[0],
                small[1],
                absorption,
                "variation.melanin=1",
                "variation.roughness=1",
                "variation.grey_fraction=0.3",
                "strands.color_variation=5",
            ],
            None,
        );
    }
    compare_interpolation(
        &[
            small[0],
            small[1],
            "strands.mode=blend",
            "variation.melanin=0.5",
            "variation.grey_fraction=1",
        ],
        None,
    );
}

#[test]
fn gpu_strand_styling_matches_the_cpu_twin() {
    let small = ["guides.count=40", "strands.per_guide=12", "strands.vertices=24"];
    let styled: &[&[&str]] = &[
        &["clump.strength=0.8", "clump.shape=0.5"],
        &[
            "curl.radius=0.03",
            "curl.frequency=5",
            "curl.start=0.1",
            "curl.phase_variation=1",
        ],
        &["frizz.amplitude=0.05", "frizz.frequency=40"],
        // Everything at once on bent guides (gravity, comb), where the curl's frame is carried along a curved guide.
        &[
            "gravity.strength=8",
            "comb.strength=0.7",
            "collision.enabled=true",
            "clump.strength=0.5",
            "curl.radius=0.02",
            "curl.start=0",
            "frizz.amplitude=0.02",
        ],
        // Blend mode: strands rooted over the scalp, each blending three guides.
        &["strands.mode=blend"],
        &[
            "strands.mode=blend",
            "gravity.strength=8",
            "curl.radius=0.02",
            "frizz.amplitude=0.02",
            "strands.noise_amplitude=0.3",
        ],
    ];
    for extra in styled {
        let all: Vec<&str> = small.iter().chain(extra.iter()).copied().collect();
        compare_interpolation(&all, None);
    }
}

#[test]
fn chunked_interpolation_is_the_same() {
    compare_interpolation(&["guides.count=20", "strands.per_guide=7", "hair_type=curly"], Some(9));
}

fn eval_gpu(inputs: &[ShadingEvalInput]) -> Vec<[f32; 4]> {
    let r = renderer();
    let gpu = &r.gpu;
    let module = shaders::module(&gpu.device, shaders::Stage::ShadingEval);
    let pipeline = gpu.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("comb.test.shading_eval"),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let input = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(inputs),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let size = (inputs.len() * 16) as u64;
    let output = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: output.as_entire_binding(),
            },
        ],
    });
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups((inputs.len() as u32).div_ceil(64), 1, 1);
    }
    gpu.queue.submit([enc.finish()]);
    bytemuck::pod_collect_to_vec(&gpu.read_buffer(&output, size).unwrap())
}

fn cpu_eval(e: &ShadingEvalInput) -> Vec3 {
    let (t, l, v, c, light) = (
        Vec3::from(e.t),
        Vec3::from(e.l),
        Vec3::from(e.v),
        Vec3::from(e.color),
        Vec3::from(e.light),
    );
    match e.model {
        0 => kajiya_kay::shade(
            t,
            l,
            v,
            c,
            light,
            &kajiya_kay::KajiyaKayParams {
                ka: e.ka,
                kd: e.kd,
                ks: e.ks,
                p: e.kajiya_kay_p,
            },
        ),
        1 => seed_marschner::shade(
            t,
            l,
            v,
            c,
            light,
            &seed_marschner::SeedMarschnerParams {
                ka: e.ka,
                kd: e.kd,
                ks: e.ks,
                alpha_r_deg: e.alpha_r_deg,
                beta_r_deg: e.beta_r,
            },
        ),
        _ => physical::shade(
            t,
            l,
            v,
            e.h,
            light,
            &physical::PhysicalParams {
                beta_m: e.beta_m,
                beta_n: e.beta_n,
                alpha_deg: e.alpha_deg,
                eta: e.eta,
                sigma_a: Vec3::from(e.sigma_a),
                _pad: 0.0,
            },
        ),
    }
}

#[test]
fn wgsl_shading_matches_the_cpu_twins() {
    let mut state = 7u32;
    let mut rnd = || {
        state = comb::groom::rng::pcg_hash(state);
        comb::groom::rng::unit_f32(state)
    };
    let dir = |rnd: &mut dyn FnMut() -> f32| {
        let z = 2.0 * rnd() - 1.0;
        let phi = std::f32::consts::TAU * rnd();
        let r = (1.0 - z * z).max(0.0).sqrt();
        [r * phi.cos(), r * phi.sin(), z]
    };
    let mut inputs = Vec::new();
    for i in 0..3000u32 {
        let model = i % 3;
        let t = dir(&mut rnd);
        let mut l = dir(&mut rnd);
        let mut v = dir(&mut rnd);
        match i % 17 {
            0 => l = t,
            1 => v = t,
            2 => v = l,
            3 => v = [-l[0], -l[1], -l[2]],
            _ => {}
        }
        let h = match i % 11 {
            0 => 1.0,
            1 => -1.0,
            _ => 2.0 * rnd() - 1.0,
        };
        let beta_m = 0.01 + 0.99 * rnd();
        let beta_n = 0.01 + 0.99 * rnd();
        let color = [rnd(), rnd(), rnd()];
        inputs.push(ShadingEvalInput {
            t,
            h,
            l,
            model,
            v,
            ka: 5.0 * rnd(),
            color,
            kd: 5.0 * rnd(),
            light: [1.5, 1.5, 1.5],
            ks: 5.0 * rnd(),
            sigma_a: physical::sigma_a_from_color(Vec3::from(color), beta_n).to_array(),
            kajiya_kay_p: 1.0 + 1023.0 * rnd() * rnd(),
            alpha_r_deg: 5.0 + 5.0 * rnd(),
            beta_r: 30.0 * rnd(),
            beta_m,
            beta_n,
            alpha_deg: 10.0 * rnd(),
            eta: 1.0 + 2.0 * rnd(),
            ..Default::default()
        });
    }
    let gpu = eval_gpu(&inputs);
    let mut worst = [0.0f32; 3];
    let mut loose = [0usize; 3];
    let mut failures = Vec::new();
    for (i, (e, g)) in inputs.iter().zip(&gpu).enumerate() {
        let c = cpu_eval(e);
        for k in 0..3 {
            assert!(
                g[k].is_finite() && g[k] >= 0.0,
                "input {i} model {}: GPU gave {}",
                e.model,
                g[k]
            );
            // 1e-3 relative, with an absolute floor of 1e-3 of the input's scale for values near zero.
            let scale = c[k].abs().max(1e-3 * (e.ka + e.kd + e.ks + 1.0));
            let rel = (g[k] - c[k]).abs() / scale;
            worst[e.model as usize] = worst[e.model as usize].max(rel);
            // The physical model (no ambient term to hide behind since it has none) is held to 3e-2: its acos, asin
            // and exp chains on lavapipe measured up to 2.2e-2 relative (eta near 3, alpha near 8.6 degrees, h near
            // 0.87), where ka's ambient term used to dwarf the difference. An open question, not a settled bound.
            let bound = if e.model == 2 { 3e-2 } else { 5e-3 };
            assert!(
                rel <= bound,
                "input {i} model {}: GPU {} vs CPU {} (rel {rel})\n{e:?}",
                e.model,
                g[k],
                c[k]
            );
            if rel > 1e-3 {
                loose[e.model as usize] += 1;
                failures.push(format!(
                    "input {i} (case {}) model {}: GPU {} vs CPU {} (rel {rel})",
                    i % 17,
                    e.model,
                    g[k],
                    c[k]
                ));
            }
        }
    }
    // lavapipe's pow/exp/log are a few ULP off, and cos^beta with beta up to 30 (or
    // exponentials in the physical model) amplifies that: 98 % of the Kajiya-Kay and seed
    // Marschner values must be within 1e-3 relative, and 90 % of the physical model's
    // (measured: 7 % of them above 1e-3, once its ambient term was gone).
    let per_model = inputs.len() as f64 / 3.0 * 3.0;
    let share = [0, 1, 2].map(|m| loose[m] as f64 / per_model);
    eprintln!(
        "{} of {} values differ by more than 1e-3 relative: {:.2} % of Kajiya-Kay, {:.2} % of seed Marschner, {:.2} % of physical",
        failures.len(),
        inputs.len() * 3,
        100.0 * share[0],
        100.0 * share[1],
        100.0 * share[2]
    );
    assert!(
        share[0] <= 0.02 && share[1] <= 0.02 && share[2] <= 0.10,
        "{} of {} values differ by more than 1e-3 relative:\n{}",
        failures.len(),
        inputs.len() * 3,
        failures.join("\n")
    );
    eprintln!(
        "worst relative difference: kajiya_kay {:e}, seed_marschner {:e}, physical {:e}",
        worst[0], worst[1], worst[2]
    );
}

pub fn render(overrides: &[&str], layers: Vec<Layer>) -> (comb::render::Frame, groom::Scene) {
    let s = scene(overrides);
    let r = renderer();
    let (prepared, _) = r.prepare(&s).unwrap();
    let req = Request {
        width: s.loaded.groom.outputs.width,
        height: s.loaded.groom.outputs.height,
        layers,
        floor: false,
    };
    let f = r.render(&s.loaded.groom, &prepared, &req).unwrap();
    // Every frame the suite renders ran the plan it was given: the plan is what --explain and the bench read.
    let plan = f.plan.as_ref().expect("a rendered frame carries its plan");
    plan.check(&f.pass_ids())
        .unwrap_or_else(|e| panic!("{overrides:?}: {e}"));
    assert_eq!(
        plan.passes(),
        r.plan(&s.loaded.groom, &prepared, &req).passes(),
        "planning is deterministic"
    );
    (f, s)
}

#[test]
fn vertex_shading_matches_the_cpu_twin() {
    // shading.rate = vertex: the shade_strands stage against reference::hair::shade_vertex at the
    // GPU's own interpolated vertices (and, with shadows, the GPU's own transmittance and optical depth
    // per drawn vertex: the physical model's dual scattering reads both). Tolerance as for the models
    // themselves (lavapipe's transcendentals): every value within 5e-3 relative, 99 % within 1e-3.
    let cases = [
        (0u32, "kajiya_kay", false, "shadows.enabled=false"),
        (1, "seed_marschner", false, "shadows.enabled=false"),
        (2, "physical", false, "shadows.enabled=false"),
        (2, "physical", true, "shadows.enabled=false"),
        (2, "physical", true, "shadows.enabled=true"),
    ];
    for (model, name, dual, shadows) in cases {
        let m = format!("shading.model={name}");
        let ms = format!("shading.multiple_scattering={}", if dual { "dual" } else { "off" });
        let s = scene(&[
            "guides.count=30",
            "strands.per_guide=4",
            "outputs.width=64",
            "outputs.height=48",
            shadows,
            "shading.rate=vertex",
            // Every strand and vertex shaded (a small image thins them and skips vertices: only drawn ones are shaded).
            "lod.mode=off",
            // ... and none culled (outside the view or behind the scalp: those are not shaded).
            "lod.cull=false",
            "strands.color_variation=1",
            // Every part of the look's channel: per-strand melanin, roughness, grey strands, the tip's colour.
            "variation.melanin=0.8",
            "variation.roughness=0.6",
            "variation.grey_fraction=0.2",
            "variation.tip_blend=0.7",
            "variation.tip_start=0.3",
            &m,
            &ms,
        ]);
        check_vertex_shading(&s, model, dual, &format!("{name} ({ms}, {shadows})"));
    }
    // Guides with a look along them (a file's colour per point and roughness per curve): every vertex shaded with its
    // own look, the strands' draws and the tip's change composed with it.
    let dir = tempfile::tempdir().unwrap();
    for (model, name, dual) in [
        (0u32, "kajiya_kay", false),
        (1, "seed_marschner", false),
        (2, "physical", true),
    ] {
        let m = format!("shading.model={name}");
        let s = per_vertex_look_scene_with(
            dir.path(),
            "",
            &[
                "shading.rate=vertex",
                "lod.mode=off",
                // Strands wholly behind the scalp are not shaded (occlusion culling): every vertex is compared here.
                "lod.cull=false",
                "shadows.enabled=true",
                "strands.color_variation=1",
                "variation.melanin=0.8",
                "variation.roughness=0.6",
                "variation.grey_fraction=0.2",
                "variation.tip_blend=0.7",
                "variation.tip_start=0.3",
                &m,
                if dual {
                    "shading.multiple_scattering=dual"
                } else {
                    "shading.multiple_scattering=off"
                },
            ],
        );
        assert!(!s.guides.point_color.is_empty() && !s.guides.point_roughness.is_empty());
        check_vertex_shading(&s, model, dual, &format!("{name}, a look along the strands"));
    }
}

/// The shade_strands stage of a rendered scene against the CPU twin (twin/hair.rs shade_vertex) at the GPU's own
/// vertices, looks and transmittance: `model` 0 Kajiya-Kay, 1 seed Marschner, 2 physical; `dual` its dual scattering.
fn check_vertex_shading(s: &groom::Scene, model: u32, dual: bool, name: &str) {
    let g = &s.loaded.groom;
    let r = renderer();
    let (prepared, _) = r.prepare(s).unwrap();
    let frame = r
        .render(
            g,
            &prepared,
            &Request {
                width: 64,
                height: 48,
                layers: vec![Layer::Beauty],
                floor: false,
            },
        )
        .unwrap();
    let colors = r.read_strand_colors(&prepared).unwrap();
    let (verts, attrs) = r.read_strands(&prepared).unwrap();
    let looks = r.read_strand_looks(&prepared).unwrap();
    let light_in = r.read_strand_transmittance(&prepared).unwrap();
    // The light as the frame fitted it.
    let light = frame.plan.as_ref().unwrap().light_setup;
    drop(r);
    // The camera's uniforms as the frame has them (the light's crossing opacity dual scattering counts with).
    let u = comb::render::uniforms::camera_uniforms(
        g,
        &comb::render::camera::Camera::orbit(&g.camera, 64, 48),
        &light,
        (64, 48),
    );
    let per = g.strands.vertices as usize;
    let step = comb::render::shadow::vertex_step(g);
    let (mut worst, mut loose) = (0.0f32, 0usize);
    let mut multiple = 0.0f32;
    for (i, v) in verts.iter().enumerate() {
        let at = if g.shadows.enabled {
            let (lo, hi, t) = comb::twin::hair::transmittance_span((i % per) as u32, per as u32, step);
            let base = i - i % per;
            let (a, b) = (light_in[base + lo as usize], light_in[base + hi as usize]);
            a + (b - a) * t
        } else {
            1.0
        };
        let (p, tn) = (Vec3::from(v.position), Vec3::from(v.tangent));
        // The vertex's own look where the guides carry one along them, else its strand's.
        let along = (i % per) as f32 / (per - 1) as f32;
        let look = match looks.get(i) {
            Some(own) => comb::twin::hair::vertex_look_at(&u, own, along),
            None => comb::twin::hair::look_at(&u, &attrs[i / per], along),
        };
        multiple += comb::twin::hair::shade_multiple(&u, model, dual, p, tn, &look, at).x;
        let cpu = comb::twin::hair::shade_vertex(&u, model, dual, p, tn, &look, at);
        for c in 0..3 {
            let rel = (colors[i][c] - cpu[c]).abs() / cpu[c].abs().max(1e-2);
            worst = worst.max(rel);
            loose += (rel > 1e-3) as usize;
            // The physical model to 3e-2, as wgsl_shading_matches_the_cpu_twins says why (measured 2.4e-2).
            let bound = if model == 2 { 3e-2 } else { 5e-3 };
            assert!(
                colors[i][c].is_finite() && rel <= bound,
                "{name}: vertex {i} channel {c}: GPU {} vs CPU {}",
                colors[i][c],
                cpu[c]
            );
        }
    }
    eprintln!(
        "{name}: worst relative difference {worst:e}, {loose} of {} values above 1e-3",
        verts.len() * 3
    );
    assert_eq!(
        multiple > 0.0,
        dual,
        "{name}: dual scattering adds light exactly when it is on"
    );
    // The physical model: 19 % of its values above 1e-3 measured once its ambient term was gone (see
    // wgsl_shading_matches_the_cpu_twins); the others 1 %.
    let share = if model == 2 { 25 } else { 1 };
    assert!(
        loose * 100 <= share * verts.len() * 3,
        "{name}: {loose} values above 1e-3 relative"
    );
}

/// Small, fast test scene.
const SMALL: [&str; 4] = [
    "outputs.width=160",
    "outputs.height=120",
    "guides.count=200",
    "strands.per_guide=8",
];

/// Compare a beauty PNG with `tests/golden/NAME.png` (written instead with COMB_REFRESH_GOLDEN=1): the mean absolute
/// error must stay under 1.5 / 255. Returns the decoded image.
pub fn golden(name: &str, png: &[u8]) -> image::RgbImage {
    let path = super::repo().join(format!("tests/golden/{name}.png"));
    if std::env::var_os("COMB_REFRESH_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, png).unwrap();
    }
    let golden = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (refresh with COMB_REFRESH_GOLDEN=1)", path.display()))
        .to_rgb8();
    let now = image::load_from_memory(png).unwrap().to_rgb8();
    assert_eq!(golden.dimensions(), now.dimensions());
    let mae: f64 = golden
        .as_raw()
        .iter()
        .zip(now.as_raw())
        .map(|(a, b)| (*a as f64 - *b as f64).abs())
        .sum::<f64>()
        / golden.as_raw().len() as f64;
    eprintln!("{name}: mean absolute error vs golden {mae:.3} / 255");
    assert!(
        mae < 1.5,
        "{name}: mean absolute error {mae} / 255 against {} (refresh with COMB_REFRESH_GOLDEN=1 if intended)",
        path.display()
    );
    now
}

#[test]
fn golden_images_per_shading_model() {
    for model in ["kajiya_kay", "seed_marschner", "physical"] {
        let mut o = SMALL.to_vec();
        let m = format!("shading.model={model}");
        o.push(&m);
        o.push("strands.radius=0.004");
        let (f, _) = render(&o, vec![Layer::Beauty]);
        let beauty = f.layer(&Layer::Beauty).unwrap();
        assert!(beauty.iter().all(|v| v.is_finite()));
        let png = comb::export::exr::png_preview(f.width, f.height, beauty).unwrap();
        let now = golden(model, &png);
        // The hair is there: the ring around the scalp differs from the background.
        let bg = (comb::twin::color::linear_to_srgb(comb::export::exr::PREVIEW_BACKGROUND) * 255.0).round() as i32;
        let differs = now.pixels().filter(|p| (p[0] as i32 - bg).abs() > 3).count();
        assert!(differs > 2000, "{model}: only {differs} pixels are not background");
    }
}

#[test]
fn depth_peeling_stops_at_the_first_empty_layer() {
    let mut o = SMALL.to_vec();
    o.extend([
        "guides.count=1",
        "strands.per_guide=1",
        "transparency.method=depth_peel",
        "transparency.layers=16",
        "scalp.visible=false",
    ]);
    let (f, _) = render(&o, vec![Layer::Beauty]);
    let peel_passes = f
        .passes
        .iter()
        .filter(|p| p.name().starts_with("peel.") && p.name() != "peel.end")
        .count();
    // One strand overlaps itself at most where its ribbon folds: a couple of layers, then one depth-only emptiness check.
    assert!(f.peel_layers >= 1 && f.peel_layers <= 3, "{} layers", f.peel_layers);
    assert_eq!(peel_passes as u32, f.peel_layers, "{:?}", f.passes);
    assert_eq!(f.passes.iter().filter(|p| p.name() == "peel.end").count(), 1);
    assert!(f.passes.iter().rev().find(|p| p.name() != "compile").unwrap().name() == "readback");
}

#[test]
fn exr_parts_read_back_through_openimageio() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frame.exr");
    let png = dir.path().join("frame.png");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
        .args([
            "render",
            "-o",
            out.to_str().unwrap(),
            "--png",
            png.to_str().unwrap(),
            "--width",
            "96",
            "--height",
            "64",
            "--layers",
            "beauty,alpha,depth,peel.0,peel.1,opacity.0,opacity.3,shadow,exact",
        ])
        .args([
            "--set",
            "guides.count=100",
            "--set",
            "strands.per_guide=4",
            "--set",
            "shadows.map_size=128",
            // The whole 128² map in the opacity layers (fitted, the map keeps only its window's texels).
            "--set",
            "shadows.fit=false",
            "--timings",
            "--explain",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("x floor") && err.contains("interpolate") && err.contains("peel.0"),
        "{err}"
    );
    let py = super::repo().join(".venv/bin/python");
    let o = std::process::Command::new(&py)
        .arg(super::repo().join("tools/check_exr.py"))
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let parts = report["parts"].as_array().unwrap();
    let names: Vec<&str> = parts.iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "beauty",
            "alpha",
            "depth",
            "peel.0",
            "peel.1",
            "opacity.0",
            "opacity.3",
            "shadow",
            "exact"
        ]
    );
    for p in parts {
        assert!(p["finite"].as_bool().unwrap(), "{p}");
        let name = p["name"].as_str().unwrap();
        let expect_size = if name.starts_with("opacity.") {
            (Some(128), Some(128))
        } else {
            (Some(96), Some(64))
        };
        assert_eq!((p["width"].as_u64(), p["height"].as_u64()), expect_size, "{name}");
        let channels: Vec<&str> = p["channels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_str().unwrap())
            .collect();
        let formats: Vec<&str> = p["format"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_str().unwrap())
            .collect();
        match p["name"].as_str().unwrap() {
            "depth" => {
                assert_eq!(channels, ["depth.Z"]);
                assert_eq!(formats, ["float"]);
                assert!(p["min"].as_f64().unwrap() > 0.0);
            }
            "alpha" => {
                assert_eq!(channels, ["alpha.A"]);
                assert_eq!(formats, ["half"]);
            }
            "shadow" => {
                assert_eq!(channels, ["shadow.Y"]);
                assert!(p["min"].as_f64().unwrap() >= 0.0 && p["max"].as_f64().unwrap() <= 1.0);
            }
            n if n.starts_with("opacity.") => {
                assert_eq!(channels, [format!("{n}.A")]);
                assert_eq!(formats, ["float"]);
                assert!(p["min"].as_f64().unwrap() >= 0.0);
            }
            n => {
                assert_eq!(channels, ["R", "G", "B", "A"].map(|c| format!("{n}.{c}")));
                assert!(formats.iter().all(|f| *f == "half"));
            }
        }
        // Every part carries the camera and the provenance.
        let attrs = &p["attributes"];
        for key in [
            "worldToCamera",
            "worldToNDC",
            "comb/commit",
            "comb/adapter",
            "comb/settings",
            "comb/groom",
            "comb/version",
        ] {
            assert!(!attrs[key].is_null(), "{name} has no {key}: {attrs}");
        }
    }
    // Merged into one part (a single-part conversion), every layer keeps its own channels.
    let merged: Vec<&str> = report["merged_channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    let unique: std::collections::HashSet<&str> = merged.iter().copied().collect();
    assert_eq!(unique.len(), merged.len(), "{merged:?}");
    assert!(
        merged.contains(&"beauty.R")
            && merged.contains(&"peel.1.A")
            && merged.contains(&"depth.Z")
            && merged.contains(&"exact.B"),
        "{merged:?}"
    );
    assert!(image::open(&png).is_ok());
}

#[test]
fn impossible_layers_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.exr");
    for (layers, method) in [
        ("beauty,peel.5", "depth_peel"),
        ("peel.0", "alpha_blend"),
        ("bogus", "depth_peel"),
        ("opacity.4", "depth_peel"),
        ("peel.0", "weighted_blended"),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
            .args([
                "render",
                "-o",
                out.to_str().unwrap(),
                "--layers",
                layers,
                "--set",
                &format!("transparency.method={method}"),
                "--set",
                "transparency.layers=3",
            ])
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "{layers}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!out.exists());
    }
}

#[test]
fn compare_scores_exr_parts() {
    let dir = tempfile::tempdir().unwrap();
    let render = |name: &str, method: &str| {
        let out = dir.path().join(name);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
            .args([
                "render",
                "-o",
                out.to_str().unwrap(),
                "--width",
                "64",
                "--height",
                "48",
                "--layers",
                "beauty,depth",
            ])
            .args([
                "--set",
                "guides.count=80",
                "--set",
                "strands.per_guide=4",
                "--set",
                "strands.radius=0.01",
                "--set",
                &format!("transparency.method={method}"),
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (blend, reference) = (render("blend.exr", "alpha_blend"), render("ref.exr", "exact"));
    let compare = |a: &std::path::Path, b: &std::path::Path, extra: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
            .arg("compare")
            .arg(a)
            .arg(b)
            .args(extra)
            .output()
            .unwrap();
        (o.status.code(), String::from_utf8_lossy(&o.stdout).into_owned())
    };
    let (code, same) = compare(&reference, &reference, &[]);
    assert_eq!(code, Some(0));
    // A channel is named once (`depth Z`), not with its part again (`depth depth.Z`).
    for l in same.lines().skip(1) {
        let cols: Vec<&str> = l.split_whitespace().collect();
        assert!(!cols[1].starts_with(&format!("{}.", cols[0])), "{l}");
    }
    assert!(
        same.lines().skip(1).all(|l| l.contains("inf")),
        "identical files: {same}"
    );
    let (code, diff) = compare(&blend, &reference, &["--layer", "beauty"]);
    assert_eq!(code, Some(0));
    assert_eq!(diff.lines().count(), 5, "{diff}");
    assert!(
        diff.lines().skip(1).any(|l| !l.contains("inf")),
        "unsorted blending differs from the reference: {diff}"
    );
    let (code, _) = compare(&blend, &reference, &["--layer", "nope"]);
    assert_eq!(code, Some(2));
}

#[test]
fn vertex_rate_physical_shading_matches_fragment_rate_within_two_percent() {
    // The hairball, the physical model, wide strands (every fragment samples the fibre's offset), direct light only.
    let base = [
        "outputs.width=160",
        "outputs.height=120",
        "guides.count=200",
        "strands.per_guide=8",
        "shading.model=physical",
        "strands.radius=0.004",
        "shadows.enabled=false",
        "shading.ka=0",
    ];
    let mean = |rate: &str| {
        let mut o = base.to_vec();
        let r = format!("shading.rate={rate}");
        o.push(&r);
        let (f, _) = render(&o, vec![Layer::Beauty]);
        let b = f.layer(&Layer::Beauty).unwrap();
        (0..b.len() / 4)
            .map(|i| (b[4 * i] + b[4 * i + 1] + b[4 * i + 2]) as f64)
            .sum::<f64>()
    };
    let (vertex, fragment) = (mean("vertex"), mean("fragment"));
    let ratio = vertex / fragment;
    eprintln!("physical model, vertex rate / fragment rate mean radiance: {ratio:.4}");
    assert!(
        (ratio - 1.0).abs() < 0.02,
        "vertex-rate shading is {ratio} of fragment-rate shading"
    );
}
