//! Bench output: a finished [`Report`] in; CSV (timings, errors, level of detail), Markdown tables, PNG plots and the TRADEOFFS.md guide (or only its level-of-detail section) out, every file written atomically.

use super::lod::{self, LodSuite, Part};
use super::measure::Case;
use super::plot::{self, Chart, Line, Point};
use super::stats::{self, Fit};
use super::{BenchError, Report};
use crate::export::atomic;
use crate::groom::schema::Preset;
use crate::groom::Set;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The plots a run draws, by file name.
pub const PLOTS: [&str; 5] = [
    "ladder_pareto.png",
    "seed_guides.png",
    "seed_strands.png",
    "scaling_strands.png",
    "scaling_resolution.png",
];
/// The tables a run writes, by file name.
pub const TABLES: [&str; 4] = ["timings.csv", "errors.csv", "lod.csv", "bench.md"];
/// The marked section of docs/TRADEOFFS.md the `lod` suite writes (a `--only lod` run rewrites only it).
pub const LOD_SECTION: &str = "lod";

fn ms(s: f64) -> String {
    if s >= 100.0 {
        format!("{s:.0}")
    } else if s >= 10.0 {
        format!("{s:.1}")
    } else {
        format!("{s:.2}")
    }
}

fn sci(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.2e}")
    }
}

fn db(v: f64) -> String {
    if v.is_infinite() {
        "inf".into()
    } else {
        format!("{v:.1}")
    }
}

fn span(c: &Case) -> String {
    let f = c.frame();
    format!("{} ({}..{})", ms(f.median), ms(f.min), ms(f.max))
}

/// Every number of the report must be finite (PSNR may be infinite only where the error is 0).
pub fn check_finite(r: &Report) -> Result<(), BenchError> {
    let all = r
        .seed
        .iter()
        .map(|(c, _)| c)
        .chain(&r.ladder)
        .chain(&r.strands)
        .chain(&r.resolutions)
        .chain(&r.deep)
        .chain(r.lod.cases.iter().map(|c| &c.case));
    for c in all {
        let f = c.frame();
        let mut nums = vec![
            ("frame median", f.median),
            ("frame min", f.min),
            ("frame max", f.max),
            ("floor", c.floor()),
        ];
        nums.extend(c.pass_summaries().into_iter().map(|(_, s)| ("pass median", s.median)));
        for e in &c.errors {
            nums.push(("rmse", e.rmse));
            nums.push(("max abs", e.max_abs));
            if !(e.psnr_db.is_finite() || e.rmse == 0.0) {
                return Err(BenchError::NotFinite(format!(
                    "{}: {} PSNR {}",
                    c.label, e.layer, e.psnr_db
                )));
            }
        }
        if f.runs == 0 {
            return Err(BenchError::NotFinite(format!("{}: no timed frames", c.label)));
        }
        if let Some((what, v)) = nums.into_iter().find(|(_, v)| !v.is_finite()) {
            return Err(BenchError::NotFinite(format!("{}: {what} = {v}", c.label)));
        }
    }
    let l = &r.lod;
    for (i, c) in l.cases.iter().enumerate() {
        if !l.floor(i).is_finite() || c.case.lod.is_none() {
            return Err(BenchError::NotFinite(format!(
                "{}: x1 floor {} or no level-of-detail plan",
                c.case.label,
                l.floor(i)
            )));
        }
    }
    for p in &l.comparisons {
        let label = &l.cases[p.auto].case.label;
        let nums = [
            ("luminance ratio", p.luminance_ratio),
            ("alpha ratio", p.alpha_ratio),
            ("rmse", p.rmse),
        ];
        if let Some((what, v)) = nums.into_iter().find(|(_, v)| !v.is_finite()) {
            return Err(BenchError::NotFinite(format!("{label}: {what} = {v}")));
        }
        if !(p.psnr_db.is_finite() || p.rmse == 0.0) {
            return Err(BenchError::NotFinite(format!("{label}: PSNR {}", p.psnr_db)));
        }
    }
    Ok(())
}

/// (time, beauty RMSE) of every ladder point.
fn ladder_points(r: &Report) -> Vec<(f64, f64)> {
    r.ladder
        .iter()
        .map(|c| (c.frame().median, c.error("beauty").map(|e| e.rmse).unwrap_or(f64::NAN)))
        .collect()
}

/// Least-squares frame time against strands and against pixels.
pub fn fits(r: &Report) -> (Option<Fit>, Option<Fit>) {
    let strands: Vec<(f64, f64)> = r
        .strands
        .iter()
        .map(|c| (c.strands() as f64, c.frame().median))
        .collect();
    let pixels: Vec<(f64, f64)> = r
        .resolutions
        .iter()
        .map(|c| (c.width as f64 * c.height as f64, c.frame().median))
        .collect();
    (stats::fit_line(&strands), stats::fit_line(&pixels))
}

/// The guide-count ratio: slowest / fastest frame of the 25,600-strand guide experiment (400 .. 3,200 guides, interpolated), in ms and in multiples of each case's floor.
pub fn guide_ratio(r: &Report) -> (f64, f64) {
    let cases: Vec<&Case> = r
        .seed
        .iter()
        .filter(|(c, row)| c.group == "guides" && row.per_guide > 1)
        .map(|(c, _)| c)
        .collect();
    let ratio = |v: Vec<f64>| v.iter().cloned().fold(f64::MIN, f64::max) / v.iter().cloned().fold(f64::MAX, f64::min);
    (
        ratio(cases.iter().map(|c| c.frame().median).collect()),
        ratio(cases.iter().map(|c| c.frame().median / c.floor()).collect()),
    )
}

