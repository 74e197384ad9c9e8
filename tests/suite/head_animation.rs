//! The scalp's glTF node animation (issue 31, item 1): Blender 5 keys a moving, turning Suzanne on a moving, turning
//! empty and exports it (LINEAR samples, and STEP from constant keys); comb's scalp at frame k is Blender's evaluated
//! mesh at frame k, the styled guides ride on it (`comb simulate`'s cache of the styled pose), the dynamics feel the
//! head's motion, and `scalp.animation` picks an animation by index or name or turns it off. Hand-made glTF files check
//! CUBICSPLINE and the refusals: counts that disagree, times that do not increase, NaN, scale, a partial rigid body.

use super::blender::blender;
use super::{comb, stderr, write};
use comb::groom::{self, animation, load, mesh};
use comb::sim;
use glam::{Mat4, Vec3};
use serde_json::{json, Value};
use std::path::Path;

/// The frames Blender evaluates (past its last key at 40, too).
const FRAMES: [u32; 7] = [1, 5, 12, 20, 33, 40, 45];

/// Blender's export of the keyed head in `mode` (`sampled` or `step`) into `dir`, and what it evaluated.
fn blender_head(py: &Path, dir: &Path, mode: &str) -> (std::path::PathBuf, Value) {
    let glb = dir.join(format!("{mode}.glb"));
    let out = dir.join(format!("{mode}.json"));
    let frames: Vec<String> = FRAMES.iter().map(|f| f.to_string()).collect();
    let o = std::process::Command::new(py)
        .arg(super::repo().join("tools/blender/animated_head.py"))
        .arg(&glb)
        .arg(&out)
        .arg(mode)
        .args(&frames)
        .output()
        .unwrap();
    assert!(o.status.success(), "animated_head.py failed: {}", stderr(&o));
    let v: Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    (glb, v)
}

fn points(v: &Value) -> Vec<Vec3> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| {
            Vec3::new(
                p[0].as_f64().unwrap() as f32,
                p[1].as_f64().unwrap() as f32,
                p[2].as_f64().unwrap() as f32,
            )
        })
        .collect()
}

fn matrix(v: &Value) -> Mat4 {
    let rows: Vec<Vec<f32>> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap() as f32)
                .collect()
        })
        .collect();
    Mat4::from_cols_array_2d(&std::array::from_fn(|c| std::array::from_fn(|r| rows[r][c])))
}

/// The farthest any point of `a` is from its nearest point of `b`.
fn one_sided(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter()
        .map(|p| b.iter().map(|q| (*p - *q).length()).fold(f32::MAX, f32::min))
        .fold(0.0, f32::max)
}

fn size(points: &[Vec3]) -> f32 {
    let (lo, hi) = points
        .iter()
        .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| {
            (lo.min(*p), hi.max(*p))
        });
    (hi - lo).length()
}

fn head_groom(dir: &Path, glb: &Path, extra: &str) -> std::path::PathBuf {
    write(
        dir,
        "head.ron",
        &format!(
            "(version: 1, scalp: (mesh: \"{}\", hair_map: None), guides: (count: 40, control_points: 8), strands: (max_length: 0.4, per_guide: 2){extra})",
            glb.display()
        ),
    )
}

#[test]
fn the_scalp_plays_blenders_keyed_head_frame_by_frame() {
    let Some(py) = blender() else { return };
    let dir = tempfile::tempdir().unwrap();
    for mode in ["sampled", "step"] {
        let (glb, blender) = blender_head(&py, dir.path(), mode);
        let path = head_groom(dir.path(), &glb, "");
        let scene = groom::bake(load::load_file(&path, &[]).unwrap()).unwrap();
        let anim = scene.mesh.animation.as_ref().expect("the head's animation is read");
        assert_eq!(anim.name, "Scene");
        let g = &scene.loaded.groom;
        let scene_size = size(&points(&blender["frames"]["1"]));
        let tolerance = 1e-5 * scene_size;
        let mut moved = 0.0f32;
        for f in FRAMES {
            let theirs = points(&blender["frames"][f.to_string().as_str()]);
            let h = sim::head_at(&scene.mesh, &animation::at_frame(g, f), f as f64);
            let ours = sim::pose_mesh(&scene.mesh, &h).positions;
            let error = one_sided(&ours, &theirs).max(one_sided(&theirs, &ours));
            assert!(
                error <= tolerance,
                "{mode} frame {f}: comb's scalp is {error:e} from Blender's evaluated mesh (allowed {tolerance:e}, scene {scene_size})"
            );
            moved = moved.max(one_sided(&ours, &scene.mesh.positions));
        }
        assert!(moved > 0.3 * scene_size, "{mode}: the head moved ({moved})");
    }
}

