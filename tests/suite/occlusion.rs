//! Occlusion culling (issue 29): the hairball seen from its front, so its back hair is hidden behind the head; the GPU's
//! depth pyramid and per-strand verdicts against the CPU twin (src/twin/occlusion.rs), one groom and a crowd of two
//! (one head half behind the other); culling changes no visible pixel against `lod.cull: false` on every transparency
//! path and both rasterizers, while the hidden strands' shading is skipped. Small images and few strands: lavapipe is
//! slow.

use super::gpu::renderer;
use comb::groom::schema::{Groom, Instance};
use comb::groom::{self, load};
use comb::render::{Frame, Layer, PassId, Request};
use comb::twin::occlusion::{self, Pyramid};
use glam::{Mat4, Vec3, Vec4};

const BASE: [&str; 7] = [
    "guides.count=200",
    "strands.per_guide=8",
    "strands.vertices=10",
    "outputs.width=160",
    "outputs.height=90",
    "shadows.map_size=256",
    "lod.mode=off",
];

fn scene(extra: &[&str]) -> groom::Scene {
    let o: Vec<String> = BASE.iter().chain(extra).map(|s| s.to_string()).collect();
    groom::bake(load::load_default(&o).unwrap()).unwrap()
}

fn request(g: &Groom, layers: &[Layer]) -> Request {
    Request {
        width: g.outputs.width,
        height: g.outputs.height,
        layers: layers.to_vec(),
        floor: false,
    }
}

/// Two heads on the camera's axis, the far one shifted half a head aside: much of its hair is behind the near one.
fn crowd(g: &mut Groom) {
    g.crowd.instances = vec![
        Instance {
            translate: [0.0, 0.0, 0.0],
            rotate: [0.0, 0.0, 0.0],
            scale: 1.0,
        },
        Instance {
            translate: [0.6, 0.0, -3.0],
            rotate: [0.0, 30.0, 0.0],
            scale: 1.2,
        },
    ];
}

/// Test 1: the GPU's pyramid is the twin's, built from the GPU's own scalp depth (exactly: a maximum has no rounding);
/// each strand's verdict is the twin's, except within 1e-6 of the comparison (float noise between the two sides'
/// projections); the pass's counts are its bits of the strands in view (a strand the frustum culls has its bit too,
/// uncounted: the camera's passes read the bit instead of its bounds); some of the hair is hidden (measured: 116 of 1,600 strands, 232 at
/// 1920x1080; 528 and 997 of 3,200 in the crowd: the hairball's hair sticks out radially, so only strands near the
/// back pole lie wholly inside the head's silhouette).
#[test]
fn the_gpu_pyramid_and_verdicts_are_the_twins() {
    let s = scene(&[]);
    let r = renderer();
    let (prepared, _) = r.prepare(&s).unwrap();
    for crowded in [false, true] {
        let mut g = s.loaded.groom.clone();
        if crowded {
            crowd(&mut g);
        }
        let read = r.read_occlusion(&g, &prepared, &request(&g, &[Layer::Beauty])).unwrap();
        let (w, h) = (g.outputs.width, g.outputs.height);
        let twin = Pyramid::build(&read.scalp_depth, w, h, read.pyramid.rect);
        assert_eq!(read.pyramid, twin, "crowd {crowded}: the GPU's pyramid is the twin's");
        let u = &read.uniforms;
        let planes = u.cull_planes;
        let (mut hidden, mut noisy, mut wrong, mut total) = (0u64, 0usize, Vec::new(), 0usize);
        let mut edge = 0u64;
        for (ci, c) in read.chunks.iter().enumerate() {
            let model = Mat4::from_cols_array_2d(&c.instance.model);
            let mut bits = 0u64;
            for (slot, a) in c.attrs.iter().take(c.count as usize).enumerate() {
                total += 1;
                let gpu = (c.hidden[slot / 32] >> (slot % 32)) & 1 != 0;
                let b = Vec4::from(a.bounds);
                let centre = model.transform_point3(b.truncate());
                let sphere = centre.extend(b.w * c.instance.scale);
                // lod.wgsl sphere_in_view: a strand the frustum culls is never tested.
                let eye = Vec3::from(u.camera_position);
                let margin = sphere.w + 2.0 * (centre.distance(eye) + sphere.w) / u.focal_px;
                let worst = planes
                    .iter()
                    .map(|p| Vec4::from(*p).dot(centre.extend(1.0)) + margin)
                    .fold(f32::MAX, f32::min);
                if worst.abs() < 1e-4 {
                    noisy += 1;
                    edge += 1;
                    continue;
                }
                // A strand the frustum culls has its bit too (the camera's passes read it instead of the bounds),
                // uncounted.
                if worst < 0.0 {
                    if !gpu {
                        wrong.push(format!("chunk {ci} slot {slot}: culled, but its bit is clear"));
                    }
                    continue;
                }
                bits += gpu as u64;
                let twin_hidden = match occlusion::test_sphere(u, &twin, sphere, 1.0) {
                    Some(v) => {
                        if (v.nearest - v.farthest).abs() < 1e-6 {
                            noisy += 1;
                            continue;
                        }
                        v.hidden()
                    }
                    _ => false,
                };
                if twin_hidden != gpu {
                    wrong.push(format!("chunk {ci} slot {slot}: GPU hidden {gpu}, twin {twin_hidden}"));
                }
            }
            hidden += bits;
        }
        assert!(
            wrong.is_empty(),
            "crowd {crowded}: {} of {total} verdicts differ:\n{}",
            wrong.len(),
            wrong.join("\n")
        );
        // The counts are the bits of the strands in view (those within float noise of the frustum's planes may be
        // either).
        let counted = read.counts.iter().sum::<u64>();
        assert!(
            (hidden..=hidden + edge).contains(&counted),
            "crowd {crowded}: {counted} counted, {hidden} bits in view (+ {edge} at the frustum's edge)"
        );
        eprintln!("crowd {crowded}: {hidden} of {total} strands hidden, {noisy} within float noise of a test");
        assert!(
            hidden as usize * 20 >= total,
            "crowd {crowded}: only {hidden} of {total} strands hidden: the shot tests too little"
        );
        if crowded {
            assert!(
                read.counts.len() == 2 && read.counts.iter().all(|&n| n > 0),
                "{:?}",
                read.counts
            );
        }
    }
}

fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0f32, |m, (x, y)| m.max((x - y).abs()))
}

/// Test 2: culling is exact. The back hair hidden behind the head, cull on and off: beauty, alpha and depth identical
/// (exact equality; the exact method's lists to 1e-6, their order on the GPU is an atomic race before the sort) on every
/// transparency path, on the compute and the hardware rasterizers, one groom and the crowd; the light's shadow layer
/// and opacity map too (the light's passes still draw the hidden hair). The hidden strands are really skipped: the
/// frame counts them and their per-vertex shading is not written.
#[test]
fn occlusion_culling_changes_no_visible_pixel() {
    let s = scene(&[]);
    let r = renderer();
    let (prepared, _) = r.prepare(&s).unwrap();
    let layers = [
        Layer::Beauty,
        Layer::Alpha,
        Layer::Depth,
        Layer::Shadow,
        Layer::Opacity(0),
    ];
    let mut failures = Vec::new();
    let cases = [
        ("depth_peel", "auto", false),
        ("depth_peel", "hardware", false),
        ("alpha_blend", "auto", false),
        ("weighted_blended", "auto", false),
        ("exact", "auto", false),
        ("opaque", "auto", false),
        ("depth_peel", "auto", true),
        ("alpha_blend", "hardware", true),
    ];
    for (method, raster, crowded) in cases {
        let o: Vec<String> = BASE
            .iter()
            .map(|s| s.to_string())
            .chain([
                format!("transparency.method={method}"),
                format!("transparency.raster={raster}"),
                format!("shadows.raster={raster}"),
            ])
            .collect();
        let mut g = load::load_default(&o).unwrap().groom;
        if crowded {
            crowd(&mut g);
        }
        let name = format!("{method}/{raster}{}", if crowded { " crowd" } else { "" });
        g.lod.cull = false;
        let all: Frame = r.render(&g, &prepared, &request(&g, &layers)).unwrap();
        g.lod.cull = true;
        let culled: Frame = r.render(&g, &prepared, &request(&g, &layers)).unwrap();
        assert!(all.occluded.is_none(), "{name}: no occlusion pass without lod.cull");
        assert!(
            culled.passes.iter().any(|p| p.id == PassId::Occlusion),
            "{name}: the occlusion pass ran"
        );
        let plan = culled.plan.as_ref().unwrap();
        let hidden = culled.occluded_strands();
        assert!(
            hidden * 20 >= plan.lod.drawn() as u64,
            "{name}: only {hidden} of {} strands hidden",
            plan.lod.drawn()
        );
        let tolerance = if method == "exact" { 1e-6 } else { 0.0 };
        for l in &layers {
            let d = max_abs_diff(all.layer(l).unwrap(), culled.layer(l).unwrap());
            eprintln!("{name} {}: {hidden} strands hidden, max difference {d:e}", l.name());
            if d > tolerance || d.is_nan() {
                failures.push(format!("{name} {}: occlusion culling changes a pixel by {d}", l.name()));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The hidden strands' per-vertex shading is skipped (shade_strands returns early for them): the cull is real.
    let g = load::load_default(
        &BASE
            .iter()
            .map(|s| s.to_string())
            .chain(["shading.rate=vertex".to_string()])
            .collect::<Vec<_>>(),
    )
    .unwrap()
    .groom;
    let (fresh, _) = r.prepare(&s).unwrap();
    let read = r.read_occlusion(&g, &fresh, &request(&g, &[Layer::Beauty])).unwrap();
    r.render(&g, &fresh, &request(&g, &[Layer::Beauty])).unwrap();
    let colors = r.read_strand_colors(&fresh).unwrap();
    let v = fresh.strands.vertices_per_strand as usize;
    let c = &read.chunks[0];
    let (mut hidden, mut shaded_hidden) = (0usize, 0usize);
    for slot in 0..c.count as usize {
        if (c.hidden[slot / 32] >> (slot % 32)) & 1 != 0 {
            hidden += 1;
            let strand = fresh.strands.strand_at(slot as u32) as usize;
            // The stage writes (radiance, 1); the buffer starts zeroed.
            shaded_hidden += colors[strand * v..(strand + 1) * v].iter().any(|x| x[3] != 0.0) as usize;
        }
    }
    assert!(
        hidden > 0 && shaded_hidden == 0,
        "{shaded_hidden} of {hidden} hidden strands shaded"
    );
}
