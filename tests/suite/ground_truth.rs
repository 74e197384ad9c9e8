//! comb against a real path tracer: Blender 5 Cycles (the `bpy` module in .venv-blender) renders the same small shot as comb's physical model; the two agree within Cycles' measured noise, and each fibre parameter moved alone moves both renderers the same way.
//!
//! Skipped only with COMB_SKIP_BLENDER=1 (as the Blender round trips); CI installs Blender.

use super::gpu::renderer;
use comb::groom;
use comb::ground_truth::{cycles, score, table};

/// A few hundred strands at 160x90: seconds for both renderers.
// The scalp these scores were first measured with (albedo pi x 0.5 x the seed's hair colour 97, 87, 77, what comb's
// scalp was before it had a colour of its own and a Lambertian one under the physical model): they score the hair's
// light transport, and a bright skin-coloured scalp scores mostly its own silhouette's aliasing and its shadows.
// Single scattering unless a test turns dual on (it is the physical model's default now; Cycles' direct and shadows
// levels have no multiple scattering).
const SHOT: [&str; 11] = [
    "scalp.color=(0.4705, 0.4232, 0.3759)",
    "shading.multiple_scattering=off",
    "outputs.width=160",
    "outputs.height=90",
    "guides.count=60",
    "strands.per_guide=6",
    "shading.model=physical",
    "shading.ka=0",
    "strands.radius=0.003",
    "transparency.method=exact",
    "shading.rate=fragment",
];

fn scene(extra: &[&str]) -> groom::Scene {
    let all: Vec<String> = SHOT.iter().chain(extra).map(|s| s.to_string()).collect();
    groom::bake(groom::load::load_default(&all).unwrap()).unwrap()
}

fn skip() -> bool {
    super::blender::blender().is_none()
}

/// comb's beauty and Cycles' reference of one shot.
fn both(extra: &[&str], level: cycles::Level, samples: u32) -> (Vec<f32>, cycles::CyclesFrame) {
    let s = scene(extra);
    let settings = cycles::Settings {
        samples,
        level,
        bounces: 8,
        width: 160,
        height: 90,
    };
    let reference = cycles::render(&s, &settings).unwrap_or_else(|e| panic!("{extra:?}: {e}"));
    let (_, beauty) = {
        let r = renderer();
        table::render(&r, &s, 0).unwrap()
    };
    (beauty, reference)
}

#[test]
fn cycles_and_comb_agree_on_direct_light_within_the_noise() {
    if skip() {
        return;
    }
    let (mine, reference) = both(&["shadows.enabled=false"], cycles::Level::Direct, 32);
    let s = score(&mine, &reference.rgba);
    eprintln!(
        "direct: {s:?}, noise floor {:.5}, Cycles {:?} s",
        reference.noise_rmse, reference.seconds
    );
    assert!(
        reference.noise_rmse > 0.0 && reference.noise_rmse < 0.01,
        "noise floor {}",
        reference.noise_rmse
    );
    // Measured: ratio 0.99-1.00, RMSE about 1.3x the noise floor (the rest: ribbons vs Cycles' round curves, box filter vs coverage).
    assert!((s.luminance_ratio - 1.0).abs() < 0.03, "{s:?}");
    assert!(
        s.rmse < 2.0 * reference.noise_rmse + 1e-3,
        "{s:?} vs noise {}",
        reference.noise_rmse
    );
    // The vertex rate (the default) is within 2 % of the same.
    let (_, vertex) = {
        let r = renderer();
        table::render(&r, &scene(&["shadows.enabled=false", "shading.rate=vertex"]), 0).unwrap()
    };
    let v = score(&vertex, &reference.rgba);
    assert!(
        (v.luminance_ratio - s.luminance_ratio).abs() < 0.02,
        "vertex {v:?} vs fragment {s:?}"
    );
}

