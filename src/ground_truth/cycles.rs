//! Blender Cycles as the external ground truth: a baked scene, an image size and a light-transport level in; the same shot path traced by Cycles (tools/blender/cycles_ground_truth.py, a separate Blender process) as linear premultiplied RGBA, with its time and its measured noise floor, out.
//!
//! comb does not link Blender: it writes the shot (every interpolated strand from the CPU twin, the
//! scalp triangles, the camera, the light and the fibre parameters mapped to Cycles' Principled Hair
//! BSDF, model Chiang) to a temporary directory and runs the script with Blender's Python (`bpy`).
//! The mapping, read from Cycles' source and confirmed by rendering: Roughness = beta_m, Radial
//! Roughness = beta_n (per vertex, with the look's roughness multiplier), Coat = 0, IOR = eta, the absorption
//! coefficient per vertex as comb computes it (the look's channel; Cycles' melanin constants differ from pbrt's), Offset = -alpha; strand opacity o as a mix of
//! o x hair and (1 - o) x transparent; the scalp a diffuse surface of albedo pi x kd x its colour (comb's
//! scalp is kd x colour x cos, without the 1/pi; kd is 1/pi under the physical model); the light a point of radius 0 with no distance
//! falloff, as comb's. Each shot is rendered with two seeds: the reference is their mean, and half
//! their RMSE is the reference's own noise (the RMSE of an N-sample mean against the converged
//! image is about RMSE(a, b) / 2 for two independent N-sample images averaged).

use crate::groom::{GroomError, Scene};
use crate::render::camera::Camera;
use crate::twin::{color, interpolate};
use std::path::{Path, PathBuf};
use std::process::Command;

/// How much light transport Cycles computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Level {
    /// Direct light only, nothing casts a shadow: what comb computes with `shadows.enabled = false`.
    Direct,
    /// Direct light with ray-traced shadows through the strands (their transparency included) and the scalp.
    Shadows,
    /// Shadows and multiple scattering: `bounces` bounces of every kind (light-coloured hair is mostly this).
    Full,
}

impl Level {
    /// Its name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Level::Direct => "direct",
            Level::Shadows => "direct + shadows",
            Level::Full => "multiple scattering",
        }
    }
}

/// What to render.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Samples per pixel of each of the two seeds.
    pub samples: u32,
    /// Light transport.
    pub level: Level,
    /// Bounces at `Level::Full`.
    pub bounces: u32,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
}

/// A Cycles reference frame.
#[derive(Clone, Debug)]
pub struct CyclesFrame {
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// Interleaved RGBA, linear, premultiplied: the mean of the two seeds.
    pub rgba: Vec<f32>,
    /// RMSE of the reference against its converged image, estimated from the two seeds (RGB).
    pub noise_rmse: f64,
    /// Render time of each seed (s; the scene build excluded).
    pub seconds: Vec<f64>,
    /// Samples of each seed.
    pub samples: u32,
    /// Blender's version.
    pub blender: String,
}

/// Errors of a reference render.
#[derive(Debug, thiserror::Error)]
pub enum CyclesError {
    /// Blender's Python is not installed.
    #[error("Blender's Python (the bpy module) was not found at {0} (where this build expects it): set COMB_BLENDER_PYTHON=/path/to/python to a Python with bpy 5 installed, or run tools/setup.sh (without COMB_SKIP_BLENDER=1) in comb's source tree")]
    NoBlender(String),
    /// comb's Blender script is not where this build expects it.
    #[error("comb's Cycles script was not found at {0} (where this build expects it): set COMB_TOOLS=/path/to/comb/tools (the tools/ folder of comb's source)")]
    NoScript(String),
    /// The scene could not be written, or Blender could not be started.
    #[error("cannot {0}: {1}")]
    Io(String, std::io::Error),
    /// Blender failed.
    #[error("Cycles failed ({status}): {stderr}")]
    Failed {
        /// How it ended, as the OS says it (`exit status: 1`, `signal: 9 (SIGKILL)`).
        status: String,
        /// The end of what it printed.
        stderr: String,
    },
    /// What Blender wrote could not be read.
    #[error("cannot read Cycles' output: {0}")]
    Output(String),
    /// The groom's shot cannot be rendered by Cycles as comb renders it.
    #[error(transparent)]
    Groom(#[from] GroomError),
}

/// Blender's Python: `COMB_BLENDER_PYTHON`, else the repository's `.venv-blender`.
pub fn blender_python() -> PathBuf {
    std::env::var_os("COMB_BLENDER_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv-blender/bin/python"))
}

