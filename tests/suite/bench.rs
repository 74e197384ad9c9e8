//! `comb bench --quick` through the binary into a temp dir (every file written, every number finite; no timing asserted), and the groom `preset` field (applied, file values and later overrides win).

use super::{comb, groom_text, stderr, write};
use comb::bench::report::{PLOTS, TABLES};
use comb::groom::{load, schema::Preset};

/// Split one CSV line, honouring double quotes.
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(ch),
        }
    }
    out.push(cur);
    out
}

fn column(header: &str, name: &str) -> usize {
    fields(header)
        .iter()
        .position(|f| f == name)
        .unwrap_or_else(|| panic!("no column {name} in {header}"))
}

#[test]
fn quick_bench_writes_every_file_with_finite_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let doc = dir.path().join("TRADEOFFS.md");
    let o = comb(&[
        "bench",
        "--quick",
        "--out",
        out.to_str().unwrap(),
        "--tradeoffs",
        doc.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "comb bench --quick failed: {}", stderr(&o));

    for name in TABLES.iter().chain(&PLOTS) {
        let p = out.join(name);
        let len = std::fs::metadata(&p)
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
            .len();
        assert!(len > 100, "{name} is {len} bytes");
    }
    for name in PLOTS {
        let img = image::open(out.join(name))
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .to_rgb8();
        let dark = img.pixels().filter(|p| p.0.iter().all(|&c| c < 100)).count();
        assert!(dark > 500, "{name} has axes, text and points ({dark} dark pixels)");
    }

    let timings = std::fs::read_to_string(out.join("timings.csv")).unwrap();
    let mut lines = timings.lines();
    let header = lines.next().unwrap();
    let (median, min, max, suite, pass) = (
        column(header, "median_ms"),
        column(header, "min_ms"),
        column(header, "max_ms"),
        column(header, "suite"),
        column(header, "pass"),
    );
    let mut frames = std::collections::HashMap::<String, usize>::new();
    for line in lines {
        let f = fields(line);
        let nums: Vec<f64> = [median, min, max]
            .iter()
            .map(|&i| f[i].parse::<f64>().unwrap_or(f64::NAN))
            .collect();
        assert!(nums.iter().all(|v| v.is_finite() && *v >= 0.0), "{line}");
        assert!(nums[1] <= nums[0] && nums[0] <= nums[2], "min <= median <= max: {line}");
        if f[pass] == "frame" {
            *frames.entry(f[suite].clone()).or_default() += 1;
        }
    }
    let ladder_cases = comb::bench::suites::ladder_cases(&comb::bench::suites::Sizes::quick(), 0.001).len();
    assert_eq!(
        frames.get("seed"),
        Some(&comb::bench::suites::THESIS.len()),
        "{frames:?}"
    );
    assert_eq!(frames.get("ladder"), Some(&ladder_cases), "{frames:?}");
    assert_eq!(
        frames.get("strands"),
        Some(&comb::bench::suites::Sizes::quick().scaling_guides.len())
    );
    assert_eq!(
        frames.get("resolution"),
        Some(&comb::bench::suites::Sizes::quick().resolutions.len())
    );

    let errors = std::fs::read_to_string(out.join("errors.csv")).unwrap();
    let mut lines = errors.lines();
    let header = lines.next().unwrap();
    let (rmse, psnr, layer, config, pareto) = (
        column(header, "rmse"),
        column(header, "psnr_db"),
        column(header, "layer"),
        column(header, "configuration"),
        column(header, "pareto"),
    );
    let mut configs = std::collections::HashSet::new();
    let mut on_front = 0;
    for line in lines {
        let f = fields(line);
        let e: f64 = f[rmse].parse().unwrap();
        assert!(e.is_finite() && e >= 0.0, "{line}");
        assert!(
            f[psnr] == "inf" && e == 0.0 || f[psnr].parse::<f64>().map(|v| v.is_finite()).unwrap_or(false),
            "{line}"
        );
        if f[config] == "reference" {
            assert_eq!(e, 0.0, "the reference scores 0 against itself: {line}");
        }
        if f[layer] == "beauty" {
            configs.insert(f[config].clone());
            on_front += (f[pareto] == "true") as usize;
        }
    }
    assert_eq!(configs.len(), ladder_cases, "every ladder point has a beauty error");
    assert!(on_front >= 1, "the Pareto front has at least the fastest point");

    let md = std::fs::read_to_string(out.join("bench.md")).unwrap();
    assert!(
        md.contains("Adapter: **") && md.contains("commit `") && md.contains("Guide-count ratio"),
        "{md}"
    );
    for row in comb::bench::suites::THESIS {
        assert!(
            md.contains(&format!(
                "| {} |",
                if row.1.ms >= 100.0 {
                    format!("{:.0}", row.1.ms)
                } else {
                    format!("{:.1}", row.1.ms)
                }
            )),
            "thesis number {} in the table",
            row.1.ms
        );
    }
    assert!(
        !md.contains("NaN") && !md.contains("| inf | inf"),
        "no non-finite numbers in the tables"
    );
    let doc = std::fs::read_to_string(&doc).unwrap();
    for p in Preset::ALL {
        assert!(
            doc.contains(&format!("| **{}** |", p.name())),
            "preset {} measured in the guide",
            p.name()
        );
    }
    for name in PLOTS {
        assert!(
            doc.contains(&format!("(bench/{name})")),
            "the guide links {name} relative to itself"
        );
    }
}