#[test]
fn shadows_from_strand_opacity_match_cycles_and_the_seed_constant_does_not() {
    if skip() {
        return;
    }
    // Dense enough for hair to shadow hair: 4,800 strands.
    let dense = [
        "guides.count=300",
        "strands.per_guide=16",
        "strands.radius=0.002",
        "transparency.method=weighted_blended",
        "shading.rate=vertex",
    ];
    let (mine, reference) = both(&dense, cycles::Level::Shadows, 32);
    let s = score(&mine, &reference.rgba);
    let mut seed_k: Vec<&str> = dense.to_vec();
    seed_k.extend(["shadows.transmittance=intensity", "shadows.intensity=10"]);
    let (_, seed) = {
        let r = renderer();
        table::render(&r, &scene(&seed_k), 0).unwrap()
    };
    let k10 = score(&seed, &reference.rgba);
    eprintln!(
        "shadows: strands {s:?}, intensity 10 {k10:?}, noise floor {:.5}",
        reference.noise_rmse
    );
    // Measured: strands 1.013, the seed's k = 10 0.867 (and 1.019 from `comb ground-truth cycles --level shadows` on
    // this shot, 2026-12-18).
    assert!((s.luminance_ratio - 1.0).abs() < 0.05, "{s:?}");
    assert!(
        k10.luminance_ratio < s.luminance_ratio - 0.05 && s.rmse < k10.rmse,
        "the seed's k = 10 is darker and further: {k10:?} vs {s:?}"
    );
}

#[test]
fn dual_scattering_closes_most_of_the_multiple_scattering_gap_for_blonde_hair() {
    if skip() {
        return;
    }
    let blonde = [
        "shading.absorption=melanin",
        "shading.eumelanin=0.3",
        "shading.pheomelanin=0.1",
        "guides.count=400",
        "strands.per_guide=16",
        "strands.radius=0.002",
        "transparency.method=weighted_blended",
        "shading.rate=vertex",
    ];
    let mut off = blonde.to_vec();
    off.push("shading.multiple_scattering=off");
    let (single, reference) = both(&off, cycles::Level::Full, 16);
    let mut on = blonde.to_vec();
    on.push("shading.multiple_scattering=dual");
    let (_, multiple) = {
        let r = renderer();
        table::render(&r, &scene(&on), 0).unwrap()
    };
    let (a, b) = (score(&single, &reference.rgba), score(&multiple, &reference.rgba));
    eprintln!("full: off {a:?}, dual {b:?}, noise floor {:.5}", reference.noise_rmse);
    assert!(
        a.luminance_ratio < 0.9,
        "without multiple scattering blonde hair is darker than Cycles: {a:?}"
    );
    assert!(
        (b.luminance_ratio - 1.0).abs() < (a.luminance_ratio - 1.0).abs() * 0.5 && b.rmse < a.rmse,
        "dual {b:?} vs off {a:?}"
    );
}

/// 4x4 block means of the per-pixel luminance (the noise of a 16-sample render averages down).
fn blocks(img: &[f32]) -> Vec<f64> {
    let (w, h, b) = (160usize, 90usize, 4usize);
    let mut out = vec![];
    for by in 0..h / b {
        for bx in 0..w / b {
            let mut sum = 0.0;
            for y in by * b..(by + 1) * b {
                for x in bx * b..(bx + 1) * b {
                    let p = &img[(y * w + x) * 4..];
                    sum += 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64;
                }
            }
            out.push(sum / (b * b) as f64);
        }
    }
    out
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let (va, vb): (f64, f64) = (
        a.iter().map(|x| (x - ma).powi(2)).sum(),
        b.iter().map(|y| (y - mb).powi(2)).sum(),
    );
    cov / (va * vb).sqrt().max(1e-30)
}