/// The Markdown body: header, seed experiments, ladder with Pareto front, scaling, passes. `plots` is the link prefix of the PNGs.
pub fn markdown(r: &Report, plots: &str) -> String {
    let h = &r.header;
    let mut md = String::new();
    let _ = writeln!(md, "Adapter: **{}**; commit `{}`; started {} UTC; {:.0} s; {} CPU thread(s) visible; groom {}; {} run; every case is rendered once to warm up, then timed {} times (seed experiments), {} times (ladder) and {} time(s) (scaling), round robin within each suite; tables give the median (min..max). Pass times are GPU timestamps (from the previous pass's end, or the pass's own start after a CPU wait, to its end; wall clock where the adapter has none); a frame is interpolation (wall clock) plus every pass but readback; \"x floor\" divides by the bare flat-colour strip pass of the same strands in the same run.\n",
        h.adapter, h.commit, h.started, h.seconds, h.cpus, h.groom, if h.quick { "quick (CI sizes: timings meaningless)" } else { "full" }, h.sizes.runs, h.sizes.ladder_runs, h.sizes.scaling_runs);

    let _ = writeln!(md, "## The seed's experiments\n\ncomb: {} at {}x{}, the groom's settings (depth peeling, deep opacity shadows). Thesis: {}. Different hardware and a different machine class: compare the shape (ratios to the 400 x 64 row), not the milliseconds.\n", h.adapter, h.sizes.width, h.sizes.height, super::suites::THESIS_HARDWARE);
    let _ = writeln!(md, "| experiment | source of the seed's number | configuration | seed ms | seed / first row | comb ms median (min..max) | comb x floor | comb / first row |\n|---|---|---|---|---|---|---|---|");
    let first = |group: &str| {
        r.seed
            .iter()
            .find(|(c, _)| c.group == group || (group == "strands" && c.group == "guides"))
            .map(|(c, row)| (c.frame().median, row.ms))
    };
    for (c, row) in &r.seed {
        let (c0, t0) = first(&c.group).unwrap_or((f64::NAN, f64::NAN));
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.2} | {} | {:.2} | {:.2} |",
            c.group,
            row.table,
            c.label,
            ms(row.ms),
            row.ms / t0,
            span(c),
            c.frame().median / c.floor(),
            c.frame().median / c0
        );
    }
    for (c, row) in r.seed.iter().filter(|(c, _)| c.group == "ancestor") {
        let _ = writeln!(md, "\n{}", seed_ancestor_sentence(c, row));
    }
    let (ratio_ms, ratio_floor) = guide_ratio(r);
    let _ = writeln!(md, "\nGuide-count ratio (slowest / fastest of 400 x 64 .. 3,200 x 8, 25,600 strands): comb **{ratio_ms:.2}** in ms, {ratio_floor:.2} in multiples of each case's floor; thesis {:.2}.\n", 123.46 / 17.85);
    let _ = writeln!(
        md,
        "![guide experiment]({plots}seed_guides.png)\n![strand experiment]({plots}seed_strands.png)\n"
    );

    let reference = r.ladder.first();
    let ref_ms = reference.map(|c| c.frame().median).unwrap_or(f64::NAN);
    let pts = ladder_points(r);
    let front = stats::pareto_front(&pts);
    let _ = writeln!(md, "## The accuracy ladder\n\nEvery point changes one knob of the reference configuration (`{}`), at {}x{} (half the seed experiments' size each way: the reference frame is the costliest of the run); presets change several. Error of the warm-up frame against the reference's: RMSE and PSNR (peak 1) of beauty (premultiplied RGBA), RMSE of alpha, depth (linear view depth of the nearest surface, camera.far where empty, scene units; for cases with exact transparency, which writes no hair depth, it comes from an opaque frame of the same scene) and shadow (transmittance). **bold** = on the Pareto front of (frame time, beauty RMSE). The shading-model rows measure a different look, not an approximation: the physical model is the reference because it is the energy-conserving one.\n", Set::args(&super::suites::reference(&h.sizes)).join(" "), h.sizes.ladder_size.0, h.sizes.ladder_size.1);
    let _ = writeln!(md, "| knob | configuration | frame ms median (min..max) | x reference | beauty RMSE | beauty PSNR dB | alpha RMSE | depth RMSE | shadow RMSE | peel layers |\n|---|---|---|---|---|---|---|---|---|---|");
    for (i, c) in r.ladder.iter().enumerate() {
        let e = |l: &str| c.error(l).map(|e| sci(e.rmse)).unwrap_or_else(|| "-".into());
        let label = if front.contains(&i) {
            format!("**{}**", c.label)
        } else {
            c.label.clone()
        };
        let _ = writeln!(
            md,
            "| {} | {label} | {} | {:.2} | {} | {} | {} | {} | {} | {} |",
            c.group,
            span(c),
            c.frame().median / ref_ms,
            e("beauty"),
            c.error("beauty").map(|e| db(e.psnr_db)).unwrap_or_default(),
            e("alpha"),
            e("depth"),
            e("shadow"),
            c.peel_layers
        );
    }
    let _ = writeln!(md, "\n### Pareto front (frame time against beauty RMSE)\n\n| configuration | frame ms | x reference | beauty RMSE | PSNR dB |\n|---|---|---|---|---|");
    for &i in &front {
        let c = &r.ladder[i];
        let e = c.error("beauty");
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {} | {} |",
            c.label,
            ms(c.frame().median),
            c.frame().median / ref_ms,
            e.map(|e| sci(e.rmse)).unwrap_or_default(),
            e.map(|e| db(e.psnr_db)).unwrap_or_default()
        );
    }
    let _ = writeln!(md, "\n![time against error]({plots}ladder_pareto.png)\n");

    let (fs, fp) = fits(r);
    let _ = writeln!(md, "## Scaling\n\nFrame time against strand count (64 per guide, {}x{}) and against resolution ({} guides x 64), both with `{}` on the groom's other settings; least-squares lines.\n", h.sizes.width, h.sizes.height, (400 / h.sizes.guide_divisor).max(1), Set::args(&super::suites::scaling_base(&h.sizes)).join(" "));
    let _ = writeln!(
        md,
        "| strands | frame ms median (min..max) | x floor | ms per 1,000 strands |\n|---|---|---|---|"
    );
    for c in &r.strands {
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {:.3} |",
            c.strands(),
            span(c),
            c.frame().median / c.floor(),
            c.frame().median / c.strands().max(1) as f64 * 1e3
        );
    }
    if let Some(f) = fs {
        let _ = writeln!(
            md,
            "\nFit: frame ms = {:.1} + **{:.3} ms per 1,000 strands** x strands/1,000 (R² {:.4}).\n",
            f.intercept,
            f.slope * 1e3,
            f.r2
        );
    }
    let _ = writeln!(
        md,
        "| resolution | pixels | frame ms median (min..max) | x floor |\n|---|---|---|---|"
    );
    for c in &r.resolutions {
        let _ = writeln!(
            md,
            "| {}x{} | {} | {} | {:.2} |",
            c.width,
            c.height,
            c.width as u64 * c.height as u64,
            span(c),
            c.frame().median / c.floor()
        );
    }
    if let Some(f) = fp {
        let _ = writeln!(
            md,
            "\nFit: frame ms = {:.1} + **{:.2} ms per megapixel** x megapixels (R² {:.4}).\n",
            f.intercept,
            f.slope * 1e6,
            f.r2
        );
    }
    let _ = writeln!(
        md,
        "![strands]({plots}scaling_strands.png)\n![resolution]({plots}scaling_resolution.png)\n"
    );

    md += &deep_section(r);
    md += &lod_section(r);

    let _ = writeln!(md, "## Every pass\n\nMedian ms of each pass (timed frames), per case.\n\n| suite | configuration | passes |\n|---|---|---|");
    let suites = [
        ("seed", r.seed.iter().map(|(c, _)| c).collect::<Vec<_>>()),
        ("ladder", r.ladder.iter().collect()),
        ("strands", r.strands.iter().collect()),
        ("resolution", r.resolutions.iter().collect()),
        ("deep", r.deep.iter().collect()),
        ("lod", r.lod.cases.iter().map(|c| &c.case).collect()),
    ];
    for (suite, cases) in suites {
        for c in cases {
            let passes: Vec<String> = c
                .pass_summaries()
                .iter()
                .map(|(n, s)| format!("{n} {}", ms(s.median)))
                .collect();
            let _ = writeln!(md, "| {suite} | {} | {} |", c.label, passes.join(", "));
        }
    }
    md
}

