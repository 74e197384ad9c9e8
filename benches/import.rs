//! Import benchmark: a generated 100,000-strand, 2,000,000-point groom written as usdc (openusd's writer), as cyHair (comb's encoder) and as Alembic (comb's `export-abc` writer) in; median import times, the import's peak memory (a `comb check` child's max RSS) and a 1920x1080 render of it as a multiple of the bare strip pass out.
//!
//! Run with `cargo bench --bench import` (release). `COMB_IMPORT_STRANDS` changes the strand count (20 points each);
//! `COMB_IMPORT_DIR` keeps the generated files there.

mod common;
use common::time;

use comb::bench::measure::{self, Case};
use comb::groom::import::{self, cyhair};
use comb::groom::load;
use glam::Vec3;
use openusd::schemas::geom::{self, Curves, PointBased};
use openusd::sdf::Value;
use openusd::{gf, usd};
use std::path::Path;

const POINTS: usize = 20;

/// Strands on the unit sphere (the bundled scalp), each bending down under a little gravity.
fn strands(count: usize) -> Vec<Vec3> {
    let mut out = Vec::with_capacity(count * POINTS);
    for i in 0..count {
        let a = i as f32 * 2.399_963;
        let y = 1.0 - 2.0 * (i as f32 + 0.5) / count as f32;
        let r = (1.0 - y * y).max(0.0).sqrt();
        let n = Vec3::new(r * a.cos(), y, r * a.sin());
        out.extend((0..POINTS).map(|k| {
            let u = k as f32 / (POINTS - 1) as f32;
            n * (1.0 + 0.3 * u) - Vec3::Y * (0.2 * u * u)
        }));
    }
    out
}

fn write_usdc(path: &Path, points: &[Vec3], count: usize) -> anyhow::Result<()> {
    let id = "bench.usda";
    let stage = usd::Stage::builder().in_memory(id)?;
    geom::Xform::define(&stage, "/Groom")?;
    let curves = geom::BasisCurves::define(&stage, "/Groom/hair")?;
    curves.create_type_attr()?.set(Value::Token("cubic".into()))?;
    curves.create_basis_attr()?.set(Value::Token("catmullRom".into()))?;
    curves.create_wrap_attr()?.set(Value::Token("pinned".into()))?;
    curves
        .create_curve_vertex_counts_attr()?
        .set(Value::IntVec(vec![POINTS as i32; count]))?;
    curves.create_points_attr()?.set(Value::Vec3fVec(
        points.iter().map(|p| gf::Vec3f::from(p.to_array())).collect(),
    ))?;
    let widths: Vec<f32> = (0..count)
        .flat_map(|_| (0..POINTS).map(|k| 0.002 * (1.0 - k as f32 / POINTS as f32)))
        .collect();
    curves
        .create_widths_attr()?
        .set(Value::FloatVec(widths))?
        .set_metadata("interpolation", Value::Token("vertex".into()))?;
    {
        let root_id = stage
            .layer_identifiers()
            .into_iter()
            .next()
            .ok_or_else(|| anyhow::anyhow!("no root layer"))?;
        let mut layer = stage
            .layer_mut(&root_id)
            .ok_or_else(|| anyhow::anyhow!("no root layer {root_id}"))?;
        layer.edit(|l| {
            let mut root = l.pseudo_root_mut()?;
            root.set("upAxis", Value::Token("Y".into()));
            root.set("metersPerUnit", Value::Double(1.0));
            Ok(())
        })?;
    }
    stage.root_layer().export(path.to_str().unwrap())?;
    Ok(())
}

/// Peak memory of `comb check` on a groom, as comb reports it (its own VmHWM).
fn peak_rss_mib(groom: &Path) -> f64 {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
        .arg("check")
        .arg(groom)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "comb check {} failed: {}",
        groom.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    let out = String::from_utf8_lossy(&o.stdout);
    let line = out
        .lines()
        .find_map(|l| l.split_once("peak memory of this check (read, bake, bind): "))
        .map(|(_, v)| v.trim_end_matches(" MiB").to_string());
    line.and_then(|v| v.parse().ok()).unwrap_or(f64::NAN)
}