#[test]
fn each_fibre_parameter_moves_comb_and_cycles_the_same_way() {
    if skip() {
        return;
    }
    // Direct light, no shadows: the fibre model alone. Each parameter moved alone from the base;
    // the change of every 4x4 block's luminance in comb correlates with Cycles' change, and the mean
    // luminance moves the same way by about as much.
    let base = [
        "shadows.enabled=false",
        "shading.absorption=melanin",
        "shading.eumelanin=0.3",
    ];
    let (comb_base, cy_base) = both(&base, cycles::Level::Direct, 16);
    let moves: [&[&str]; 5] = [
        &["shading.beta_m=0.7"],
        &["shading.beta_n=0.8"],
        &["shading.alpha=10"],
        &["shading.eta=2.2"],
        &["shading.eumelanin=3.0"],
    ];
    for moved in moves {
        let all: Vec<&str> = base.iter().chain(moved).copied().collect();
        let (comb_moved, cy_moved) = both(&all, cycles::Level::Direct, 16);
        let dc: Vec<f64> = blocks(&comb_moved)
            .iter()
            .zip(blocks(&comb_base))
            .map(|(a, b)| a - b)
            .collect();
        let dy: Vec<f64> = blocks(&cy_moved.rgba)
            .iter()
            .zip(blocks(&cy_base.rgba))
            .map(|(a, b)| a - b)
            .collect();
        let r = correlation(&dc, &dy);
        let mean = |img: &[f32]| blocks(img).iter().sum::<f64>();
        let (rc, ry) = (
            mean(&comb_moved) / mean(&comb_base) - 1.0,
            mean(&cy_moved.rgba) / mean(&cy_base.rgba) - 1.0,
        );
        eprintln!("{moved:?}: block correlation {r:.3}, mean luminance comb {rc:+.4}, Cycles {ry:+.4}");
        assert!(r > 0.5, "{moved:?}: the two renderers' changes correlate only {r:.3}");
        assert!(
            rc.signum() == ry.signum() || (rc.abs() < 0.01 && ry.abs() < 0.01),
            "{moved:?}: comb {rc:+.4} vs Cycles {ry:+.4}"
        );
        assert!(
            (rc - ry).abs() < 0.25 * ry.abs() + 0.02,
            "{moved:?}: comb {rc:+.4} vs Cycles {ry:+.4}"
        );
        assert!(
            score(&comb_moved, &cy_moved.rgba).rmse < 2.0 * cy_moved.noise_rmse + 2e-3,
            "{moved:?}: moved shot differs beyond the noise"
        );
    }
}