/// The deep suite: what the deep image's passes cost as multiples of the floor, against one hardware peel layer, and
/// the files' sizes per compression (empty when the suite did not run).
fn deep_section(r: &Report) -> String {
    let mut md = String::new();
    if r.deep.is_empty() {
        return md;
    }
    let pass = |c: &Case, name: &str| {
        c.pass_summaries()
            .into_iter()
            .find(|(n, _)| n == name)
            .map_or(0.0, |(_, s)| s.median)
    };
    let deep_ms = |c: &Case| pass(c, "deep.lists") + pass(c, "deep.gather");
    let one_peel = r.deep.iter().map(|c| pass(c, "peel.1")).find(|&ms| ms > 0.0);
    let base = r.deep.first().map(|c| c.frame().median).unwrap_or(f64::NAN);
    let _ = writeln!(md, "## The deep image\n\nThe groom's frame at {}x{} without and with the `deep` layer (deep.lists: every fragment and its strand into per-pixel lists; deep.gather: read back and sorted per pixel on the CPU, or, from the peel, its layers' depths read back), and the hardware depth peel whose second layer (`peel.1`) is one peel pass. Writing the file is not part of the frame (encode times below).\n", r.header.sizes.width, r.header.sizes.height);
    let _ = writeln!(md, "| configuration | frame ms median (min..max) | x floor | deep passes ms | deep passes x floor | added to the frame, x floor | x one peel pass |\n|---|---|---|---|---|---|---|");
    for c in &r.deep {
        let f = c.floor();
        let added = c.frame().median - base;
        let per_peel = one_peel.map_or("-".to_string(), |p| format!("{:.2}", deep_ms(c) / p));
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {} | {:.2} | {:.2} | {per_peel} |",
            c.label,
            span(c),
            c.frame().median / f,
            ms(deep_ms(c)),
            deep_ms(c) / f,
            added / f
        );
    }
    if let Some(p) = one_peel {
        let floor = r
            .deep
            .iter()
            .find(|c| pass(c, "peel.1") > 0.0)
            .map_or(f64::NAN, |c| c.floor());
        let _ = writeln!(
            md,
            "\nOne peel pass (`peel.1`, hardware raster): {} = {:.2} x floor.\n",
            ms(p),
            p / floor
        );
    }
    if !r.deep_files.is_empty() {
        let _ = writeln!(md, "| source | compression | samples | samples per pixel | MB | MB per megapixel | encode ms |\n|---|---|---|---|---|---|---|");
        for d in &r.deep_files {
            let mb = d.bytes as f64 / 1e6;
            let _ = writeln!(
                md,
                "| {} | {} | {} | {:.2} | {:.1} | {:.1} | {:.0} |",
                d.source,
                d.compression,
                d.samples,
                d.samples as f64 / (d.megapixels * 1e6),
                mb,
                mb / d.megapixels,
                d.encode_ms
            );
        }
        md += "\n";
    }
    md
}

/// The sentence under the seed table for one of the ancestor's-scene rows: comb's time on the seed's scene with the
/// ancestor's settings, and the ancestor's dated times on its own shot (never a ratio against SPEC.md's first
/// measurement, which was another day and another scene).
pub fn seed_ancestor_sentence(c: &Case, row: &super::suites::ThesisRow) -> String {
    let shot = lod::ANCESTOR_SHOTS
        .iter()
        .find(|s| s.map_size == row.map_size.unwrap_or(1024))
        .unwrap_or(&lod::ANCESTOR_SHOTS[0]);
    format!(
        "The {}: comb {} ms = {:.2} x floor. This is the hairball with the ancestor's settings, not the ancestor's shot: \
         SPEC.md's {} ms was a first measurement of the ancestor on another day and is not divided by here. Side by side \
         on the ancestor's own shot with {} (its head and hair map, ../shared/ancestor/README.md, {}): the ancestor \
         {} (median of frames 2-4), comb {}; the lod suite's time of comb on that shot is in \"Level of detail \
         and culling\".",
        c.label,
        ms(c.frame().median),
        c.frame().median / c.floor(),
        ms(row.ms),
        shot.shot,
        lod::ANCESTOR_DATE,
        shot.ancestor,
        shot.comb
    )
}

/// `a / b` as `0.00`, or `-`.
fn x(a: f64, b: f64) -> String {
    let v = stats::ratio(a, b);
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "-".into()
    }
}

/// The median ms of the passes of `c` whose name starts with `prefix`, summed.
fn passes_ms(c: &Case, prefix: &str) -> f64 {
    c.pass_summaries()
        .iter()
        .filter(|(n, _)| n.starts_with(prefix))
        .map(|(_, s)| s.median)
        .sum()
}