#[test]
fn the_styled_guides_ride_on_the_animated_head_into_the_cache() {
    let Some(py) = blender() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (glb, blender) = blender_head(&py, dir.path(), "sampled");
    let path = head_groom(dir.path(), &glb, "");
    let cache = dir.path().join("styled.usda");
    let o = comb(&[
        "simulate",
        path.to_str().unwrap(),
        "--frames",
        "1-45",
        "-o",
        cache.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let scene = groom::bake(load::load_file(&path, &[]).unwrap()).unwrap();
    let c = sim::cache::Cache::open(&cache).unwrap();
    let rest = matrix(&blender["matrices"]["1"]).inverse();
    let tolerance = 1e-5 * size(&scene.mesh.positions);
    for f in FRAMES {
        // Blender's own motion of the head from frame 1 to frame f, applied to the baked guides.
        let motion = matrix(&blender["matrices"][f.to_string().as_str()]) * rest;
        let cached = c.frame(f).unwrap();
        let worst = scene
            .guides
            .points
            .iter()
            .zip(&cached)
            .map(|(p, q)| (motion.transform_point3(*p) - *q).length())
            .fold(0.0, f32::max);
        assert!(
            worst <= tolerance,
            "frame {f}: a guide point is {worst:e} off the head (allowed {tolerance:e})"
        );
    }
}

#[test]
fn the_dynamics_feel_the_animated_head() {
    let Some(py) = blender() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (glb, _) = blender_head(&py, dir.path(), "sampled");
    let lag = |pick: &str| {
        let path = head_groom(dir.path(), &glb, ", dynamics: (enabled: true, substeps: 4)");
        let loaded = load::load_file(&path, &[format!("scalp.animation={pick}")]).unwrap();
        let scene = groom::bake(loaded).unwrap();
        let g = scene.loaded.groom.clone();
        let mut s = sim::run::Simulation::new(&scene, &g, None).unwrap();
        let n = scene.guides.control_points as usize;
        let mut worst_lag = 0.0f32;
        for f in [6, 12, 20] {
            let p = s.advance_to(None, f).unwrap();
            let h = sim::head_at(&scene.mesh, &animation::at_frame(&g, f), f as f64);
            let carried = comb::twin::simulate::State::at_rest(&s.rest, &h).positions;
            for (i, (a, b)) in p.iter().zip(&carried).enumerate() {
                if i % n == 0 {
                    assert!((*a - *b).length() < 1e-4, "frame {f}: root {} left the head", i / n);
                }
                worst_lag = worst_lag.max((*a - *b).length());
            }
        }
        worst_lag
    };
    let still = lag("none");
    let moving = lag("first");
    assert!(still < 1e-4, "a still head keeps the hair at rest: {still}");
    assert!(
        moving > 1e-2,
        "the animated head swings the hair: the tips lag by {moving}"
    );
}

/// One channel of a hand-made animation: (node, path, interpolation, times, values, time count, value count).
type ChannelSpec<'a> = (usize, &'a str, &'a str, Vec<f32>, Vec<f32>, usize, usize);

/// A one-triangle glTF whose node tree and animation `channels` (times and values appended to its buffer) describe.
fn animated_gltf(nodes: Value, channels: &[ChannelSpec]) -> Vec<u8> {
    let mut bin: Vec<u8> = Vec::new();
    for v in [
        0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0,
    ] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    let mut views = vec![
        json!({"buffer": 0, "byteOffset": 0, "byteLength": 36}),
        json!({"buffer": 0, "byteOffset": 36, "byteLength": 24}),
    ];
    let mut accessors = vec![
        json!({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}),
        json!({"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}),
    ];
    let mut samplers = Vec::new();
    let mut chans = Vec::new();
    for (i, (node, path, interp, times, values, time_count, value_count)) in channels.iter().enumerate() {
        let width = if *path == "rotation" { 4 } else { 3 };
        for (data, count, ty) in [
            (times, time_count, "SCALAR"),
            (values, value_count, if width == 4 { "VEC4" } else { "VEC3" }),
        ] {
            let offset = bin.len();
            for v in data.iter() {
                bin.extend_from_slice(&v.to_le_bytes());
            }
            views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": bin.len() - offset}));
            accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5126, "count": count, "type": ty}));
        }
        samplers.push(json!({"input": accessors.len() - 2, "output": accessors.len() - 1, "interpolation": interp}));
        chans.push(json!({"sampler": i, "target": {"node": node, "path": path}}));
    }
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}}]}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", b64(&bin))}],
        "animations": [{"name": "Turn", "channels": chans, "samplers": samplers}],
    });
    serde_json::to_vec(&doc).unwrap()
}

