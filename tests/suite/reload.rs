//! Live reload without a window: the state machine (swap on valid, keep on invalid), debouncing, deletes and renames, hair-map changes, and `comb watch` end to end.

use comb::reload::{Debounce, Outcome, Reloader, Watcher};
use std::path::Path;
use std::time::{Duration, Instant};

fn groom(dir: &Path, body: &str) -> String {
    let assets = super::repo().join("assets");
    let _ = std::fs::copy(assets.join("hairmap.png"), dir.join("map.png"));
    format!(
        "(version: 1, scalp: (mesh: \"{}\", hair_map: \"map.png\"), guides: (count: 20), strands: (per_guide: 2{body}))",
        assets.join("sphere.glb").display()
    )
}

#[test]
fn valid_saves_swap_and_invalid_saves_keep_the_last_good_scene() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.ron");
    std::fs::write(&path, groom(dir.path(), "")).unwrap();
    let mut r = Reloader::open(&path, &[]);
    assert!(r.error.is_none(), "{:?}", r.error);
    assert_eq!(r.generation, 1);
    std::fs::write(&path, groom(dir.path(), ", radius: 0.002")).unwrap();
    assert_eq!(r.reload(), Outcome::Swapped);
    assert_eq!(r.scene.as_ref().unwrap().loaded.groom.strands.radius, 0.002);
    // A typo: the error (with its location) is exposed, the scene is kept.
    std::fs::write(&path, groom(dir.path(), ", radus: 0.003")).unwrap();
    assert_eq!(r.reload(), Outcome::Kept);
    let e = r.error.clone().unwrap();
    assert!(e.contains("g.ron:1:") && e.contains("did you mean `radius`"), "{e}");
    assert_eq!(r.scene.as_ref().unwrap().loaded.groom.strands.radius, 0.002);
    assert_eq!(r.generation, 2);
    // Deleted, then half-written: errors, not crashes.
    std::fs::remove_file(&path).unwrap();
    assert_eq!(r.reload(), Outcome::Kept);
    std::fs::write(&path, "(version: 1, strands: (").unwrap();
    assert_eq!(r.reload(), Outcome::Kept);
    assert!(r.scene.is_some());
    // Replaced by rename, as editors do: the next valid save swaps and clears the error.
    let tmp = dir.path().join(".g.ron.swp");
    std::fs::write(&tmp, groom(dir.path(), ", radius: 0.004")).unwrap();
    std::fs::rename(&tmp, &path).unwrap();
    assert_eq!(r.reload(), Outcome::Swapped);
    assert!(r.error.is_none());
    assert_eq!(r.generation, 3);
}

#[test]
fn a_changed_hair_map_rebakes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.ron");
    std::fs::write(&path, groom(dir.path(), "")).unwrap();
    let mut r = Reloader::open(&path, &[]);
    let before = r.scene.as_ref().unwrap().guides.lengths.clone();
    assert!(r.watched().iter().any(|p| p.ends_with("map.png")), "{:?}", r.watched());
    image::RgbaImage::from_pixel(8, 8, image::Rgba([255, 255, 255, 128]))
        .save(dir.path().join("map.png"))
        .unwrap();
    assert_eq!(r.reload(), Outcome::Swapped);
    let after = &r.scene.as_ref().unwrap().guides.lengths;
    assert_ne!(&before, after);
    assert!(
        after.iter().all(|l| (l - 0.5 * 128.0 / 255.0).abs() < 1e-3),
        "lengths follow the new map"
    );
}

#[test]
fn debounce_fires_once_after_a_quiet_window() {
    let t0 = Instant::now();
    let ms = |n| t0 + Duration::from_millis(n);
    let mut d = Debounce::new(Duration::from_millis(200));
    assert!(!d.due(ms(0)));
    for i in 0..5 {
        d.event(ms(i * 30)); // five saves within the window
    }
    assert!(!d.due(ms(250)), "still inside the window after the last save");
    assert!(d.due(ms(330)));
    assert!(!d.due(ms(400)), "fires once");
}

#[test]
fn the_watcher_sees_saves_by_write_and_by_rename_once_per_burst() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.ron");
    std::fs::write(&path, "x").unwrap();
    let mut w = Watcher::new(std::slice::from_ref(&path), Duration::from_millis(150)).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    for i in 0..5 {
        std::fs::write(&path, format!("save {i}")).unwrap();
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(w.wait(Duration::from_secs(5)), "a burst of saves is seen");
    assert!(!w.wait(Duration::from_millis(600)), "and gives exactly one reload");
    let tmp = dir.path().join("g.ron.tmp");
    std::fs::write(&tmp, "renamed").unwrap();
    std::fs::rename(&tmp, &path).unwrap();
    assert!(w.wait(Duration::from_secs(5)), "a save by rename is seen");
    // Other files in the directory are ignored.
    std::fs::write(dir.path().join("other.txt"), "x").unwrap();
    assert!(!w.wait(Duration::from_millis(600)));
}