/// The lod suite's section (between `<!-- lod:begin -->` markers; empty when the suite did not run): the distance
/// table with auto against off, the same at x8 with exact transparency, culling, the ancestor's own shot.
pub fn lod_section(r: &Report) -> String {
    let l: &LodSuite = &r.lod;
    let mut md = String::new();
    if l.cases.is_empty() {
        return md;
    }
    let h = &r.header;
    let load = match h.load {
        Some((a, b)) => format!("1-minute load average {a:.2} at the start and {b:.2} at the end of the run"),
        None => "load average not reported".into(),
    };
    let _ = writeln!(
        md,
        "<!-- {}:begin (written by comb bench --tradeoffs; a run with --only lod rewrites only this section) -->",
        LOD_SECTION
    );
    let _ = writeln!(md, "## Level of detail and culling\n");
    let _ = writeln!(md, "Measured by `comb bench --only lod --tradeoffs docs/TRADEOFFS.md` (or the full bench) on {}; commit `{}`; started {} UTC; {:.0} s; {} CPU thread(s) visible, {load}; {} run at {}x{}. Every case of the suite is rendered once to warm up, then timed {} times, all of them round robin; a frame is the frame's time without first-use pipeline compiles (interpolation plus every pass but readback), median (min..max). \"x bare strip\" divides by the bare flat-colour strip pass (the raster floor) of the same groom's x1 frame with every strand and vertex (`lod.mode=off`), measured in the same run.\n",
        h.adapter, h.commit, h.started, h.seconds, h.cpus, if h.quick { "quick (CI sizes: timings meaningless)" } else { "full" }, h.sizes.width, h.sizes.height, h.sizes.runs);
    let _ = writeln!(md, "`lod.mode=auto` (the default) keeps every strand of hair spanning `lod.screen_size` of the image height, (size / that)² of them below it but never fewer than `lod.strands_per_pixel` over each pixel of the hair's footprint (a prefix of a fixed rank order, the kept strands widened to carry the dropped ones' coverage) and skips vertices where segments are shorter than `lod.segment_px` on screen and the chord stays within `lod.chord_px`; `off` draws every strand and vertex. Each auto row is compared with the off row of the same view: mean luminance and mean alpha of the beauty (premultiplied, every pixel) auto / off, and the beauty's RMSE and PSNR (peak 1) against the off frame. Camera distance is a multiple of the groom's own `camera.distance`.\n");

    let header = "| groom | camera distance | transparency | lod | frame ms median (min..max) | x bare strip (x1) | strands drawn | vertices per strand | auto / off frame | luminance auto / off | alpha auto / off | beauty RMSE | PSNR dB |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|";
    let row = |md: &mut String, i: usize| {
        let c = &l.cases[i];
        let f = c.case.frame().median;
        let (drawn, strands, v_drawn, vertices) = l.drawn(i);
        let cmp = l.comparison(i);
        let method = format!("{:?}", c.case.scene.loaded.groom.transparency.method).to_lowercase();
        let layers = c.case.scene.loaded.groom.transparency.layers;
        let method = if method.contains("peel") {
            format!("depth_peel {layers}")
        } else {
            method
        };
        let dash = || "-".to_string();
        let _ = writeln!(
            md,
            "| {} | x{} ({:.1}) | {method} | {} | {} | {} | {drawn} of {strands} | {v_drawn} of {vertices} | {} | {} | {} | {} | {} |",
            c.groom,
            c.multiple,
            c.case.scene.loaded.groom.camera.distance,
            if c.auto { "**auto**" } else { "off" },
            span(&c.case),
            x(f, l.floor(i)),
            cmp.map_or_else(dash, |p| x(f, l.cases[p.off].case.frame().median)),
            cmp.map_or_else(dash, |p| format!("{:.3}", p.luminance_ratio)),
            cmp.map_or_else(dash, |p| format!("{:.3}", p.alpha_ratio)),
            cmp.map_or_else(dash, |p| sci(p.rmse)),
            cmp.map_or_else(dash, |p| db(p.psnr_db)),
        );
    };
    let _ = writeln!(md, "### Distance\n\n{header}");
    for i in (0..l.cases.len()).filter(|&i| l.cases[i].part == Part::Distance) {
        row(&mut md, i);
    }
    let grooms: Vec<&str> = {
        let mut g: Vec<&str> = l
            .cases
            .iter()
            .filter(|c| c.part == Part::Distance)
            .map(|c| c.groom.as_str())
            .collect();
        g.dedup();
        g
    };
    let pick = |part: Part, groom: &str, m: u32, auto: bool| {
        l.find(|c| c.part == part && c.groom == groom && c.multiple == m && c.auto == auto)
    };
    let median = |i: Option<usize>| i.map_or(f64::NAN, |i| l.cases[i].case.frame().median);
    md += "\n";
    let far = *lod::DISTANCES.last().unwrap_or(&1);
    for g in &grooms {
        let (x1, off_far, auto_far) = (
            median(pick(Part::Distance, g, 1, false)),
            median(pick(Part::Distance, g, far, false)),
            median(pick(Part::Distance, g, far, true)),
        );
        let cmps: Vec<&lod::Comparison> = l
            .comparisons
            .iter()
            .filter(|p| l.cases[p.auto].part == Part::Distance && l.cases[p.auto].groom == *g)
            .collect();
        let range = |f: &dyn Fn(&lod::Comparison) -> f64| {
            let v: Vec<f64> = cmps.iter().map(|p| f(p)).collect();
            (
                v.iter().cloned().fold(f64::MAX, f64::min),
                v.iter().cloned().fold(f64::MIN, f64::max),
            )
        };
        let (lum_lo, lum_hi) = range(&|p| p.luminance_ratio);
        let (a_lo, a_hi) = range(&|p| p.alpha_ratio);
        let thinned: Vec<String> = cmps
            .iter()
            .filter(|p| {
                let (d, n, vd, v) = l.drawn(p.auto);
                d < n || vd < v
            })
            .map(|p| format!("x{}", l.cases[p.auto].multiple))
            .collect();
        let far_drawn = pick(Part::Distance, g, far, true).map(|i| l.drawn(i));
        let _ = writeln!(md, "- **{g}**: with every strand (off), x{far} costs {} of the x1 frame ({} ms against {} ms); auto brings x{far} to {} ms, {} of off there{}. Auto thins or steps vertices at {}. Across the distances auto / off mean luminance is {:.3}..{:.3} and mean alpha {:.3}..{:.3}.",
            x(off_far, x1), ms(off_far), ms(x1), ms(auto_far), x(auto_far, off_far),
            far_drawn.map_or(String::new(), |(d, n, vd, v)| format!(", drawing {d} of {n} strands and {vd} of {v} vertices each")),
            if thinned.is_empty() { "no distance".to_string() } else { thinned.join(", ") },
            lum_lo, lum_hi, a_lo, a_hi);
    }
    md += "\nThe frame does not fall with the pixels it covers as fast as the strands drawn fall: the light's maps (`shadow.*` passes) are drawn at `shadows.map_size` whatever the camera's distance (unless it is `auto`), and the passes that run once per frame (interpolation of every strand, clears, resolves at the full image size) stay. Per pass medians of every row are in the run's timings.csv (suite `lod`), and under \"Every pass\" after a full run.\n";

    // Exact transparency at x8.
    let exact: Vec<usize> = (0..l.cases.len()).filter(|&i| l.cases[i].part == Part::Exact).collect();
    if !exact.is_empty() {
        let _ = writeln!(md, "\n### At x{} with exact transparency\n\nThe grooms' own transparency is a depth peel that keeps only the nearest `transparency.layers` fragments of each pixel (3 on the hairball, 4 on suzanne_long): at a distance many strands share a pixel, the off frame itself loses the coverage of every strand past the k-th, and fewer, wider strands lose less of it, so under the peel auto against off compares two truncations, not the thinning. `transparency.method=exact` composites every fragment in order, so these rows measure the level of detail's own error.\n\n{header}", lod::EXACT_AT);
        for &i in &exact {
            row(&mut md, i);
        }
        md += "\n";
        for g in &grooms {
            let alpha = |part: Part, auto: bool| {
                pick(part, g, lod::EXACT_AT, auto)
                    .and_then(|i| l.cases[i].mean)
                    .map_or(f64::NAN, |m| m.1)
            };
            let lum = |part: Part, auto: bool| {
                pick(part, g, lod::EXACT_AT, auto)
                    .and_then(|i| l.cases[i].mean)
                    .map_or(f64::NAN, |m| m.0)
            };
            let _ = writeln!(md, "- **{g}** at x{}: auto / off under the peel: luminance {}, alpha {}; with exact transparency: luminance {}, alpha {}. The peel's own truncation: its off frame has {} of the exact off frame's alpha and {} of its luminance.",
                lod::EXACT_AT,
                x(lum(Part::Distance, true), lum(Part::Distance, false)), x(alpha(Part::Distance, true), alpha(Part::Distance, false)),
                x(lum(Part::Exact, true), lum(Part::Exact, false)), x(alpha(Part::Exact, true), alpha(Part::Exact, false)),
                x(alpha(Part::Distance, false), alpha(Part::Exact, false)), x(lum(Part::Distance, false), lum(Part::Exact, false)));
        }
    }

    // Culling.
    let cull: Vec<usize> = (0..l.cases.len()).filter(|&i| l.cases[i].part == Part::Cull).collect();
    if !cull.is_empty() {
        let _ = writeln!(md, "\n### Culling\n\n`camera.target` moved sideways (the camera with it, looking the same way) until the centre of the hair's bounds sits on the frame's left edge, so about half the hair is outside the frame; `lod.mode=off` in every row, so only culling changes what is drawn (`lod.cull`: strands whose bounds lie outside the view volume are skipped in every strand pass; the light's passes cull against the light's frustum, which `shadows.fit` (the default) fits to what the visible pixels read, so it leaves out the hair beyond; the whole-cone row is the frustum before the fit, around the scene's bounding sphere). The centred row is the x1 off row above. Target: with culling, at most 0.6x the centred frame. Passes, medians: the per-vertex stages (`shadow.strands`, `shade.strands`), the camera's raster and resolve passes (every other pass but interpolation and the light's), the light's maps (the other `shadow.*` passes).\n\n| groom | view | lod.cull | light's frustum | frame ms median (min..max) | x centred | x bare strip (x1) | per-vertex stages ms | camera raster and resolve ms | light's maps ms |\n|---|---|---|---|---|---|---|---|---|---|");
        // (per-vertex stages, camera raster and resolve, light's maps), ms.
        let split = |c: &Case| {
            let vertex = passes_ms(c, "shadow.strands") + passes_ms(c, "shade.strands");
            let light = passes_ms(c, "shadow.") - passes_ms(c, "shadow.strands");
            let all: f64 = c.pass_summaries().iter().map(|(_, s)| s.median).sum();
            (vertex, all - vertex - light - passes_ms(c, "interpolate"), light)
        };
        for g in &grooms {
            let Some(centred) = pick(Part::Distance, g, 1, false) else {
                continue;
            };
            let base = l.cases[centred].case.frame().median;
            let line = |md: &mut String, i: usize, view: &str| {
                let c = &l.cases[i];
                let (vertex, raster, light) = split(&c.case);
                let _ = writeln!(
                    md,
                    "| {g} | {view} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    c.cull,
                    frustum(c),
                    span(&c.case),
                    x(c.case.frame().median, base),
                    x(c.case.frame().median, l.floor(i)),
                    ms(vertex),
                    ms(raster),
                    ms(light)
                );
            };
            line(&mut md, centred, "centred");
            for &i in cull.iter().filter(|&&i| l.cases[i].groom == *g) {
                line(&mut md, i, "half outside");
            }
        }
        md += "\n";
        for g in &grooms {
            let (Some(centred), Some(on), Some(off), Some(cone)) = (
                pick(Part::Distance, g, 1, false),
                l.find(|c| c.part == Part::Cull && c.groom == *g && c.cull && c.fit),
                l.find(|c| c.part == Part::Cull && c.groom == *g && !c.cull),
                l.find(|c| c.part == Part::Cull && c.groom == *g && c.cull && !c.fit),
            ) else {
                continue;
            };
            let (b, a, n, w) = (
                median(Some(centred)),
                median(Some(on)),
                median(Some(off)),
                median(Some(cone)),
            );
            let ((v_on, r_on, l_on), (v_off, r_off, _), (_, _, l_cone), (_, _, light)) = (
                split(&l.cases[on].case),
                split(&l.cases[off].case),
                split(&l.cases[cone].case),
                split(&l.cases[centred].case),
            );
            let met = stats::ratio(a, b) <= 0.6;
            let _ = writeln!(md, "- **{g}**: half outside with culling {}x the centred frame, without {}x; culling alone takes the half-outside frame to {}x its unculled time: the 0.6x target is **{}**. Culling takes the per-vertex stages to {}x their unculled time, the camera's raster and resolve passes only to {}x (the rasterizer clips what lies outside the frame whether or not its strand is culled). The light's maps took {} ms of the centred frame's {} ms; half outside, fitted to what the visible pixels read, {} ms, against {} ms over the scene's whole cone (that frame {}x the centred one).",
                x(a, b), x(n, b), x(a, n), if met { "met" } else { "not met" }, x(v_on, v_off), x(r_on, r_off), ms(light), ms(b), ms(l_on), ms(l_cone), x(w, b));
        }
    }

    // Occlusion.
    let occl: Vec<usize> = (0..l.cases.len())
        .filter(|&i| l.cases[i].part == Part::Occlusion)
        .collect();
    if !occl.is_empty() {
        let _ = writeln!(md, "\n### Occlusion\n\n`lod.occlusion` (with `lod.cull`): after the scalp pass, a farthest-depth pyramid of the scalp's depth (4x4-pixel tiles, then 2x2 up to one texel) and each drawn strand's bounding sphere tested against it over its screen rectangle; a strand wholly behind the scalp skips the camera's per-vertex stages and hair passes (the light's passes still draw it: hidden hair still shadows). Exact: tests/suite/occlusion.rs compares every layer against `lod.cull: false`. `lod.mode=off` and `lod.cull=true` in every row, so only occlusion changes what is drawn; the own view is the groom's own camera, suzanne_long's front view `camera.yaw=0` (its hair is combed back, behind the head). \"x bare strip (x1)\" divides by the groom's x1 bare strip pass, which draws every strand the frustum keeps, occluded or not.\n\n| groom | view | lod.occlusion | frame ms median (min..max) | x bare strip (x1) | strands drawn | hidden behind the scalp | occlusion pass ms | per-vertex stages ms | camera raster and resolve ms | on / off frame |\n|---|---|---|---|---|---|---|---|---|---|---|");
        let pair = |i: usize| {
            let c = &l.cases[i];
            l.find(|o| {
                o.part == Part::Occlusion && o.groom == c.groom && o.front == c.front && o.occlusion != c.occlusion
            })
        };
        for &i in &occl {
            let c = &l.cases[i];
            let vertex = passes_ms(&c.case, "shadow.strands") + passes_ms(&c.case, "shade.strands");
            let light = passes_ms(&c.case, "shadow.") - passes_ms(&c.case, "shadow.strands");
            let all: f64 = c.case.pass_summaries().iter().map(|(_, s)| s.median).sum();
            let occlusion = passes_ms(&c.case, "occlusion");
            let raster = all - vertex - light - occlusion - passes_ms(&c.case, "interpolate");
            let ratio = match (c.occlusion, pair(i)) {
                (true, Some(off)) => x(c.case.frame().median, l.cases[off].case.frame().median),
                _ => "-".into(),
            };
            let (drawn, strands, _, _) = l.drawn(i);
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {drawn} of {strands} | {} | {} | {} | {} | {ratio} |",
                c.groom,
                if c.front { "from the front" } else { "own view" },
                c.occlusion,
                span(&c.case),
                x(c.case.frame().median, l.floor(i)),
                c.case.occluded.map_or("-".into(), |n| n.to_string()),
                if c.occlusion { ms(occlusion) } else { "-".into() },
                ms(vertex),
                ms(raster),
            );
        }
        md += "\n";
        for &i in occl.iter().filter(|&&i| l.cases[i].occlusion) {
            let c = &l.cases[i];
            let Some(off) = pair(i) else { continue };
            let (on_ms, off_ms) = (c.case.frame().median, l.cases[off].case.frame().median);
            let hidden = c.case.occluded.unwrap_or(0);
            let drawn = l.drawn(i).0.max(1);
            let _ = writeln!(md, "- **{}**, {}: {hidden} of {drawn} strands ({:.0} %) hidden behind the scalp; the frame with occlusion culling {}x the frame without ({} against {} ms; {}x and {}x the x1 bare strip pass), the pyramid and the test {} ms.",
                c.groom, if c.front { "from the front" } else { "own view" }, 100.0 * hidden as f64 / drawn as f64,
                x(on_ms, off_ms), ms(on_ms), ms(off_ms), x(on_ms, l.floor(i)), x(off_ms, l.floor(off)), ms(passes_ms(&c.case, "occlusion")));
        }
    }

    // The ancestor's own shot.
    let _ = writeln!(md, "\n### The ancestor's own shot\n");
    let ancestor: Vec<usize> = (0..l.cases.len())
        .filter(|&i| l.cases[i].part == Part::Ancestor)
        .collect();
    match &l.ancestor_absent {
        Some(why) => {
            let _ = writeln!(md, "Not measured in this run: {why} (docs/look/ancestor.ron reads ../shared/ancestor/). The ancestor's README, dated {}, gives for its shot: {}.\n", lod::ANCESTOR_DATE,
                lod::ANCESTOR_SHOTS.iter().map(|s| format!("{}: the ancestor {}, comb {}", s.shot, s.ancestor, s.comb)).collect::<Vec<_>>().join("; "));
        }
        None => {
            let _ = writeln!(md, "docs/look/ancestor.ron: the ancestor's head and hair map (../shared/ancestor/), camera, light, guide and strand counts, vertices, max length, radius, opacity, 2 peel layers and shading, comb's defaults otherwise (`lod` included), at {}x{}; the only changes between the rows are `shadows.map_size` and `shadows.fit` (false: the light's frustum is the cone of the scene's bounding sphere, as before the fit; the fitted frustum of a fixed size larger than the image shows is widened until the hair takes at most 1.5 texels per pixel across it, so it is never denser than that). comb's row is this run; the ancestor's and the README's comb times are quoted from ../shared/ancestor/README.md, \"Measured side by side ({}, one run, 2 cores, llvmpipe / lavapipe)\": the ancestor is the median of its frames 2-4, the README's comb is the frame minus first-use compile over 3 processes. Milliseconds measured on different days and loads do not compare (this run: {load}); the multiples of each run's own bare strip pass do.\n", h.sizes.width, h.sizes.height, lod::ANCESTOR_DATE);
            let _ = writeln!(md, "| shot | light's frustum | comb ms median (min..max), this run | x its bare strip pass | light's passes ms | strands drawn | vertices per strand | the ancestor, README {} | comb, README {} |\n|---|---|---|---|---|---|---|---|---|", lod::ANCESTOR_DATE, lod::ANCESTOR_DATE);
            for &i in &ancestor {
                let c = &l.cases[i];
                let (d, n, vd, v) = l.drawn(i);
                let shot = lod::ANCESTOR_SHOTS
                    .iter()
                    .find(|s| h.sizes.map(s.map_size) == c.map_size);
                let maps = match (c.map_size, c.case.light) {
                    (0, Some((n, _))) => format!("auto: {n}²"),
                    (0, None) => "auto".to_string(),
                    (m, _) => format!("{m}²"),
                };
                let _ = writeln!(
                    md,
                    "| {maps} maps{} | {} | {} | {} | {} | {d} of {n} | {vd} of {v} | {} | {} |",
                    shot.filter(|s| s.map_size != c.map_size)
                        .map_or(String::new(), |s| format!(" (the {} shot, quick size)", s.shot)),
                    frustum(c),
                    span(&c.case),
                    x(c.case.frame().median, l.floor(i)),
                    ms(passes_ms(&c.case, "shadow.")),
                    shot.map_or("-", |s| s.ancestor),
                    shot.map_or("-", |s| s.comb),
                );
            }
            if let Some((path, quoted)) = &l.ancestor_readme {
                if !quoted {
                    let _ = writeln!(
                        md,
                        "\n{} no longer gives these quoted times: read it again.",
                        path.display()
                    );
                }
            }
            md += "\n";
            for &i in &ancestor {
                let c = &l.cases[i];
                let light = passes_ms(&c.case, "shadow.");
                let before = l.find(|o| o.part == Part::Ancestor && o.map_size == c.map_size && !o.fit);
                let vs = match before.filter(|_| c.fit && c.map_size > 0) {
                    Some(b) => format!(
                        "; against the whole cone's frame of the same size, {}x",
                        x(c.case.frame().median, l.cases[b].case.frame().median)
                    ),
                    None => String::new(),
                };
                let _ = writeln!(
                    md,
                    "- {} maps, {}: {}x its bare strip pass (target 3.6x for 4096² maps); the light's passes (`shadow.*`) are {} ms of comb's {} ms frame ({}){vs}.",
                    match (c.map_size, c.case.light) {
                        (0, Some((n, _))) => format!("auto ({n}²)"),
                        (m, _) => format!("{m}²"),
                    },
                    frustum(c),
                    x(c.case.frame().median, l.floor(i)),
                    ms(light),
                    ms(c.case.frame().median),
                    x(light, c.case.frame().median)
                );
            }
        }
    }
    let _ = writeln!(md, "\n<!-- {}:end -->\n", LOD_SECTION);
    md
}