#[test]
fn bench_rejects_bad_input_with_exit_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let o = comb(&[
        "bench",
        "--quick",
        "--set",
        "strands.radius=9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("strands.radius"), "{}", stderr(&o));
    assert!(!out.exists());
}

#[test]
fn a_preset_sets_its_fields_and_written_values_win() {
    for p in Preset::ALL {
        let g = load::load_text(
            &groom_text(&format!("    preset: {},", p.name())),
            load::Origin::Embedded,
            &[],
        )
        .unwrap()
        .groom;
        let via_set = load::load_default(&[format!("preset={}", p.name())]).unwrap().groom;
        for (path, value) in p.settings() {
            let want = load::load_default(&[format!("{path}={value}")]).unwrap().groom;
            let spec = comb::groom::schema::field(path).unwrap();
            let same = |a: &comb::groom::Groom, b: &comb::groom::Groom| match spec.get {
                Some(get) => get(a) == get(b),
                None => {
                    serde_json::to_value(a)
                        .unwrap()
                        .pointer(&format!("/{}", path.replace('.', "/")))
                        == serde_json::to_value(b)
                            .unwrap()
                            .pointer(&format!("/{}", path.replace('.', "/")))
                }
            };
            assert!(same(&g, &want), "preset {} in a file sets {path}={value}", p.name());
            assert!(same(&via_set, &want), "--set preset={} sets {path}={value}", p.name());
        }
    }
    // A value the file writes wins over its preset; a later --set wins over a --set preset.
    let text = groom_text("    preset: preview,\n    transparency: (method: exact),\n    strands: (vertices: 33),");
    let g = load::load_text(&text, load::Origin::Embedded, &[]).unwrap().groom;
    assert_eq!(g.transparency.method, comb::groom::schema::TransparencyMethod::Exact);
    assert_eq!(g.strands.vertices, 33);
    assert_eq!(g.shadows.layers, 1, "the fields it does not write come from the preset");
    let g = load::load_default(&["preset=final".into(), "strands.vertices=5".into()])
        .unwrap()
        .groom;
    assert_eq!(
        (g.strands.vertices, g.transparency.method),
        (5, comb::groom::schema::TransparencyMethod::Exact)
    );
    assert_eq!(g.preset, Some(Preset::Final));
    // No preset: nothing changes.
    assert_eq!(load::load_default(&[]).unwrap().groom.preset, None);
}

#[test]
fn an_unknown_preset_is_rejected_with_exit_2_and_a_suggestion() {
    let dir = tempfile::tempdir().unwrap();
    let bad = write(dir.path(), "bad.ron", &groom_text("    preset: fnal,"));
    let o = comb(&["check", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("did you mean `final`"), "{}", stderr(&o));
    let o = comb(&["check", "--set", "preset=lookdv"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("lookdev"), "{}", stderr(&o));
}

#[test]
fn a_partial_run_still_writes_every_file() {
    let dir = tempfile::tempdir().unwrap();
    let o = comb(&[
        "bench",
        "--quick",
        "--only",
        "scaling",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in TABLES.iter().chain(&PLOTS) {
        assert!(dir.path().join(name).exists(), "{name}");
    }
    let errors = std::fs::read_to_string(dir.path().join("errors.csv")).unwrap();
    assert_eq!(errors.lines().count(), 1, "no ladder, no error rows: {errors}");
}

#[test]
fn quick_lod_suite_writes_finite_rows_and_only_its_section() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let doc = dir.path().join("TRADEOFFS.md");
    let before = "# Guide\n\nkept text\n\n## Every pass\n\n| kept | table |\n\n<!-- ground-truth:begin (kept) -->\nkept ground truth\n<!-- ground-truth:end -->\n";
    std::fs::write(&doc, before).unwrap();
    let o = comb(&[
        "bench",
        "--quick",
        "--only",
        "lod",
        "--out",
        out.to_str().unwrap(),
        "--tradeoffs",
        doc.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "comb bench --quick --only lod failed: {}",
        stderr(&o)
    );

    let csv = std::fs::read_to_string(out.join("lod.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let rows: Vec<Vec<String>> = lines.map(fields).collect();
    let ancestor = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/ancestor/head.glb");
    // Per groom: auto and off at each distance and exact at x8, three half-outside views (culled, unculled, culled with
    // the light's whole cone) and the own view with occlusion on and off; suzanne_long's front view with occlusion on
    // and off; the ancestor's two shots fitted or not, and auto maps.
    let per_groom = comb::bench::lod::DISTANCES.len() * 2 + 2 + 3 + 2;
    let expected = 2 * per_groom + 2 + if ancestor.is_file() { 5 } else { 0 };
    assert_eq!(rows.len(), expected, "{csv}");
    let numeric = [
        "camera_distance",
        "frame_median_ms",
        "frame_min_ms",
        "frame_max_ms",
        "x_bare_strip_x1",
        "strands",
        "strands_drawn",
        "vertices",
        "vertices_drawn",
        "vertex_step",
    ];
    let compared = ["auto_over_off_frame", "luminance_ratio", "alpha_ratio", "rmse"];
    let (part, mode) = (column(header, "part"), column(header, "lod_mode"));
    let mut comparisons = 0;
    for f in &rows {
        assert_eq!(f.len(), fields(header).len(), "{f:?}");
        for name in numeric {
            let v: f64 = f[column(header, name)].parse().unwrap_or(f64::NAN);
            assert!(v.is_finite() && v >= 0.0, "{name} = {v} in {f:?}");
        }
        let drawn: u32 = f[column(header, "strands_drawn")].parse().unwrap();
        let strands: u32 = f[column(header, "strands")].parse().unwrap();
        assert!((1..=strands).contains(&drawn), "{f:?}");
        let is_pair = matches!(f[part].as_str(), "distance" | "exact");
        if is_pair && f[mode] == "auto" {
            comparisons += 1;
            for name in compared {
                let v: f64 = f[column(header, name)].parse().unwrap_or(f64::NAN);
                assert!(v.is_finite() && v >= 0.0, "{name} = {v} in {f:?}");
            }
            let psnr = &f[column(header, "psnr_db")];
            assert!(psnr == "inf" || psnr.parse::<f64>().is_ok_and(f64::is_finite), "{f:?}");
        } else {
            assert!(f[column(header, "luminance_ratio")].is_empty(), "{f:?}");
        }
    }
    assert_eq!(comparisons, 2 * (comb::bench::lod::DISTANCES.len() + 1));
    assert_eq!(rows.iter().filter(|f| f[part] == "cull").count(), 6);
    // Occlusion: own views (both grooms) and suzanne_long's front, on and off; the on rows count the hidden strands.
    let occlusion: Vec<&Vec<String>> = rows.iter().filter(|f| f[part] == "occlusion").collect();
    assert_eq!(occlusion.len(), 6);
    for f in &occlusion {
        let hidden = &f[column(header, "occluded")];
        match f[column(header, "occlusion")].as_str() {
            "true" => assert!(hidden.parse::<u64>().is_ok(), "{f:?}"),
            _ => assert!(hidden.is_empty(), "{f:?}"),
        }
    }

    let timings = std::fs::read_to_string(out.join("timings.csv")).unwrap();
    let lod_frames = timings
        .lines()
        .filter(|l| l.starts_with("lod,") && l.contains(",frame,"))
        .count();
    assert_eq!(lod_frames, expected, "every lod case has a frame row in timings.csv");
    let md = std::fs::read_to_string(out.join("bench.md")).unwrap();
    assert!(md.contains("## Level of detail and culling"), "{md}");
    let guide = std::fs::read_to_string(&doc).unwrap();
    assert!(
        guide.starts_with("# Guide\n\nkept text\n")
            && guide.contains("| kept | table |")
            && guide.contains("kept ground truth"),
        "a lod-only run keeps the rest of the guide: {guide}"
    );
    let section = guide
        .find("## Level of detail and culling")
        .expect("the section is written");
    assert!(
        section < guide.find("## Every pass").unwrap(),
        "inserted before the pass table"
    );
    assert!(
        guide.contains("### Culling") && guide.contains("### The ancestor's own shot"),
        "{guide}"
    );
    assert!(
        guide.contains(comb::bench::lod::ANCESTOR_DATE) && !guide.contains("NaN"),
        "{guide}"
    );
}