#[test]
fn the_quick_ground_truth_table_is_written_and_spliced_into_the_guide() {
    if skip() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (md, guide) = (dir.path().join("gt.md"), dir.path().join("TRADEOFFS.md"));
    std::fs::write(&guide, "# Guide\n\nkept text\n").unwrap();
    let o = super::comb(&[
        "ground-truth",
        "table",
        "--quick",
        "-o",
        md.to_str().unwrap(),
        "--tradeoffs",
        guide.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", super::stderr(&o));
    let table = std::fs::read_to_string(&md).unwrap();
    // Every groom at every level, every row a finite score.
    for groom in ["hairball", "blonde hairball", "dark hairball", "suzanne_long (styled)"] {
        for level in ["direct", "direct + shadows", "multiple scattering"] {
            assert!(
                table.contains(&format!("### {groom}, {level}\n")),
                "{groom} / {level} missing:\n{table}"
            );
        }
    }
    let rows: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| comb configuration"))
        .collect();
    assert!(rows.len() >= 4 * 3 * 7, "{} rows", rows.len());
    for row in rows {
        assert!(!row.contains("NaN") && !row.contains("inf"), "{row}");
    }
    let doc = std::fs::read_to_string(&guide).unwrap();
    assert!(
        doc.starts_with("# Guide\n\nkept text\n") && doc.contains(table.trim_end()),
        "{doc}"
    );
}

#[test]
fn without_blender_the_message_says_how_to_point_at_it_and_a_failed_run_says_how_it_ended() {
    // No Blender needed: a Python that does not exist, and one that fails at once.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cycles.exr");
    let run = |python: &str, command: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
            .env("COMB_BLENDER_PYTHON", python)
            .args([command, "cycles", "-o", out.to_str().unwrap()])
            .args([
                "--width",
                "8",
                "--height",
                "8",
                "--samples",
                "1",
                "--set",
                "guides.count=4",
            ])
            .output()
            .unwrap()
    };
    let o = run("/nonexistent/python", "ground-truth");
    let err = super::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let line = err
        .lines()
        .find(|l| l.contains("/nonexistent/python"))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(line.contains("COMB_BLENDER_PYTHON=/path/to/python"), "{line}");
    let o = run("/bin/false", "ground-truth");
    let err = super::stderr(&o);
    assert!(
        err.contains("Cycles failed (exit status: 1)") && !err.contains("exit exit"),
        "{err}"
    );
    // The old command name still works, and says the new one.
    let o = run("/nonexistent/python", "reference");
    let err = super::stderr(&o);
    assert!(
        err.contains("warning: `comb reference` is now called `comb ground-truth`"),
        "{err}"
    );
    assert!(err.contains("COMB_BLENDER_PYTHON"), "{err}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn cycles_draws_a_usd_files_colour_and_roughness_along_the_strands_as_comb_does() {
    if skip() {
        return;
    }
    // The curves of tests/suite/look.rs: red and smooth at the roots, blue and rough at the tips, per point.
    let dir = tempfile::tempdir().unwrap();
    let ramp = super::look::groom_of(dir.path(), "ramp");
    let sets: Vec<String> = [
        SHOT[0],
        SHOT[1],
        SHOT[6],
        SHOT[7],
        SHOT[9],
        SHOT[10],
        "shadows.enabled=false",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let s = groom::open(Some(&ramp), &sets).and_then(groom::scene).unwrap();
    let (w, h) = (s.loaded.groom.outputs.width, s.loaded.groom.outputs.height);
    let reference = cycles::render(
        &s,
        &cycles::Settings {
            samples: 32,
            level: cycles::Level::Direct,
            bounces: 8,
            width: w,
            height: h,
        },
    )
    .unwrap();
    let (_, mine) = {
        let r = renderer();
        table::render(&r, &s, 0).unwrap()
    };
    let whole = score(&mine, &reference.rgba);
    // Each end's mean colour (the root and tip thirds of the image's curves): Cycles reads the same absorption and
    // roughness per vertex, so both renderers' ends have the same hue and brightness.
    let mean = |img: &[f32], cols: std::ops::Range<usize>| {
        let px: Vec<&[f32]> = img
            .chunks_exact(4)
            .enumerate()
            .filter(|(i, _)| cols.contains(&(i % w as usize)))
            .map(|(_, p)| p)
            .collect();
        let n = px.len().max(1) as f32;
        [0, 1, 2].map(|c| px.iter().map(|p| p[c]).sum::<f32>() / n)
    };
    let roots = super::look::column(&ramp, -1.0)..super::look::column(&ramp, -1.0 / 3.0 - 0.15);
    let tips = super::look::column(&ramp, 1.0 / 3.0 + 0.15)..super::look::column(&ramp, 1.0) + 1;
    let ends = [("roots", roots), ("tips", tips)]
        .map(|(name, cols)| (name, mean(&mine, cols.clone()), mean(&reference.rgba, cols)));
    eprintln!(
        "look along the strands: {whole:?}, noise floor {:.5}; ends (comb, Cycles): {ends:?}",
        reference.noise_rmse
    );
    // Measured: luminance ratio 1.08, RMSE 0.031 against a noise floor of 0.0006 (8 ribbons 3 px wide against Cycles'
    // round curves: mostly their silhouettes); blue / red at the roots 0.87 (comb) and 0.83 (Cycles), at the tips 1.07
    // and 1.08.
    assert!((whole.luminance_ratio - 1.0).abs() < 0.1, "{whole:?}");
    let hue = |c: [f32; 3]| c[2] / c[0].max(1e-6);
    // Cycles draws the change along the strands itself: its tips are bluer than its roots.
    assert!(
        hue(ends[1].2) > 1.15 * hue(ends[0].2),
        "Cycles: roots {:?}, tips {:?}",
        ends[0].2,
        ends[1].2
    );
    for (name, a, b) in ends {
        assert!(
            (hue(a) / hue(b) - 1.0).abs() < 0.1,
            "{name}: comb {a:?} Cycles {b:?}: blue / red {} vs {}",
            hue(a),
            hue(b)
        );
    }
}