#[test]
fn comb_watch_rerenders_on_save_and_keeps_the_exr_on_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.ron");
    let body = |extra: &str| {
        groom(dir.path(), extra).replace(
            "(version: 1,",
            "(version: 1, outputs: (width: 48, height: 32), shadows: (map_size: 64),",
        )
    };
    std::fs::write(&path, body("")).unwrap();
    let out = dir.path().join("out.exr");
    let log = dir.path().join("log.txt");
    let mut child = watch(&path, &out, &log);
    let wait_for = wait_until;
    let log_has = |s: &str| std::fs::read_to_string(&log).unwrap_or_default().contains(s);
    let ok = wait_for(&|| log_has("watching"));
    let first = std::fs::read(&out).ok();
    std::fs::write(&path, body(", radius: 0.01")).unwrap();
    let changed = wait_for(&|| log_has("generation 2"));
    let second = std::fs::read(&out).ok();
    std::fs::write(&path, body(", radius: 99")).unwrap();
    let error_logged = wait_for(&|| log_has("strands.radius = 99"));
    std::thread::sleep(Duration::from_millis(300));
    let third = std::fs::read(&out).ok();
    let _ = child.kill();
    let _ = child.wait();
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(ok && first.is_some(), "first render: {text}");
    assert!(
        changed && second.is_some() && second != first,
        "re-render on save: {text}"
    );
    assert!(error_logged, "error logged: {text}");
    assert_eq!(third, second, "the EXR is kept on an invalid save");
}

/// Start `comb watch` on `groom`, logging to `log`.
fn watch(groom: &Path, out: &Path, log: &Path) -> std::process::Child {
    std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
        .args(["watch", groom.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .stderr(std::fs::File::create(log).unwrap())
        .spawn()
        .unwrap()
}

fn wait_until(what: &dyn Fn() -> bool) -> bool {
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(60) {
        if what() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    false
}

#[test]
fn comb_watch_renders_once_a_missing_mesh_appears() {
    let dir = tempfile::tempdir().unwrap();
    let sphere = super::repo().join("assets/sphere.glb");
    // A mesh in a folder that does not exist yet (started with it missing), and, after a save, a new missing mesh.
    let map = super::repo().join("assets/hairmap.png");
    let text = |mesh: &str| {
        format!("(version: 1, outputs: (width: 32, height: 24), shadows: (map_size: 32), scalp: (mesh: \"{mesh}\", hair_map: \"{}\"), guides: (count: 8), strands: (per_guide: 2))", map.display())
    };
    let path = dir.path().join("g.ron");
    std::fs::write(&path, text("later/sub/head.glb")).unwrap();
    let (out, log) = (dir.path().join("out.exr"), dir.path().join("log.txt"));
    let mut child = watch(&path, &out, &log);
    let log_has = |s: &str| std::fs::read_to_string(&log).unwrap_or_default().contains(s);
    let started = wait_until(&|| log_has("watching"));
    std::fs::create_dir_all(dir.path().join("later/sub")).unwrap();
    std::fs::copy(&sphere, dir.path().join("later/sub/head.glb")).unwrap();
    let first = wait_until(&|| out.exists());
    // Save a groom naming another mesh that is missing, then create it.
    let before = std::fs::read(&out).ok();
    std::fs::write(&path, text("other.glb").replace("count: 8", "count: 12")).unwrap();
    let error_seen = wait_until(&|| log_has("other.glb"));
    std::fs::copy(&sphere, dir.path().join("other.glb")).unwrap();
    let second = wait_until(&|| std::fs::read(&out).ok() != before);
    let _ = child.kill();
    let _ = child.wait();
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(started && first, "the mesh appearing in a new folder renders: {text}");
    assert!(
        error_seen && second,
        "a mesh named by a save, created afterwards, renders: {text}"
    );
}

#[test]
fn comb_watch_of_a_groom_in_a_missing_folder_exits_2_with_a_clear_message() {
    let o = super::comb(&["watch", "/nonexistent-comb-dir/g.ron", "-o", "/tmp/never.exr"]);
    assert_eq!(o.status.code(), Some(2), "{}", super::stderr(&o));
    assert!(super::stderr(&o).contains("does not exist"), "{}", super::stderr(&o));
}