fn script() -> PathBuf {
    std::env::var_os("COMB_TOOLS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("tools"))
        .join("blender/cycles_ground_truth.py")
}

fn floats(path: &Path, values: impl Iterator<Item = f32>) -> Result<(), CyclesError> {
    let bytes: Vec<u8> = values.flat_map(f32::to_le_bytes).collect();
    std::fs::write(path, bytes).map_err(|e| CyclesError::Io(format!("write {}", path.display()), e))
}

/// The shot as the script reads it (scene.json), with the strands and scalp written beside it.
fn write_shot(dir: &Path, scene: &Scene, s: &Settings, seeds: &[u32]) -> Result<(), CyclesError> {
    let g = &scene.loaded.groom;
    let params = interpolate::InterpolateParams::from_groom(g);
    let strands = interpolate::interpolate(&scene.guides, &params);
    let n = strands.vertices as usize;
    floats(
        &dir.join("points.f32"),
        strands.positions.iter().flat_map(|p| p.to_array()),
    )?;
    // The ribbons' radius: the file's at each vertex, else tapering linearly to 0 at the tip (ribbon_geometry.wgsl).
    let radii = (0..strands.count()).flat_map(|s| (0..n).map(move |k| (s, k)));
    floats(&dir.join("radii.f32"), radii.map(|(s, k)| strands.radius_at(s, k)))?;
    // The look's channel at every vertex: its absorption (the root-to-tip change included) and its roughness, the
    // strand's or, where the guides carry a look along them, the vertex's own, as comb shades them (twin/hair.rs
    // `physical_params`; comb's lobes floor both at 0.01).
    let tip = color::Tip::from_groom(g);
    let along = |k: usize| k as f32 / (n - 1).max(1) as f32;
    let at = |(s, k): (usize, usize)| tip.look_at(&strands.look_at(s, k), along(k));
    let vertices = || (0..strands.count()).flat_map(|s| (0..n).map(move |k| (s, k)));
    floats(
        &dir.join("sigma_a.f32"),
        vertices().flat_map(|sk| at(sk).sigma_a.to_array()),
    )?;
    let rough = |beta: f32, r: f32| (beta * r).clamp(0.01, 1.0);
    floats(
        &dir.join("roughness.f32"),
        vertices().flat_map(|sk| {
            let l = at(sk);
            [
                rough(g.shading.beta_m, l.roughness),
                rough(g.shading.beta_n, l.roughness),
            ]
        }),
    )?;
    let mesh = &scene.mesh;
    floats(
        &dir.join("scalp.f32"),
        mesh.indices.iter().flat_map(|&i| mesh.positions[i as usize].to_array()),
    )?;
    // Each corner's surface as comb shades it: smooth normal, UV0, the material's factor (alpha 0: scalp.color),
    // whether the texture applies and the normal map's scale (0: none); the textures themselves as PNGs (Cycles decodes
    // the base colour as sRGB, as comb's sampler does, and the normal texture as data). Cycles builds its own tangents
    // (MikkTSpace) from the same UVs.
    floats(
        &dir.join("scalp_surface.f32"),
        mesh.indices.iter().flat_map(|&i| {
            let i = i as usize;
            let (n, uv) = (mesh.normals[i], mesh.uvs.get(i).copied().unwrap_or_default());
            let f = mesh.base_color.get(i).copied().unwrap_or_default();
            let textured = mesh.textured.get(i).copied().unwrap_or(0.0);
            let scale = mesh.normal_scale.get(i).copied().unwrap_or(0.0);
            [n.x, n.y, n.z, uv.x, uv.y, f.x, f.y, f.z, f.w, textured, scale]
        }),
    )?;
    let png = |t: &Option<crate::groom::material::Texture>, name: &str| -> Result<Option<String>, CyclesError> {
        match t {
            Some(t) => {
                let path = dir.join(name);
                image::save_buffer(&path, &t.rgba, t.width, t.height, image::ColorType::Rgba8)
                    .map_err(|e| CyclesError::Io(format!("write {}", path.display()), std::io::Error::other(e)))?;
                Ok(Some(path.display().to_string()))
            }
            None => Ok(None),
        }
    };
    let texture = png(&mesh.texture, "scalp_texture.png")?;
    let normal_texture = png(&mesh.normal_texture, "scalp_normal.png")?;
    let camera = Camera::orbit(&g.camera, s.width, s.height);
    let scalp = color::strand_color(g.scalp.color, 0.0, 0.0);
    let bounces = if s.level == Level::Full { s.bounces } else { 0 };
    let shot = serde_json::json!({
        "width": s.width,
        "height": s.height,
        "samples": s.samples,
        "seeds": seeds,
        "bounces": bounces,
        "shadows": s.level != Level::Direct,
        "vertices": n,
        "camera": {
            "view": camera.view.to_cols_array(),
            "fov_degrees": g.camera.fov,
            "near": g.camera.near,
            "far": g.camera.far,
        },
        "light": { "position": g.light.position, "color": g.light.color, "intensity": g.light.intensity },
        "hair": {
            "ior": g.shading.eta,
            "offset_degrees": -g.shading.alpha,
            "opacity": g.strands.opacity,
        },
        "scalp_color": scalp.to_array(),
        "scalp_albedo_scale": crate::render::uniforms::scalp_kd(g) * std::f32::consts::PI,
        "scalp_texture": texture,
        "scalp_normal_texture": normal_texture,
    });
    std::fs::write(dir.join("scene.json"), shot.to_string()).map_err(|e| CyclesError::Io("write scene.json".into(), e))
}

fn read_rgba(path: &Path, (w, h): (u32, u32)) -> Result<Vec<f32>, CyclesError> {
    let (pw, ph, parts) = crate::export::exr::read_parts(path).map_err(|e| CyclesError::Output(e.to_string()))?;
    if (pw, ph) != (w, h) {
        return Err(CyclesError::Output(format!(
            "{} is {pw}x{ph}, expected {w}x{h}",
            path.display()
        )));
    }
    let part = parts
        .first()
        .ok_or_else(|| CyclesError::Output(format!("{} has no part", path.display())))?;
    let channel = |name: &str| {
        part.channels
            .iter()
            .find(|(n, _)| n == name || n.ends_with(&format!(".{name}")))
            .map(|(_, v)| v.clone())
            .ok_or_else(|| {
                CyclesError::Output(format!(
                    "{} has no {name} channel (has {:?})",
                    path.display(),
                    part.channels.iter().map(|c| &c.0).collect::<Vec<_>>()
                ))
            })
    };
    let (r, g, b, a) = (channel("R")?, channel("G")?, channel("B")?, channel("A")?);
    Ok((0..r.len()).flat_map(|i| [r[i], g[i], b[i], a[i]]).collect())
}

/// RMSE over the RGB channels of two interleaved RGBA images.
pub fn rgb_rmse(a: &[f32], b: &[f32]) -> f64 {
    let (sum, n) = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .fold((0.0f64, 0usize), |(s, n), (p, q)| {
            (
                s + (0..3).map(|c| (p[c] as f64 - q[c] as f64).powi(2)).sum::<f64>(),
                n + 3,
            )
        });
    (sum / n.max(1) as f64).sqrt()
}

/// Render the shot with Cycles.
pub fn render(scene: &Scene, settings: &Settings) -> Result<CyclesFrame, CyclesError> {
    let py = blender_python();
    if !py.exists() {
        return Err(CyclesError::NoBlender(py.display().to_string()));
    }
    if !script().is_file() {
        return Err(CyclesError::NoScript(script().display().to_string()));
    }
    let dir = std::env::temp_dir().join(format!(
        "comb-cycles-{}-{:x}",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0)
    ));
    std::fs::create_dir_all(&dir).map_err(|e| CyclesError::Io(format!("create {}", dir.display()), e))?;
    let result = (|| {
        write_shot(&dir, scene, settings, &[1, 2])?;
        let out = Command::new(&py)
            .arg(script())
            .arg(&dir)
            .output()
            .map_err(|e| CyclesError::Io(format!("run {}", py.display()), e))?;
        if !out.status.success() {
            let err = String::from_utf8_lossy(&out.stderr);
            let tail: String = err
                .lines()
                .rev()
                .take(12)
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect::<Vec<_>>()
                .join("\n");
            return Err(CyclesError::Failed {
                status: out.status.to_string(),
                stderr: tail,
            });
        }
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).map_err(|e| {
            CyclesError::Output(format!(
                "the script printed no JSON ({e}): {}",
                String::from_utf8_lossy(&out.stdout)
            ))
        })?;
        let size = (settings.width, settings.height);
        let (a, b) = (
            read_rgba(&dir.join("seed_0.exr"), size)?,
            read_rgba(&dir.join("seed_1.exr"), size)?,
        );
        let rgba: Vec<f32> = a.iter().zip(&b).map(|(x, y)| 0.5 * (x + y)).collect();
        Ok(CyclesFrame {
            width: settings.width,
            height: settings.height,
            noise_rmse: rgb_rmse(&a, &b) / 2.0,
            rgba,
            seconds: report["seconds"]
                .as_array()
                .map(|v| v.iter().filter_map(|x| x.as_f64()).collect())
                .unwrap_or_default(),
            samples: settings.samples,
            blender: report["blender"].as_str().unwrap_or("unknown").to_string(),
        })
    })();
    // COMB_KEEP_CYCLES=1 keeps the shot's directory (scene.json, the strands, both seeds' EXRs) to inspect or rerun.
    if std::env::var_os("COMB_KEEP_CYCLES").is_some() {
        eprintln!("kept {}", dir.display());
    } else {
        let _ = std::fs::remove_dir_all(&dir);
    }
    result
}
