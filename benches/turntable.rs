//! Turntable benchmark on the GPU: the default groom at 960x540 turning 360 degrees over N frames (COMB_BENCH_FRAMES, default 120) in; the median render of one frame (its passes and read-back, scene prepared) and the whole range in one process (bake and interpolation once, the EXR, or EXR + PNG, encoded and written beside the next frame's render) as a multiple of the same frames rendered alone, out.
//!
//! Run with `cargo bench --bench turntable` (release). The target is at most 1.1x.

mod common;
use common::median;

use comb::farm::frames::Pattern;
use comb::farm::sequence::{frame_groom, render_sequence, Done, Outputs};
use comb::groom::{self, load};
use comb::render::output::render_request;
use comb::render::Renderer;
use std::time::Instant;

fn main() {
    let frames: u32 = std::env::var("COMB_BENCH_FRAMES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(120);
    let overrides: Vec<String> = [
        "outputs.width=960",
        "outputs.height=540",
        "animation.turntable_degrees=360",
        &format!("animation.period_frames={frames}"),
        "animation.light_orbit_degrees=0",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let r = Renderer::new(comb::render::Gpu::new(None).unwrap()).unwrap();
    println!(
        "comb turntable benchmark on {}: default groom, 960x540, {frames} frames",
        r.gpu.describe()
    );
    let loaded = load::load_default(&overrides).unwrap();

    // The range is measured in rounds of ROUND frames, each round timed two ways back to back so the machine's load
    // (a shared VM's neighbours) weighs on both alike: (a) the frames alone, each frame's groom rendered on a
    // prepared scene (its passes and read-back: what one frame's render costs); (b) the same frames as a range in one
    // process from the groom (bake, interpolation, every frame's EXR and PNG encoded and written atomically).
    const ROUND: u32 = 12;
    let scene = groom::bake(loaded.clone()).unwrap();
    let (prepared, _) = r.prepare(&scene).unwrap();
    let request = render_request(&loaded.groom, false).unwrap();
    r.render(&loaded.groom, &prepared, &request).unwrap();
    let frame = r.render(&loaded.groom, &prepared, &request).unwrap();
    let (parts, _) = comb::render::output::frame_parts(&frame, &scene);
    let metadata = comb::render::output::frame_metadata(&frame, &scene, &r.gpu.info).text("comb.frame", "x");
    let (exr_ms, _, _) = common::time(5, || comb::export::exr::encode_with(&parts, &metadata, false).unwrap());
    let beauty = frame.layer(&comb::render::Layer::Beauty).unwrap().to_vec();
    let (png_ms, _, _) = common::time(5, || {
        comb::export::exr::png_preview(frame.width, frame.height, &beauty).unwrap()
    });
    println!("encode alone, one thread (median of 5): EXR {exr_ms:.1} ms, PNG {png_ms:.1} ms");
    let dir = tempfile_dir();
    let exr_only = Outputs {
        exr: Pattern::parse(&dir.join("e.####.exr")).unwrap(),
        png: None,
    };
    let outputs = Outputs {
        exr: Pattern::parse(&dir.join("t.####.exr")).unwrap(),
        png: Some(Pattern::parse(&dir.join("t.####.png")).unwrap()),
    };
    let (mut singles, mut ratios, mut per_frame, mut renders, mut writes) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut exr_ratios, mut exr_per_frame) = (Vec::new(), Vec::new());
    let (mut bakes, mut prepares) = (0, 0);
    let mut first = 1;
    while first <= frames {
        let round: Vec<u32> = (first..=(first + ROUND - 1).min(frames)).collect();
        let alone: Vec<f64> = round
            .iter()
            .map(|&f| {
                let g = frame_groom(&loaded, f).unwrap();
                let t = Instant::now();
                r.render(&g, &prepared, &request).unwrap();
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        let exr = render_sequence(
            &r,
            groom::Input::Groom(loaded.clone()),
            &round,
            &exr_only,
            true,
            &|_: &Done| {},
        )
        .unwrap();
        exr_ratios.push(exr.total_ms / alone.iter().sum::<f64>());
        exr_per_frame.push(exr.total_ms / round.len() as f64);
        let report = render_sequence(
            &r,
            groom::Input::Groom(loaded.clone()),
            &round,
            &outputs,
            true,
            &|_: &Done| {},
        )
        .unwrap();
        ratios.push(report.total_ms / alone.iter().sum::<f64>());
        per_frame.push(report.total_ms / round.len() as f64);
        renders.extend(report.render_ms.iter().copied());
        writes.extend(report.write_ms.iter().copied());
        singles.extend(alone);
        bakes += report.bakes;
        prepares += report.prepares;
        first += ROUND;
    }
    let rounds = ratios.len();
    let (single, lo, hi) = median(singles.clone());
    println!(
        "single frame (passes + read-back): median {single:.1} ms ({lo:.1} .. {hi:.1}) over {} frames",
        singles.len()
    );
    let (pf, pflo, pfhi) = median(per_frame);
    let (render_med, _, _) = median(renders);
    let (write_med, _, _) = median(writes);
    println!("range in one process ({rounds} rounds of {ROUND}): {pf:.1} ms per frame ({pflo:.1} .. {pfhi:.1}; render median {render_med:.1} ms, encode + write median {write_med:.1} ms on the writer thread); baked {bakes}x and interpolated {prepares}x, once per round");
    let (epf, _, _) = median(exr_per_frame);
    let (eratio, elo, ehi) = median(exr_ratios);
    println!("range, EXR only (`comb render --frames -o`): {epf:.1} ms per frame; / the same frames alone: median {eratio:.3} ({elo:.3} .. {ehi:.3}) (target <= 1.1)");
    let (ratio, rlo, rhi) = median(ratios);
    println!("range, EXR + PNG: / the same frames alone: median {ratio:.3} ({rlo:.3} .. {rhi:.3}) over {rounds} rounds (target <= 1.1)");
    let _ = std::fs::remove_dir_all(&dir);
}

fn tempfile_dir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("comb-turntable-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