/// The light's frustum of a lod case, as its tables word it: fitted (its window's width over the scene's cone) or the
/// scene's whole cone (`shadows.fit = false`).
fn frustum(c: &lod::LodCase) -> String {
    match (c.fit, c.case.light) {
        (false, _) => "whole cone".into(),
        (true, Some((_, share))) => format!("fitted, {share:.2} of the cone"),
        (true, None) => "fitted".into(),
    }
}

/// `doc` with its level-of-detail section replaced by `section`, or inserted before "## Every pass" (else before the
/// ground-truth section, else at the end) when it has none.
pub fn with_lod_section(doc: &str, section: &str) -> String {
    use crate::export::sections;
    if sections::find(doc, LOD_SECTION).is_some() || section.trim().is_empty() {
        return sections::splice(doc, LOD_SECTION, section);
    }
    let at = doc
        .find("\n## Every pass")
        .or_else(|| doc.find(&format!("\n<!-- {}:begin", sections::GROUND_TRUTH)));
    match at {
        Some(at) => format!("{}\n\n{}\n{}", doc[..at].trim_end(), section.trim(), &doc[at..]),
        None => sections::splice(doc, LOD_SECTION, section),
    }
}

/// lod.csv: one row per lod case, with its comparison against lod off on the auto rows.
pub fn lod_csv(r: &Report) -> String {
    let mut out = String::from("part,groom,configuration,width,height,camera_distance,multiple,lod_mode,cull,half_outside,occlusion,front,occluded,map_size,frame_median_ms,frame_min_ms,frame_max_ms,x_bare_strip_x1,strands,strands_drawn,vertices,vertices_drawn,vertex_step,auto_over_off_frame,luminance_ratio,alpha_ratio,rmse,psnr_db,overrides\n");
    let l = &r.lod;
    for (i, c) in l.cases.iter().enumerate() {
        let f = c.case.frame();
        let (d, n, vd, v) = l.drawn(i);
        let step = c.case.lod.as_ref().map_or(0, |p| p.decision().vertex_step);
        let part = format!("{:?}", c.part).to_lowercase();
        let cmp = l.comparison(i).map_or(",,,,".to_string(), |p| {
            format!(
                "{:.4},{:.6},{:.6},{:.6e},{}",
                f.median / l.cases[p.off].case.frame().median,
                p.luminance_ratio,
                p.alpha_ratio,
                p.rmse,
                if p.psnr_db.is_infinite() {
                    "inf".into()
                } else {
                    format!("{:.3}", p.psnr_db)
                }
            )
        });
        let _ = writeln!(
            out,
            "{part},{},\"{}\",{},{},{},{},{},{},{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{n},{d},{v},{vd},{step},{cmp},\"{}\"",
            c.groom,
            c.case.label,
            c.case.width,
            c.case.height,
            c.case.scene.loaded.groom.camera.distance,
            c.multiple,
            if c.auto { "auto" } else { "off" },
            c.cull,
            c.half_outside,
            c.occlusion,
            c.front,
            c.case.occluded.map_or(String::new(), |n| n.to_string()),
            c.case.light.map_or(c.map_size, |(n, _)| n),
            f.median,
            f.min,
            f.max,
            f.median / l.floor(i),
            Set::args(&c.case.overrides).join(" ")
        );
    }
    out
}

