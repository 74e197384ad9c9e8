//! USD export read back by Pixar's usd-core (tools/check_usd.py in the tools/ venv): validators, counts and points.

use super::{comb, stderr};
use std::path::PathBuf;

fn python() -> PathBuf {
    let p = super::repo().join(".venv/bin/python");
    assert!(
        p.exists(),
        "{} is missing: run tools/setup.sh (README's test command does)",
        p.display()
    );
    p
}

fn check(usda: &std::path::Path, curves: usize, points_json: &std::path::Path) -> serde_json::Value {
    let o = std::process::Command::new(python())
        .arg(super::repo().join("tools/check_usd.py"))
        .arg(usda)
        .args(["--expect-curves", &curves.to_string(), "--expect-points-json"])
        .arg(points_json)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "usd-core rejected {}: {}{}",
        usda.display(),
        String::from_utf8_lossy(&o.stdout),
        stderr(&o)
    );
    serde_json::from_slice(o.stdout.split(|b| *b == b'\n').find(|l| l.starts_with(b"{")).unwrap()).unwrap()
}

#[test]
fn guides_and_strands_read_back_through_usd_core() {
    let dir = tempfile::tempdir().unwrap();
    let overrides = [
        "--set",
        "guides.count=50",
        "--set",
        "strands.per_guide=4",
        "--set",
        "strands.vertices=6",
    ];
    let scene = comb::groom::bake(
        comb::groom::load::load_default(
            &overrides
                .iter()
                .skip(1)
                .step_by(2)
                .map(|s| s.to_string())
                .collect::<Vec<_>>(),
        )
        .unwrap(),
    )
    .unwrap();
    for (flag, name, curves, points) in [
        (
            None,
            "guides.usda",
            50,
            comb::export::curves::guide_curves(&scene).points,
        ),
        (
            Some("--strands"),
            "strands.usda",
            200,
            comb::export::curves::strand_curves(&scene).points,
        ),
    ] {
        let out = dir.path().join(name);
        let mut args = vec!["export-usd", "-o", out.to_str().unwrap()];
        args.extend(overrides);
        args.extend(flag);
        let o = comb(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let json = dir.path().join(format!("{name}.json"));
        let pts: Vec<[f32; 3]> = points.iter().map(|p| p.to_array()).collect();
        std::fs::write(&json, serde_json::to_string(&pts).unwrap()).unwrap();
        let report = check(&out, curves, &json);
        assert_eq!(report["ok"], true);
        assert_eq!(report["validation_errors"], 0);
        assert_eq!(report["points"].as_u64().unwrap() as usize, points.len());
    }
}

#[test]
fn blend_mode_strands_export_their_guides_and_weights_and_validate() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("blend.usda");
    let sets = [
        "--set",
        "guides.count=20",
        "--set",
        "strands.per_guide=3",
        "--set",
        "strands.vertices=5",
        "--set",
        "strands.mode=blend",
    ];
    let mut args = vec!["export-usd", "-o", out.to_str().unwrap(), "--strands"];
    args.extend(sets);
    let o = comb(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    for name in ["primvars:groom_closest_guides", "primvars:groom_guide_weights"] {
        assert!(text.contains(name), "{name} is missing");
    }
    // usd-core reads it with zero validation errors; three weights per curve.
    let o = std::process::Command::new(python())
        .arg("-c")
        .arg("import sys; from pxr import Usd, UsdGeom; s = Usd.Stage.Open(sys.argv[1]); p = UsdGeom.PrimvarsAPI(s.GetPrimAtPath('/Groom/strands')).GetPrimvar('groom_guide_weights'); v = p.Get(); assert p.GetElementSize() == 3 and len(v) == 3 * 60, (p.GetElementSize(), len(v)); assert all(abs(sum(v[i:i+3]) - 1) < 1e-5 for i in range(0, len(v), 3)); print('ok')")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "usd-core: {}{}",
        String::from_utf8_lossy(&o.stdout),
        stderr(&o)
    );
    let o = std::process::Command::new(python())
        .arg(super::repo().join("tools/check_usd.py"))
        .arg(&out)
        .arg("--expect-curves")
        .arg("60")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "usd-core validation: {}{}",
        String::from_utf8_lossy(&o.stdout),
        stderr(&o)
    );
}