fn b64(bytes: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let v = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            out.push(if k <= c.len() {
                A[(v >> (18 - 6 * k) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    out
}

fn one_node() -> Value {
    json!([{"mesh": 0}])
}

fn load(bytes: &[u8], pick: &str) -> Result<mesh::Mesh, String> {
    mesh::load_gltf_animated(bytes, "t.gltf", None, false, pick).map_err(|e| e.to_string())
}

#[test]
fn cubic_spline_channels_are_played_as_gltf_defines_them() {
    // Translation x from 0 to 2 over a second, zero tangents: the smoothstep; the second key's in-tangent bends it.
    let values = vec![
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -3.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    let g = animated_gltf(
        one_node(),
        &[(0, "translation", "CUBICSPLINE", vec![0.0, 1.0], values, 2, 6)],
    );
    let m = load(&g, "first").unwrap();
    let a = m.animation.as_ref().unwrap();
    let at = |t: f64| a.motion_at(t).translation.x;
    let u: f64 = 0.5;
    let want = (-2.0 * u.powi(3) + 3.0 * u * u) * 2.0 + (u.powi(3) - u * u) * 1.0 * -3.0;
    assert!((at(0.5) - want).abs() < 1e-9, "{} vs {want}", at(0.5));
    assert_eq!(at(1.0), 2.0);
    assert_eq!(at(7.0), 2.0, "held after the last key");
}

#[test]
fn a_parent_rotation_carries_the_head_and_frames_play_at_f_over_fps() {
    // The parent turns 90 degrees about Y over 1 s (LINEAR: slerp), its child holds the mesh 1 along x.
    let q = std::f32::consts::FRAC_1_SQRT_2;
    let nodes = json!([{"mesh": 0, "translation": [1.0, 0.0, 0.0]}, {"children": [0]}]);
    let mut g: Value = serde_json::from_slice(&animated_gltf(
        nodes,
        &[(
            1,
            "rotation",
            "LINEAR",
            vec![0.0, 1.0],
            vec![0.0, 0.0, 0.0, 1.0, 0.0, q, 0.0, q],
            2,
            2,
        )],
    ))
    .unwrap();
    g["scenes"][0]["nodes"] = json!([1]);
    let m = load(&serde_json::to_vec(&g).unwrap(), "0").unwrap();
    assert_eq!(
        m.positions[0],
        Vec3::new(1.0, 0.0, 0.0),
        "loaded as the file poses it (frame 0)"
    );
    let mut groom = load::load_default(&[]).unwrap().groom;
    groom.dynamics.fps = 24.0;
    let half = sim::head_at(&m, &groom, 12.0);
    let p = half.point(m.positions[0]);
    let s = std::f32::consts::FRAC_1_SQRT_2;
    assert!(
        (p - Vec3::new(s, 0.0, -s)).length() < 1e-6,
        "frame 12 of 24 fps: 45 degrees, {p}"
    );
    // scalp.translate / scalp.rotate apply on top.
    groom.scalp.translate = [0.0, 2.0, 0.0];
    let p = sim::head_at(&m, &groom, 24.0).point(m.positions[0]);
    assert!((p - Vec3::new(0.0, 2.0, -1.0)).length() < 1e-6, "{p}");
    assert!(load(&serde_json::to_vec(&g).unwrap(), "none")
        .unwrap()
        .animation
        .is_none());
    assert!(load(&serde_json::to_vec(&g).unwrap(), "Turn")
        .unwrap()
        .animation
        .is_some());
    let e = load(&serde_json::to_vec(&g).unwrap(), "Walk").unwrap_err();
    assert!(
        e.contains("scalp.animation = \"Walk\"") && e.contains("0 `Turn`"),
        "{e}"
    );
}

#[test]
fn bad_channels_are_refused_naming_the_animation_channel_and_index() {
    let t = |times: Vec<f32>, values: Vec<f32>, tc: usize, vc: usize| {
        animated_gltf(one_node(), &[(0, "translation", "LINEAR", times, values, tc, vc)])
    };
    let e = load(&t(vec![0.0, 1.0, 2.0], vec![0.0; 6], 3, 2), "first").unwrap_err();
    assert!(
        e.contains("animation `Turn` (0) channel 0 (translation of node 0)")
            && e.contains("3 key times but 2 output values"),
        "{e}"
    );
    let e = load(&t(vec![0.0, 1.0, 1.0], vec![0.0; 9], 3, 3), "first").unwrap_err();
    assert!(
        e.contains("channel 0") && e.contains("key time 2 (1 s) is not after key time 1"),
        "{e}"
    );
    let e = load(&t(vec![0.0, f32::NAN], vec![0.0; 6], 2, 2), "first").unwrap_err();
    assert!(e.contains("key time 1 is NaN"), "{e}");
    let mut values = vec![0.0; 6];
    values[4] = f32::NAN;
    let e = load(&t(vec![0.0, 1.0], values, 2, 2), "first").unwrap_err();
    assert!(e.contains("output value 1 is (0, NaN, 0)"), "{e}");
    // A scale that changes: the head is rigid.
    let e = load(
        &animated_gltf(
            one_node(),
            &[(
                0,
                "scale",
                "LINEAR",
                vec![0.0, 1.0],
                vec![1.0, 1.0, 1.0, 2.0, 2.0, 2.0],
                2,
                2,
            )],
        ),
        "first",
    )
    .unwrap_err();
    assert!(e.contains("scale of node 0") && e.contains("rigid"), "{e}");
    // Two mesh instances, one animated: not one rigid body.
    let mut g: Value = serde_json::from_slice(&t(vec![0.0, 1.0], vec![0.0; 6], 2, 2)).unwrap();
    g["nodes"] = json!([{"mesh": 0}, {"mesh": 0}]);
    g["scenes"][0]["nodes"] = json!([0, 1]);
    let e = load(&serde_json::to_vec(&g).unwrap(), "first").unwrap_err();
    assert!(e.contains("only some of the scalp's mesh instances"), "{e}");
    // The same bad channel is not read when the groom turns the animation off; a count past the buffer is refused.
    assert!(load(&t(vec![0.0, 1.0, 1.0], vec![0.0; 9], 3, 3), "none").is_ok());
    let e = load(&t(vec![0.0, 1.0], vec![0.0; 6], 2, 40), "first").unwrap_err();
    assert!(e.contains("channel 0") && e.contains("do not fit"), "{e}");
    // Through the command line: exit 2, the file named.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.gltf"), t(vec![0.0, 1.0, 1.0], vec![0.0; 9], 3, 3)).unwrap();
    let groom = write(
        dir.path(),
        "g.ron",
        "(version: 1, scalp: (mesh: \"bad.gltf\", hair_map: None), guides: (count: 5))",
    );
    let o = comb(&["check", groom.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("bad.gltf") && stderr(&o).contains("animation `Turn` (0) channel 0"),
        "{}",
        stderr(&o)
    );
}