/// timings.csv: one row per case and pass (and `frame`, `floor`).
pub fn timings_csv(r: &Report) -> String {
    let mut out =
        String::from("suite,group,configuration,width,height,strands,pass,median_ms,min_ms,max_ms,runs,overrides\n");
    let suites = [
        ("seed", r.seed.iter().map(|(c, _)| c).collect::<Vec<_>>()),
        ("ladder", r.ladder.iter().collect()),
        ("strands", r.strands.iter().collect()),
        ("resolution", r.resolutions.iter().collect()),
        ("deep", r.deep.iter().collect()),
        ("lod", r.lod.cases.iter().map(|c| &c.case).collect()),
    ];
    for (suite, cases) in suites {
        for c in cases {
            let o = Set::args(&c.overrides).join(" ");
            let floor = stats::summarize(&c.floors);
            let rows = std::iter::once(("frame".to_string(), Some(c.frame())))
                .chain(std::iter::once(("floor".to_string(), floor)))
                .chain(c.pass_summaries().into_iter().map(|(n, s)| (n, Some(s))));
            for (pass, s) in rows {
                let Some(s) = s else { continue };
                let _ = writeln!(
                    out,
                    "{suite},{},\"{}\",{},{},{},{pass},{:.4},{:.4},{:.4},{},\"{o}\"",
                    c.group,
                    c.label,
                    c.width,
                    c.height,
                    c.strands(),
                    s.median,
                    s.min,
                    s.max,
                    s.runs
                );
            }
        }
    }
    out
}

