//! Frame ranges and the farm: range and pattern parsing, keyframe interpolation, located animation errors, resumable ranges, frames identical however they are split, a killed range, the Slurm script, and a real local Slurm cluster (tools/slurm_test.sh).

use super::{comb, groom_text, repo, stderr, write};
use comb::farm::frames::{Frames, Pattern};
use comb::farm::movie::sheet_picks;
use comb::farm::sequence::{frame_state, State};
use comb::groom::animation::{at_frame, sample, smoothstep, Interp, Key, KeyValue};
use comb::groom::load::{self, Origin};
use comb::groom::schema::Groom;
use std::path::{Path, PathBuf};

/// A small animated groom (100 guides x 4 strands at 160x90): a turntable, an orbiting light, a keyed intensity.
fn turntable(dir: &Path) -> PathBuf {
    let body = "    guides: (count: 100),\n    strands: (per_guide: 4),\n    outputs: (width: 160, height: 90),\n    animation: (turntable_degrees: 360, light_orbit_degrees: 90, period_frames: 8,\n        keys: [(path: \"light.intensity\", frame: 1, value: 1.0, interp: smooth), (path: \"light.intensity\", frame: 8, value: 3.0)]),";
    write(dir, "turntable.ron", &groom_text(body))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn frame_file(dir: &Path, prefix: &str, f: u32, ext: &str) -> PathBuf {
    dir.join(format!("{prefix}.{f:04}.{ext}"))
}

#[test]
fn frame_ranges_parse_and_bad_ranges_say_why() {
    assert_eq!(
        Frames::parse("1-120x5").unwrap().0,
        (1..=120).step_by(5).collect::<Vec<u32>>()
    );
    assert_eq!(Frames::parse("1-120").unwrap().0.len(), 120);
    assert_eq!(Frames::parse("7").unwrap().0, vec![7]);
    assert_eq!(
        Frames::parse("8,1-3, 2 ,10-14x2").unwrap().0,
        vec![8, 1, 2, 3, 10, 12, 14],
        "order kept, each frame once"
    );
    assert_eq!(Frames::to_arg(&[1, 2, 3, 5, 7, 8]), "1-3,5,7-8");
    for (bad, why) in [
        ("120-1", "is after the last"),
        ("1-", "`1-`: the last frame is missing"),
        ("x5", "a step needs a range"),
        ("1-10x0", "at least 1"),
        ("5x2", "needs a range"),
        ("abc", "is not a whole number"),
        ("", "empty frame range"),
        ("1-2000000", "out of range"),
        ("-3", "`-3`: frame -3 is negative"),
        ("-5-3", "`-5-3`: frame -5 is negative"),
        ("3--5", "`3--5`: last frame -5 is negative"),
        (
            "4294967296",
            "`4294967296`: frame 4294967296 is out of range: allowed 0 ..= 1000000",
        ),
        (
            "1-99999999999999999999",
            "last frame 99999999999999999999 is out of range",
        ),
        ("1-10x4294967296", "step 4294967296 is out of range"),
        ("1-10x-2", "`1-10x-2`: step -2 is negative: a step is 1 ..= 1000000"),
    ] {
        let e = Frames::parse(bad).unwrap_err();
        assert!(e.contains(why), "{bad}: {e}");
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.####.exr");
    let o = comb(&["render", "--frames", "120-1", "-o", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`120-1`: the first frame 120 is after the last 1"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing written");
    // A negative range is taken as the value (not as a flag clap would advise `--` for), in either spelling.
    for args in [&["--frames", "-5-3"][..], &["--frames=-5-3"][..]] {
        for command in [&["render"][..], &["farm", "slurm", "--dry-run"][..]] {
            let o = comb(&[command, args, &["-o", s(&out)]].concat());
            assert_eq!(o.status.code(), Some(2), "{command:?} {args:?}: {}", stderr(&o));
            assert!(
                stderr(&o).contains("`-5-3`: frame -5 is negative"),
                "{command:?} {args:?}: {}",
                stderr(&o)
            );
            assert!(!stderr(&o).contains("-- -5"), "{}", stderr(&o));
        }
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing written");
}

#[test]
fn padding_patterns() {
    let p = |t: &str| Pattern::parse(Path::new(t)).unwrap();
    assert_eq!(p("out/t.####.exr").path(7), PathBuf::from("out/t.0007.exr"));
    assert_eq!(p("out/t.%04d.exr").path(7), PathBuf::from("out/t.0007.exr"));
    assert_eq!(p("out/t.%d.exr").path(7), PathBuf::from("out/t.7.exr"));
    assert_eq!(p("t.#.exr").path(12), PathBuf::from("t.12.exr"), "padding is a minimum");
    assert_eq!(p("t.##.exr").path(123456), PathBuf::from("t.123456.exr"));
    assert_eq!(
        p("/a/b/frame_######.png").path(42),
        PathBuf::from("/a/b/frame_000042.png")
    );
    assert_eq!(p("out/t.####.png").printf(), PathBuf::from("out/t.%04d.png"));
    assert!(!p("still.exr").has_placeholder());
    assert_eq!(p("still.exr").path(9), PathBuf::from("still.exr"));
    for bad in ["t.##.%04d.exr", "t.##.##.exr", "t.%x.exr", "t.%04.exr"] {
        assert!(Pattern::parse(Path::new(bad)).is_err(), "{bad}");
    }
    assert!(p("still.exr")
        .check_for(Path::new("still.exr"), &[1, 2])
        .unwrap_err()
        .contains("need a frame placeholder"));
    assert!(
        p("still.exr").check_for(Path::new("still.exr"), &[1]).is_ok(),
        "one frame may go to a plain name"
    );
    // Through the binary: several frames to one name is exit 2 before anything renders.
    let dir = tempfile::tempdir().unwrap();
    let o = comb(&["render", "--frames", "1-2", "-o", s(&dir.path().join("still.exr"))]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("need a frame placeholder"), "{}", stderr(&o));
    let o = comb(&["render", "--frames", "1-2", "-o", s(&dir.path().join("t.##.%d.exr"))]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

fn key(path: &str, frame: u32, value: KeyValue, interp: Interp) -> Key {
    Key {
        path: path.into(),
        frame,
        value,
        interp,
    }
}

#[test]
fn keyframes_interpolate_linear_and_smooth_and_hold_outside() {
    let a = key("light.intensity", 10, KeyValue::Scalar(1.0), Interp::Linear);
    let b = key("light.intensity", 20, KeyValue::Scalar(3.0), Interp::Smooth);
    let c = key("light.intensity", 30, KeyValue::Scalar(5.0), Interp::Linear);
    let keys = [&c, &a, &b]; // any order
    assert_eq!(sample(&keys, 0.0), Some(vec![1.0]), "holds before the first key");
    assert_eq!(sample(&keys, 10.0), Some(vec![1.0]));
    assert_eq!(sample(&keys, 15.0), Some(vec![2.0]), "linear from a");
    assert_eq!(sample(&keys, 20.0), Some(vec![3.0]));
    assert_eq!(
        sample(&keys, 22.5),
        Some(vec![3.0 + 2.0 * smoothstep(0.25)]),
        "smooth from b"
    );
    assert!((smoothstep(0.25) - 0.15625).abs() < 1e-12 && smoothstep(0.0) == 0.0 && smoothstep(1.0) == 1.0);
    assert_eq!(sample(&keys, 25.0), Some(vec![4.0]), "smoothstep is symmetric");
    assert_eq!(sample(&keys, 99.0), Some(vec![5.0]), "holds after the last key");
    assert_eq!(sample(&[], 5.0), None);
    // Vector fields, through the groom.
    let mut g = Groom::default();
    g.animation.keys = vec![
        key(
            "light.position",
            1,
            KeyValue::Vector(vec![0.0, 2.0, 0.0]),
            Interp::Linear,
        ),
        key(
            "light.position",
            5,
            KeyValue::Vector(vec![4.0, 2.0, -8.0]),
            Interp::Linear,
        ),
        key("strands.per_guide", 1, KeyValue::Scalar(2.0), Interp::Linear),
        key("strands.per_guide", 3, KeyValue::Scalar(5.0), Interp::Linear),
    ];
    let g3 = at_frame(&g, 3);
    assert_eq!(g3.light.position, [2.0, 2.0, -4.0]);
    assert_eq!(at_frame(&g, 2).strands.per_guide, 4, "integer fields round (3.5 -> 4)");
    assert_eq!(g3.camera, g.camera, "no turntable: the camera stays");
    // Turntable and light orbit.
    let mut t = Groom::default();
    t.animation.turntable_degrees = 360.0;
    t.animation.light_orbit_degrees = 90.0;
    t.animation.period_frames = 8;
    assert_eq!(at_frame(&t, 1), t, "at start_frame the groom is as written");
    assert_eq!(at_frame(&t, 3).camera.yaw, 90.0);
    assert_eq!(at_frame(&t, 6).camera.yaw, -135.0, "225 degrees wraps to -135");
    let (p0, p) = (t.light.position, at_frame(&t, 9).light.position);
    assert_eq!(p[1], p0[1], "the light orbits about the vertical axis");
    let r = |q: [f32; 3]| (q[0] * q[0] + q[2] * q[2]).sqrt();
    assert!((r(p) - r(p0)).abs() < 1e-4, "at its distance from the axis");
    // A quarter turn in the camera's sense: (x, z) -> (z, -x).
    assert!(
        (p[0] - p0[2]).abs() < 1e-4 && (p[2] + p0[0]).abs() < 1e-4,
        "{p:?} from {p0:?}"
    );
    assert_eq!(at_frame(&t, 5), at_frame(&t, 5), "a pure function of the frame");
}

#[test]
fn animation_errors_name_file_line_column_field_value_and_range() {
    let dir = tempfile::tempdir().unwrap();
    // (keys, the field the error points at and which of its occurrences, the message)
    let cases = [
        ("(path: \"light.intensity\", frame: 1, value: 1.0),\n        (path: \"light.intensity\", frame: 9, value: 250.0)", ("value:", 1), "animation.keys[1].value (light.intensity) = 250 is out of range: allowed 0 ..= 100"),
        ("(path: \"light.intensty\", frame: 1, value: 1.0)", ("path:", 0), "animation.keys[0].path: unknown field `light.intensty`; did you mean `light.intensity`?"),
        ("(path: \"light.position\", frame: 1, value: 2.0)", ("value:", 0), "light.position takes 3 number(s), got 2"),
        ("(path: \"outputs.width\", frame: 1, value: 200)", ("path:", 0), "cannot be keyed"),
        ("(path: \"shading.model\", frame: 1, value: 1)", ("path:", 0), "only numeric fields can be keyed"),
        ("(path: \"strands.per_guide\", frame: 1, value: 2.5)", ("value:", 0), "takes an integer"),
    ];
    for (i, (keys, (field, nth), message)) in cases.iter().enumerate() {
        let text = format!("(\n    version: 1,\n    animation: (keys: [\n        {keys},\n    ]),\n)\n");
        let at = text.match_indices(field).nth(*nth).unwrap().0;
        let (line, col) = (
            text[..at].matches('\n').count() + 1,
            at - text[..at].rfind('\n').unwrap(),
        );
        let file = write(dir.path(), &format!("bad{i}.ron"), &text);
        let e = load::load_file(&file, &[]).unwrap_err().to_string();
        assert!(
            e.contains(&format!("bad{i}.ron:{line}:{col}: ")) && e.contains(message),
            "case {i}: {e}\n{text}"
        );
        let o = comb(&["check", s(&file)]);
        assert_eq!(o.status.code(), Some(2), "case {i}");
        assert!(stderr(&o).contains(message), "{}", stderr(&o));
    }
    // A syntax error inside a key is located by RON.
    let file = write(
        dir.path(),
        "syntax.ron",
        "(\n    version: 1,\n    animation: (keys: [(path: \"light.intensity\", frame: 1, valu: 1)]),\n)\n",
    );
    let e = load::load_file(&file, &[]).unwrap_err().to_string();
    assert!(e.contains("syntax.ron:3:") && e.contains("valu"), "{e}");
    // The same rules for --set, naming the override.
    let o = comb(&[
        "check",
        "--set",
        "animation.keys=[(path: \"camera.fov\", frame: 1, value: 500)]",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--set animation.keys=") && stderr(&o).contains("= 500 is out of range: allowed 1 ..= 170"),
        "{}",
        stderr(&o)
    );
    let o = comb(&["check", "--set", "animation.turntable_degrees=5000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("animation.turntable_degrees = 5000 is out of range: allowed -3600 ..= 3600"),
        "{}",
        stderr(&o)
    );
    // An orbit that carries the light past its range is an error naming the frame, before anything renders.
    let far = write(
        dir.path(),
        "far.ron",
        &groom_text(
            "    light: (position: (9000, 0, 9000)),\n    animation: (light_orbit_degrees: 90, period_frames: 2),",
        ),
    );
    let out = dir.path().join("far.####.exr");
    let o = comb(&["render", s(&far), "--frames", "1-2", "-o", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("at frame 2") && stderr(&o).contains("light.position"),
        "{}",
        stderr(&o)
    );
    assert!(!frame_file(dir.path(), "far", 1, "exr").exists(), "no frame written");
}

#[test]
fn animated_grooms_round_trip_through_ron_and_baked_files() {
    let dir = tempfile::tempdir().unwrap();
    let groom = turntable(dir.path());
    let loaded = load::load_file(&groom, &[]).unwrap();
    assert_eq!(loaded.groom.animation.keys.len(), 2);
    let text = load::to_ron(&loaded.groom);
    assert_eq!(load::parse(&text, "again").unwrap(), loaded.groom, "{text}");
    let baked = dir.path().join("t.guides");
    let o = comb(&["bake", s(&groom), "-o", s(&baked)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let input = comb::groom::open(Some(&baked), &[]).unwrap();
    assert_eq!(
        input.groom().groom.animation,
        loaded.groom.animation,
        "the baked file carries the animation"
    );
    assert!(matches!(input, comb::groom::Input::Baked(..)));
    let _ = Origin::Embedded;
}

fn render(args: &[&str]) -> std::process::Output {
    let o = comb(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    o
}

#[test]
fn frames_are_identical_in_one_process_in_reverse_alone_and_from_the_baked_file() {
    let dir = tempfile::tempdir().unwrap();
    let groom = turntable(dir.path());
    let d = dir.path();
    render(&[
        "render",
        s(&groom),
        "--frames",
        "1-6",
        "-o",
        s(&d.join("a.####.exr")),
        "--png",
        s(&d.join("a.####.png")),
    ]);
    let o = render(&[
        "render",
        s(&groom),
        "--frames",
        "6,5,4,3,2,1",
        "-o",
        s(&d.join("b.%04d.exr")),
    ]);
    assert!(
        stderr(&o).contains("baked 1x") && stderr(&o).contains("interpolated 1x"),
        "bake and interpolation once for a turntable: {}",
        stderr(&o)
    );
    for f in [2, 5] {
        render(&[
            "render",
            s(&groom),
            "--frames",
            &f.to_string(),
            "-o",
            s(&d.join("c.####.exr")),
        ]);
    }
    let baked = d.join("t.guides");
    render(&["bake", s(&groom), "-o", s(&baked)]);
    render(&["render", s(&baked), "--frames", "4-5", "-o", s(&d.join("d.####.exr"))]);
    let read = |p: &str, f: u32| std::fs::read(frame_file(d, p, f, "exr")).unwrap();
    for f in 1..=6 {
        assert_eq!(read("a", f), read("b", f), "frame {f}: forward and reverse");
    }
    assert_eq!(read("a", 2), read("c", 2), "frame 2 alone");
    assert_eq!(read("a", 5), read("c", 5), "frame 5 alone");
    assert_eq!(read("a", 4), read("d", 4), "frame 4 from the baked file");
    assert_eq!(read("a", 5), read("d", 5));
    assert_ne!(read("a", 1), read("a", 2), "the frames move");
    // Keying a strand field re-interpolates each frame (and stays a pure function of the frame).
    let keyed = write(d, "keyed.ron", &groom_text("    guides: (count: 100),\n    strands: (per_guide: 4),\n    outputs: (width: 160, height: 90),\n    animation: (keys: [(path: \"strands.spread\", frame: 1, value: 0.0), (path: \"strands.spread\", frame: 3, value: 0.2)]),"));
    let o = render(&["render", s(&keyed), "--frames", "1-3", "-o", s(&d.join("k.####.exr"))]);
    assert!(stderr(&o).contains("interpolated 3x"), "{}", stderr(&o));
    render(&["render", s(&keyed), "--frames", "2", "-o", s(&d.join("l.####.exr"))]);
    assert_eq!(read("k", 2), read("l", 2));
}

#[test]
fn ranges_resume_skip_complete_frames_and_force_re_renders() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let groom = turntable(d);
    let (exr, png) = (d.join("t.####.exr"), d.join("t.####.png"));
    let args = |extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = ["render", s(&groom), "--frames", "1-4", "-o", s(&exr), "--png", s(&png)]
            .iter()
            .map(|x| x.to_string())
            .collect();
        a.extend(extra.iter().map(|x| x.to_string()));
        a
    };
    let run = |extra: &[&str]| {
        let a = args(extra);
        stderr(&render(&a.iter().map(String::as_str).collect::<Vec<_>>()))
    };
    let e = run(&[]);
    assert!(e.contains("4 of 4 frames rendered"), "{e}");
    let modified = |f: u32| {
        std::fs::metadata(frame_file(d, "t", f, "exr"))
            .unwrap()
            .modified()
            .unwrap()
    };
    let before: Vec<_> = (1..=4).map(modified).collect();
    let e = run(&[]);
    assert!(
        e.contains("0 of 4 frames rendered, 4 complete and skipped") && e.contains("baked 0x"),
        "nothing to do, not even a bake: {e}"
    );
    assert_eq!(before, (1..=4).map(modified).collect::<Vec<_>>(), "untouched");
    // A truncated EXR, a missing PNG, and an EXR of another groom are not complete.
    let f2 = frame_file(d, "t", 2, "exr");
    let bytes = std::fs::read(&f2).unwrap();
    std::fs::write(&f2, &bytes[..bytes.len() / 2]).unwrap();
    std::fs::remove_file(frame_file(d, "t", 3, "png")).unwrap();
    let still = d.join("still.exr");
    render(&["render", s(&groom), "-o", s(&still)]);
    std::fs::copy(&still, frame_file(d, "t", 4, "exr")).unwrap();
    let loaded = load::load_file(&groom, &[]).unwrap();
    let key = |f: u32| comb::farm::sequence::frame_key(&comb::farm::sequence::frame_groom(&loaded, f).unwrap(), f);
    assert!(matches!(frame_state(&f2, None, &key(2)), State::Incomplete(ref why) if why.contains("does not decode")));
    assert!(
        matches!(frame_state(&frame_file(d, "t", 4, "exr"), None, &key(4)), State::Incomplete(ref why) if why.contains("no `comb.frame` marker"))
    );
    assert!(
        matches!(frame_state(&frame_file(d, "t", 1, "exr"), None, &key(2)), State::Incomplete(ref why) if why.contains("is `frame 1")),
        "frame 1's file is not frame 2"
    );
    assert_eq!(
        frame_state(&frame_file(d, "t", 9, "exr"), None, &key(9)),
        State::Missing
    );
    let e = run(&[]);
    assert!(
        e.contains("3 of 4 frames rendered, 1 complete and skipped") && e.contains("frame 1: complete, skipped"),
        "{e}"
    );
    assert_eq!(before[0], modified(1));
    for f in 1..=4 {
        assert_eq!(
            frame_state(
                &frame_file(d, "t", f, "exr"),
                Some(&frame_file(d, "t", f, "png")),
                &key(f)
            ),
            State::Complete,
            "frame {f}"
        );
    }
    // A changed groom is another frame: re-rendered.
    let e = run(&["--set", "light.color=(1,0.5,0.5)"]);
    assert!(e.contains("4 of 4 frames rendered"), "{e}");
    let e = run(&["--force"]);
    assert!(e.contains("4 of 4 frames rendered, 0 complete"), "{e}");
    let o = comb(&["render", s(&groom), "-o", s(&still), "--force"]);
    assert_eq!(o.status.code(), Some(2), "--force needs --frames");
}

#[test]
fn a_killed_range_leaves_only_complete_frames_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let groom = turntable(d);
    let exr = d.join("t.####.exr");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
        .args(["render", s(&groom), "--frames", "1-60", "-o", s(&exr)])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while !frame_file(d, "t", 3, "exr").exists() && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL: no handler runs
    child.wait().unwrap();
    let loaded = load::load_file(&groom, &[]).unwrap();
    let key = |f: u32| comb::farm::sequence::frame_key(&comb::farm::sequence::frame_groom(&loaded, f).unwrap(), f);
    let written: Vec<u32> = (1..=60).filter(|&f| frame_file(d, "t", f, "exr").exists()).collect();
    assert!(
        written.len() >= 3 && written.len() < 60,
        "killed mid-range: {written:?}"
    );
    for &f in &written {
        assert_eq!(
            frame_state(&frame_file(d, "t", f, "exr"), None, &key(f)),
            State::Complete,
            "frame {f} is whole"
        );
    }
    let o = render(&["render", s(&groom), "--frames", "1-60", "-o", s(&exr)]);
    let e = stderr(&o);
    assert!(e.contains(&format!("{} complete and skipped", written.len())), "{e}");
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().all(|n| !n.ends_with(".tmp")),
        "the killed run's temp file was cleared: {names:?}"
    );
    assert_eq!(names.iter().filter(|n| n.ends_with(".exr")).count(), 60);
}

#[test]
fn farm_slurm_dry_run_writes_a_job_array_and_status_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let groom = turntable(d);
    let job = d.join("job");
    let o = comb(&[
        "farm",
        "slurm",
        s(&groom),
        "--frames",
        "1-10",
        "--chunk",
        "3",
        "--partition",
        "render",
        "-o",
        s(&d.join("out/t.####.exr")),
        "--dir",
        s(&job),
        "--dry-run",
        "--set",
        "strands.per_guide=2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let script = std::fs::read_to_string(job.join("submit-1.sbatch")).unwrap();
    for line in [
        "#SBATCH --array=0-3",
        "#SBATCH --partition=render",
        &format!("#SBATCH --output={}/logs/1-%a.log", job.display()),
        "FRAMES=(1-3 4-6 7-9 10)",
        "exit \"$rc\"",
    ] {
        assert!(script.lines().any(|l| l == line), "`{line}` in\n{script}");
    }
    assert!(
        script.contains(&format!("render {}/groom.guides --frames", job.display())),
        "tasks read the baked groom: {script}"
    );
    // The baked file is self-contained: the groom with its overrides and its animation.
    let baked = comb::groom::open(Some(&job.join("groom.guides")), &[]).unwrap();
    assert_eq!(baked.groom().groom.strands.per_guide, 2);
    assert_eq!(baked.groom().groom.animation.turntable_degrees, 360.0);
    let st = comb::farm::slurm::status(&job).unwrap();
    assert_eq!(st.missing.len(), 10);
    assert!(st.missing[0].1.contains("--dry-run"), "{:?}", st.missing[0]);
    let o = comb(&["farm", "status", s(&job)]);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("missing 10: 1-10"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // A movie needs every frame; collect --dry-run writes the resubmission of the missing ones without submitting.
    let movie = d.join("movie.mp4");
    let o = comb(&["farm", "collect", s(&job), "--dry-run", "--movie", s(&movie)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no movie yet: 0 of 10 frames are finished"),
        "{}",
        stderr(&o)
    );
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("resubmitted 10 frame(s) (--dry-run: not submitted): 1-10"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(job.join("submit-2.sbatch").exists() && !movie.exists());
    // Bad input: exit 2, and a job directory is not overwritten.
    let o = comb(&[
        "farm",
        "slurm",
        s(&groom),
        "--frames",
        "1-10",
        "-o",
        s(&d.join("out/t.####.exr")),
        "--dir",
        s(&job),
        "--dry-run",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("already holds a farm job"), "{}", stderr(&o));
    let o = comb(&[
        "farm",
        "slurm",
        s(&groom),
        "--frames",
        "1-10",
        "-o",
        s(&d.join("out/t.exr")),
        "--dir",
        s(&d.join("job2")),
        "--dry-run",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!d.join("job2").exists());
    let o = comb(&["farm", "status", s(d)]);
    assert_eq!(o.status.code(), Some(2), "not a job directory: {}", stderr(&o));
    // No sbatch: exit 1 saying so, and the job directory it made is gone again.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
        .args([
            "farm",
            "slurm",
            s(&groom),
            "--frames",
            "1-2",
            "-o",
            s(&d.join("out/t.####.exr")),
            "--dir",
            s(&d.join("job3")),
        ])
        .env("PATH", d.join("no-bin"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot run sbatch"), "{}", stderr(&o));
    assert!(!d.join("job3").exists(), "a failed submission leaves no job directory");
    assert_eq!(sheet_picks(8), (0..8).collect::<Vec<_>>());
    let picks = sheet_picks(120);
    assert_eq!((picks.len(), picks[0], picks[15]), (16, 0, 119));
}

/// A real one-node Slurm cluster (slurm-wlm and munge from tools/setup.sh): tools/slurm_test.sh starts munged,
/// slurmctld and slurmd in a temp dir, submits an 8-frame turntable as 4 array tasks with one failing for real,
/// checks status, collect's resubmission of exactly the failed and the deleted frames, byte equality with local
/// renders, a task cancelled with scancel mid-render (exactly its unfinished frames resubmitted), and the review
/// movie, and stops the daemons it started by pid. Skipped (with the reason) only when Slurm
/// cannot start here.
#[test]
fn slurm_cluster_renders_a_turntable_and_resubmits_missing_frames() {
    slurm_test("slurm_cluster_renders_a_turntable_and_resubmits_missing_frames", &[]);
}

/// On the same kind of cluster (tools/slurm_test.sh --cache): a farm task renders frame 12 of a turning groom with
/// dynamics from its `.usdc` cache (named relative to the groom) without simulating frames 1-11 (its log's counters
/// say 0 frames simulated, 1 read from the cache), and its PNG is the same bytes as a local `comb render --frames 12`
/// that simulates them.
#[test]
fn slurm_task_renders_a_late_frame_from_the_cache_without_simulating() {
    slurm_test(
        "slurm_task_renders_a_late_frame_from_the_cache_without_simulating",
        &["--cache"],
    );
}

/// Run tools/slurm_test.sh in `mode`; skipped (with the reason) only when Slurm cannot start here.
fn slurm_test(name: &str, mode: &[&str]) {
    let o = std::process::Command::new("timeout")
        .args([
            "300",
            "bash",
            s(&repo().join("tools/slurm_test.sh")),
            env!("CARGO_BIN_EXE_comb"),
        ])
        .args(mode)
        .output()
        .expect("bash runs");
    let out = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    if o.status.code() == Some(77) {
        eprintln!(
            "SKIPPED {name}: {}",
            out.lines().find(|l| l.starts_with("SKIP")).unwrap_or(&out)
        );
        return;
    }
    assert!(
        o.status.success() && out.contains("PASS"),
        "tools/slurm_test.sh {mode:?} failed ({}):\n{out}",
        o.status
    );
}

#[test]
fn a_job_array_past_the_clusters_limit_is_refused_with_the_numbers() {
    use comb::farm::slurm::{check_array, parse_max_array_size, ArrayLimit, DEFAULT_MAX_ARRAY_SIZE};
    assert_eq!(
        parse_max_array_size("MaxArraySize            = 4001\nMaxJobCount = 10000\n"),
        Some(4001)
    );
    assert_eq!(parse_max_array_size("MaxJobCount = 10000\n"), None);
    assert_eq!(parse_max_array_size("MaxArraySize = 0\n"), None);
    let limit = ArrayLimit {
        tasks: DEFAULT_MAX_ARRAY_SIZE,
        source: "test".into(),
    };
    assert!(check_array(1001, 1, &limit).is_ok());
    assert!(check_array(10_010, 10, &limit).is_ok());
    let e = check_array(1_000_001, 1, &limit).unwrap_err();
    assert!(
        e.contains("1000001 array tasks") && e.contains("at most 1001") && e.contains("--chunk 1000 or more"),
        "{e}"
    );
    // The command refuses before baking or writing anything, exit 2.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.####.exr");
    let o = comb(&[
        "farm",
        "slurm",
        "--frames",
        "0-1000000",
        "--chunk",
        "1",
        "--dry-run",
        "-o",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("1000001 array tasks"), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing written");
    // --dir that is a file, /dev/null, or below a file: bad input, exit 2, nothing written.
    let file = write(dir.path(), "plain.txt", "x");
    for bad in [file.clone(), PathBuf::from("/dev/null"), file.join("job")] {
        let o = comb(&[
            "farm",
            "slurm",
            "--frames",
            "1-2",
            "--dry-run",
            "--dir",
            s(&bad),
            "-o",
            s(&out),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}: {}", bad.display(), stderr(&o));
        assert!(
            stderr(&o).contains("--dir") && stderr(&o).contains("not a directory"),
            "{}",
            stderr(&o)
        );
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "only the file the test wrote"
    );
}