fn main() -> anyhow::Result<()> {
    let count: usize = std::env::var("COMB_IMPORT_STRANDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let runs = 5;
    let dir = tempfile::tempdir()?;
    // COMB_IMPORT_DIR keeps the generated files (and grooms) there, to profile them by hand.
    let dir_path = std::env::var("COMB_IMPORT_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| dir.path().to_path_buf());
    std::fs::create_dir_all(&dir_path)?;
    let points = strands(count);
    let usdc = dir_path.join("groom.usdc");
    write_usdc(&usdc, &points, count)?;
    let hair = dir_path.join("groom.hair");
    let file = cyhair::HairFile {
        segments: Some(vec![(POINTS - 1) as u16; count]),
        points: points.iter().map(|p| [p.x, -p.z, p.y]).collect(),
        thickness: Some(
            (0..count)
                .flat_map(|_| (0..POINTS).map(|k| 0.002 * (1.0 - k as f32 / POINTS as f32)))
                .collect(),
        ),
        default_thickness: 0.002,
        default_color: [0.3, 0.2, 0.1],
        ..Default::default()
    };
    std::fs::write(&hair, cyhair::encode(&file))?;
    let abc = dir_path.join("groom.abc");
    let curves = comb::export::usd::Curves {
        vertex_counts: vec![POINTS as u32; count],
        widths: (0..count)
            .flat_map(|_| (0..POINTS).map(|k| 0.002 * (1.0 - k as f32 / POINTS as f32)))
            .collect(),
        colors: vec![Vec3::new(0.3, 0.2, 0.1); count],
        root_uvs: vec![glam::Vec2::splat(0.5); count],
        guide: vec![true; count],
        group: vec![0; count],
        points: points.clone(),
        ..Default::default()
    };
    let info = comb::export::abc::ArchiveInfo {
        object_name: "hair".into(),
        kind: comb::export::abc::CurveKind::CatmullRom,
        description: "comb import benchmark".into(),
    };
    std::fs::write(&abc, comb::export::abc::to_abc(&curves, &info))?;
    drop(curves);
    println!(
        "comb import benchmark: {count} strands x {POINTS} points ({} points); usdc {:.1} MB, cyHair {:.1} MB, Alembic {:.1} MB; {runs} runs, ms (median, min .. max)",
        points.len(),
        std::fs::metadata(&usdc)?.len() as f64 / 1e6,
        std::fs::metadata(&hair)?.len() as f64 / 1e6,
        std::fs::metadata(&abc)?.len() as f64 / 1e6
    );
    drop((points, file));
    let groom_of = |name: &str, path: &Path| -> anyhow::Result<std::path::PathBuf> {
        let ron = format!(
            "(\n    version: 1,\n    scalp: (mesh: \"{}\", hair_map: None),\n    guides: (source: Some(\"{}\"), control_points: {POINTS}),\n    strands: (per_guide: 0, vertices: {POINTS}),\n)\n",
            Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sphere.glb").display(),
            path.display()
        );
        let groom_path = dir_path.join(format!("{name}.ron"));
        std::fs::write(&groom_path, ron)?;
        Ok(groom_path)
    };
    for (name, path) in [("usdc", &usdc), ("cyHair", &hair), ("abc", &abc)] {
        println!(
            "{name:>6} peak memory of `comb check` (import, bind):  {:8.0} MiB",
            peak_rss_mib(&groom_of(name, path)?)
        );
    }
    let sphere = comb::groom::load_mesh(&load::load_default(&[])?)?;
    for (name, path) in [("usdc", &usdc), ("cyHair", &hair), ("abc", &abc)] {
        let groom_path = groom_of(name, path)?;
        let loaded = load::load_text(
            &std::fs::read_to_string(&groom_path)?,
            load::Origin::File(groom_path.clone()),
            &[],
        )?;
        let g = &loaded.groom;
        let (read, lo, hi) = time(runs, || import::read(path, name, g).unwrap());
        println!("{name:>6} read (parse, transform):                     {read:8.1}  ({lo:.1} .. {hi:.1})");
        let (all, lo, hi) = time(runs, || import::guides(g, &loaded.origin, &sphere, None).unwrap());
        println!("{name:>6} import (read + resample + bind to the scalp): {all:8.1}  ({lo:.1} .. {hi:.1})");
        if name == "usdc" {
            let gpu = comb::render::Gpu::new(None)?;
            let renderer = comb::render::Renderer::new(gpu)?;
            let mut cases = vec![Case::new(
                "import",
                "usdc groom",
                Some(&groom_path),
                &[],
                &[],
                (1920, 1080),
            )?];
            measure::run(&renderer, &mut cases, 3, None, &mut |_| {})?;
            let c = &cases[0];
            let f = c.frame();
            println!(
                "render 1920x1080, default settings, {} strands: frame {:.0} ms ({:.0} .. {:.0}), bare strip pass {:.0} ms: {:.2}x the floor",
                c.strands(),
                f.median,
                f.min,
                f.max,
                c.floor(),
                f.median / c.floor()
            );
        }
    }
    Ok(())
}