/// errors.csv: one row per ladder case and layer.
pub fn errors_csv(r: &Report) -> String {
    let mut out = String::from("knob,configuration,frame_median_ms,layer,rmse,psnr_db,max_abs,pareto\n");
    let front = stats::pareto_front(&ladder_points(r));
    for (i, c) in r.ladder.iter().enumerate() {
        for e in &c.errors {
            let _ = writeln!(
                out,
                "{},\"{}\",{:.4},{},{:.6e},{},{:.6e},{}",
                c.group,
                c.label,
                c.frame().median,
                e.layer,
                e.rmse,
                if e.psnr_db.is_infinite() {
                    "inf".into()
                } else {
                    format!("{:.3}", e.psnr_db)
                },
                e.max_abs,
                front.contains(&i)
            );
        }
    }
    out
}

/// Every chart of a run.
pub fn charts(r: &Report) -> Vec<(&'static str, Chart)> {
    let pts = ladder_points(r);
    let front = stats::pareto_front(&pts);
    // The reference has error 0: show it on the log axis a little below the smallest error.
    let floor = pts
        .iter()
        .map(|p| p.1)
        .filter(|e| *e > 0.0 && e.is_finite())
        .fold(f64::MAX, f64::min)
        .min(1.0)
        / 3.0;
    let shown = |e: f64| if e > 0.0 { e } else { floor };
    let ladder = Chart {
        title: format!(
            "Time against error, {}x{} ({})",
            r.header.sizes.ladder_size.0, r.header.sizes.ladder_size.1, r.header.adapter
        ),
        x_label: "frame time, ms (median)".into(),
        y_label: "beauty RMSE against the reference".into(),
        log_x: true,
        log_y: true,
        points: r
            .ladder
            .iter()
            .zip(&pts)
            .enumerate()
            .map(|(i, (c, p))| Point {
                x: p.0,
                y: shown(p.1),
                label: if p.1 == 0.0 {
                    format!("{} (error 0)", c.label)
                } else {
                    c.label.clone()
                },
                highlight: front.contains(&i),
            })
            .collect(),
        lines: vec![Line {
            name: "Pareto front".into(),
            points: front.iter().map(|&i| (pts[i].0, shown(pts[i].1))).collect(),
            thin: false,
        }],
    };
    let relative = |group: &str, x: &dyn Fn(&super::suites::ThesisRow) -> f64| -> Vec<Line> {
        let rows: Vec<_> = r
            .seed
            .iter()
            .filter(|(c, _)| {
                c.group == group
                    || (group == "strands"
                        && c.group == "guides"
                        && c.label
                            .starts_with(&format!("{} guides x 64", (400 / r.header.sizes.guide_divisor).max(1))))
            })
            .collect();
        let (c0, t0) = rows
            .first()
            .map(|(c, row)| (c.frame().median, row.ms))
            .unwrap_or((1.0, 1.0));
        vec![
            Line {
                name: format!("thesis ({})", "GTX 1650, 1920x1080"),
                points: rows.iter().map(|(_, row)| (x(row), row.ms / t0)).collect(),
                thin: false,
            },
            Line {
                name: format!("comb ({})", r.header.adapter),
                points: rows.iter().map(|(c, row)| (x(row), c.frame().median / c0)).collect(),
                thin: false,
            },
        ]
    };
    let seed_guides = Chart {
        title: "25,600 strands from more guides: frame time / time at 400 guides".into(),
        x_label: "guides (thesis count; 25,600 strands in all)".into(),
        y_label: "frame time relative to 400 guides x 64".into(),
        log_x: true,
        log_y: true,
        points: vec![],
        lines: relative("guides", &|row| row.guides as f64),
    };
    let seed_strands = Chart {
        title: "More strands at 64 per guide: frame time / time at 25,600 strands".into(),
        x_label: "strands (thesis count)".into(),
        y_label: "frame time relative to 25,600 strands".into(),
        log_x: false,
        log_y: false,
        points: vec![],
        lines: relative("strands", &|row| (row.guides * row.per_guide) as f64),
    };
    let (fs, fp) = fits(r);
    let sweep = |cases: &[Case], x: &dyn Fn(&Case) -> f64, fit: Option<Fit>, name: &str| -> Vec<Line> {
        let mut lines = vec![Line {
            name: format!("measured ({})", r.header.adapter),
            points: cases.iter().map(|c| (x(c), c.frame().median)).collect(),
            thin: false,
        }];
        if let Some(f) = fit {
            let xs: Vec<f64> = cases.iter().map(x).collect();
            let (lo, hi) = (
                xs.iter().cloned().fold(f64::MAX, f64::min),
                xs.iter().cloned().fold(f64::MIN, f64::max),
            );
            lines.push(Line {
                name: format!("least squares: {name} (R² {:.3})", f.r2),
                points: (0..=20)
                    .map(|k| lo + (hi - lo) * k as f64 / 20.0)
                    .map(|v| (v, f.intercept + f.slope * v))
                    .collect(),
                thin: true,
            });
        }
        lines
    };
    let scaling_strands = Chart {
        title: format!(
            "Frame time against strands, {}x{}",
            r.header.sizes.width, r.header.sizes.height
        ),
        x_label: "strands".into(),
        y_label: "frame ms (median)".into(),
        log_x: false,
        log_y: false,
        points: r
            .strands
            .iter()
            .map(|c| Point {
                x: c.strands() as f64,
                y: c.frame().median,
                label: c.label.clone(),
                highlight: false,
            })
            .collect(),
        lines: sweep(
            &r.strands,
            &|c| c.strands() as f64,
            fs,
            &fs.map(|f| format!("{:.3} ms per 1,000 strands", f.slope * 1e3))
                .unwrap_or_default(),
        ),
    };
    let scaling_resolution = Chart {
        title: "Frame time against resolution".into(),
        x_label: "pixels".into(),
        y_label: "frame ms (median)".into(),
        log_x: false,
        log_y: false,
        points: r
            .resolutions
            .iter()
            .map(|c| Point {
                x: (c.width * c.height) as f64,
                y: c.frame().median,
                label: c.label.clone(),
                highlight: false,
            })
            .collect(),
        lines: sweep(
            &r.resolutions,
            &|c| (c.width * c.height) as f64,
            fp,
            &fp.map(|f| format!("{:.1} ms per megapixel", f.slope * 1e6))
                .unwrap_or_default(),
        ),
    };
    vec![
        ("ladder_pareto.png", ladder),
        ("seed_guides.png", seed_guides),
        ("seed_strands.png", seed_strands),
        ("scaling_strands.png", scaling_strands),
        ("scaling_resolution.png", scaling_resolution),
    ]
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), BenchError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| BenchError::Write {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    atomic::write_atomic(path, bytes).map_err(|source| BenchError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Write the tables and plots into `dir`; returns the files written.
pub fn write_all(r: &Report, dir: &Path) -> Result<Vec<PathBuf>, BenchError> {
    let mut written = Vec::new();
    let md = format!(
        "# comb bench\n\nGenerated by `comb bench{}`.\n\n{}",
        if r.header.quick { " --quick" } else { "" },
        markdown(r, "")
    );
    for (name, bytes) in [
        ("timings.csv", timings_csv(r).into_bytes()),
        ("errors.csv", errors_csv(r).into_bytes()),
        ("lod.csv", lod_csv(r).into_bytes()),
        ("bench.md", md.into_bytes()),
    ] {
        write(&dir.join(name), &bytes)?;
        written.push(dir.join(name));
    }
    for (name, chart) in charts(r) {
        let bytes = plot::png(&chart).map_err(|e| BenchError::Plot(name.into(), e))?;
        write(&dir.join(name), &bytes)?;
        written.push(dir.join(name));
    }
    Ok(written)
}

/// docs/TRADEOFFS.md: the guide (presets with their measured time and error) and the full tables, linking the plots in `plots_dir` (relative to the document).
pub fn tradeoffs(r: &Report, plots: &str) -> String {
    let h = &r.header;
    let mut md = String::from("# Speed and accuracy: what each knob costs and buys\n\n");
    let load = match h.load {
        Some((start, end)) => {
            format!("1-minute load average {start:.2} at the start and {end:.2} at the end of the run")
        }
        None => "load average not reported by this system".into(),
    };
    let _ = writeln!(md, "Generated by `comb bench --out docs/bench --tradeoffs docs/TRADEOFFS.md` (a full run: about 15-25 minutes on lavapipe with 2 cores) on {} ({} CPU threads visible, {load}; other work on the machine inflates absolute times, ratios measured in one run are what to read). Do not edit by hand: rerun the command.\n", h.adapter, h.cpus);
    let ref_ms = r.ladder.first().map(|c| c.frame().median).unwrap_or(f64::NAN);
    let pts = ladder_points(r);
    let front = stats::pareto_front(&pts);
    let _ = writeln!(md, "## Which preset\n\n`preset: preview | lookdev | final` in a groom (or `--set preset=...`) sets the fields below; any of them the file writes itself wins, and later `--set`s win over a `--set preset`. Measured in this run at {}x{} against the reference configuration:\n", h.sizes.ladder_size.0, h.sizes.ladder_size.1);
    let _ = writeln!(md, "| preset | sets | frame ms median (min..max) | x reference time | beauty RMSE | beauty PSNR dB | shadow RMSE | on the Pareto front |\n|---|---|---|---|---|---|---|---|");
    for p in Preset::ALL {
        let Some((i, c)) = r
            .ladder
            .iter()
            .enumerate()
            .find(|(_, c)| c.label == format!("preset {}", p.name()))
        else {
            continue;
        };
        let sets: Vec<String> = p.settings().iter().map(|(k, v)| format!("`{k}={v}`")).collect();
        let e = c.error("beauty");
        let _ = writeln!(
            md,
            "| **{}** | {} | {} | {:.2} | {} | {} | {} | {} |",
            p.name(),
            sets.join(" "),
            span(c),
            c.frame().median / ref_ms,
            e.map(|e| sci(e.rmse)).unwrap_or_default(),
            e.map(|e| db(e.psnr_db)).unwrap_or_default(),
            c.error("shadow").map(|e| sci(e.rmse)).unwrap_or_default(),
            if front.contains(&i) { "yes" } else { "no" }
        );
    }
    let _ = writeln!(md, "\n- **preview**: for blocking out a groom: unsorted blending (one pass, wrong order where strands cross), one deep-opacity layer, shading once per vertex, 8 vertices per strand: the cheap end of each knob's ladder below.\n- **lookdev**: for judging colour, highlights and shadowing interactively: weighted blended transparency (one pass, approximates every layer instead of dropping those past the k-th), four deep-opacity layers, 16 vertices.\n- **final**: for delivered frames: exact transparency (every fragment sorted), the 64-layer shadows (`many_layers`), shading per fragment, 32 vertices: the ladder's reference configuration (the shadow map size stays the groom's).\n\nNo preset sets the shadow map size, the shading model or the strand counts: those are the groom's. The per-knob rows below show where each preset's choices sit on their own knob's ladder: a setting off the Pareto front is slower and no more accurate than one on it.\n");
    let _ = writeln!(md, "{}", markdown(r, plots));
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lod_section_goes_before_the_pass_table_and_is_replaced_in_place() {
        let section =
            |body: &str| format!("<!-- lod:begin (by the bench) -->\n## Level of detail\n{body}\n<!-- lod:end -->\n");
        let doc = "# Guide\n\n## Deep\n\nd\n\n## Every pass\n\np\n\n<!-- ground-truth:begin (x) -->\ng\n<!-- ground-truth:end -->\n";
        let once = with_lod_section(doc, &section("A"));
        let (l, e, g) = (
            once.find("## Level of detail").unwrap(),
            once.find("## Every pass").unwrap(),
            once.find("<!-- ground-truth:begin").unwrap(),
        );
        assert!(once.find("## Deep").unwrap() < l && l < e && e < g, "{once}");
        let twice = with_lod_section(&once, &section("B"));
        assert!(twice.contains("\nB\n") && !twice.contains("\nA\n"), "{twice}");
        assert_eq!(twice.matches("lod:begin").count(), 1);
        assert_eq!(twice.replace("\nB\n", "\nA\n"), once, "only the section changes");
        // Without a pass table it goes before the ground truth; without either, at the end.
        let no_passes = with_lod_section(
            "# G\n\n<!-- ground-truth:begin (x) -->\ng\n<!-- ground-truth:end -->\n",
            &section("A"),
        );
        assert!(no_passes.find("lod:begin").unwrap() < no_passes.find("ground-truth:begin").unwrap());
        assert!(with_lod_section("# G\n", &section("A"))
            .trim_end()
            .ends_with("<!-- lod:end -->"));
    }
}
