//! Hostile and careless input, one test per cause (issue 14): what comb reads is a regular file within its cap, a glTF
//! is checked before it is copied, a hair map's size before it is decoded, outputs are regular files that are not
//! inputs and are written all or none, and every error is located and exits 2.

use super::{comb, groom_text, stderr, write};
use comb::groom::{self, mesh, GroomError};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A one-triangle-per-three-vertices glTF (non-indexed unless `indices`), `triangles` triangles, with its buffer as a
/// base64 data URI; `edit` changes the JSON before it is written.
fn gltf(triangles: usize, edit: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
    let n = 3 * triangles;
    let mut bin = Vec::new();
    for i in 0..n {
        let t = (i / 3) as f32;
        let p = [[0.0f32, 0.0, t], [1.0, 0.0, t], [0.0, 1.0, t]][i % 3];
        for v in p {
            bin.extend_from_slice(&v.to_le_bytes());
        }
    }
    let uv_offset = bin.len();
    for i in 0..n {
        for v in [[0.0f32, 0.0], [1.0, 0.0], [0.0, 1.0]][i % 3] {
            bin.extend_from_slice(&v.to_le_bytes());
        }
    }
    let index_offset = bin.len();
    for i in 0..n as u32 {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, triangles]},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5125, "count": n, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": uv_offset},
            {"buffer": 0, "byteOffset": uv_offset, "byteLength": index_offset - uv_offset},
            {"buffer": 0, "byteOffset": index_offset, "byteLength": bin.len() - index_offset}
        ],
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&bin))}]
    });
    edit(&mut doc);
    serde_json::to_vec(&doc).unwrap()
}

fn base64(bytes: &[u8]) -> String {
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

fn mesh_error(bytes: &[u8], base: Option<&Path>) -> String {
    match mesh::load_gltf(bytes, "t.gltf", base) {
        Ok(m) => panic!("expected an error, got {} triangles", m.triangle_count()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_well_formed_gltf_still_loads() {
    let m = mesh::load_gltf(&gltf(4, |_| {}), "t.gltf", None).unwrap();
    assert_eq!(m.triangle_count(), 4);
}

#[test]
fn accessor_indices_past_the_end_are_errors_not_panics() {
    for key in ["POSITION", "TEXCOORD_0"] {
        let e = mesh_error(
            &gltf(1, |d| d["meshes"][0]["primitives"][0]["attributes"][key] = json!(99)),
            None,
        );
        assert!(e.contains("accessor 99"), "{key}: {e}");
    }
    let e = mesh_error(
        &gltf(1, |d| d["meshes"][0]["primitives"][0]["indices"] = json!(7)),
        None,
    );
    assert!(e.contains("accessor 7"), "{e}");
    let e = mesh_error(&gltf(1, |d| d["accessors"][0]["bufferView"] = json!(40)), None);
    assert!(e.contains("not a valid glTF"), "{e}");
}

#[test]
fn node_cycles_and_shared_or_repeated_children_are_refused_before_copying() {
    let cycle = gltf(1, |d| {
        d["nodes"] = json!([{"children": [1]}, {"children": [0], "mesh": 0}])
    });
    assert!(mesh_error(&cycle, None).contains("already has a parent"));
    let repeated = gltf(1, |d| d["nodes"] = json!([{"children": [1, 1]}, {"mesh": 0}]));
    assert!(mesh_error(&repeated, None).contains("already has a parent"));
    // 20 levels of nodes whose two children are the same node: 2^20 visits if expanded.
    let shared = gltf(1, |d| {
        let mut nodes: Vec<serde_json::Value> = (0..20).map(|i| json!({"children": [i + 1, i + 1]})).collect();
        nodes.push(json!({"mesh": 0}));
        d["nodes"] = json!(nodes);
    });
    let t = Instant::now();
    assert!(mesh_error(&shared, None).contains("already has a parent"));
    assert!(
        t.elapsed() < Duration::from_secs(5),
        "refused at once: {:?}",
        t.elapsed()
    );
}

#[test]
fn many_legal_instances_are_counted_against_the_triangle_cap_before_copying() {
    // 100,000 nodes each instancing a 201-triangle mesh: 20.1M triangles, over the cap.
    let many = gltf(201, |d| {
        let nodes: Vec<serde_json::Value> = (0..100_000).map(|_| json!({"mesh": 0})).collect();
        d["scenes"] = json!([{"nodes": (0..100_000).collect::<Vec<_>>()}]);
        d["nodes"] = json!(nodes);
    });
    let t = Instant::now();
    let e = mesh_error(&many, None);
    assert!(e.contains(&mesh::MAX_TRIANGLES.to_string()), "{e}");
    // A guard against quadratic work (hours at this size), not a timing: a debug build on a loaded 2-core machine took 33 s.
    assert!(t.elapsed() < Duration::from_secs(180), "{:?}", t.elapsed());
}

#[test]
fn accessors_must_have_a_supported_type_and_lie_inside_their_buffer() {
    // POSITION as unnormalized UNSIGNED_BYTE.
    let e = mesh_error(&gltf(1, |d| d["accessors"][0]["componentType"] = json!(5121)), None);
    assert!(e.contains("POSITION is U8 Vec3"), "{e}");
    // Four billion indices over a 12-byte view.
    let e = mesh_error(&gltf(1, |d| d["accessors"][2]["count"] = json!(4_000_000_000u64)), None);
    assert!(e.contains("indices") && e.contains("do not fit"), "{e}");
    // POSITION data past the end of the buffer is said as such, not as a missing attribute.
    let e = mesh_error(&gltf(1, |d| d["bufferViews"][0]["byteOffset"] = json!(1000)), None);
    assert!(!e.contains("no POSITION"), "{e}");
}

#[test]
fn buffer_uris_must_stay_in_the_gltf_folder() {
    let dir = tempfile::tempdir().unwrap();
    let inner = dir.path().join("meshes");
    std::fs::create_dir(&inner).unwrap();
    std::fs::write(dir.path().join("outside.bin"), vec![0u8; 4096]).unwrap();
    for uri in ["../outside.bin", "/etc/hostname", "file:///etc/hostname"] {
        let e = mesh_error(&gltf(1, |d| d["buffers"][0]["uri"] = json!(uri)), Some(&inner));
        assert!(e.contains("folder") || e.contains("relative"), "{uri}: {e}");
    }
    // A FIFO inside the folder is refused, not opened (opening it would block).
    mkfifo(&inner.join("pipe.bin"));
    let t = Instant::now();
    let e = mesh_error(&gltf(1, |d| d["buffers"][0]["uri"] = json!("pipe.bin")), Some(&inner));
    assert!(e.contains("FIFO") && t.elapsed() < Duration::from_secs(5), "{e}");
    // A buffer file inside the folder is read.
    let bytes = gltf(1, |_| {});
    let doc: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    let uri = doc["buffers"][0]["uri"].as_str().unwrap();
    let payload = uri.split_once(";base64,").unwrap().1;
    let bin = decode64(payload);
    std::fs::write(inner.join("tri.bin"), &bin).unwrap();
    let external = gltf(1, |d| d["buffers"][0]["uri"] = json!("tri.bin"));
    assert_eq!(
        mesh::load_gltf(&external, "t.gltf", Some(&inner))
            .unwrap()
            .triangle_count(),
        1
    );
}

fn decode64(s: &str) -> Vec<u8> {
    let v = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        _ => 63,
    } as u32;
    let s = s.trim_end_matches('=').as_bytes();
    let mut out = Vec::new();
    for c in s.chunks(4) {
        let mut acc = 0;
        for (k, &b) in c.iter().enumerate() {
            acc |= v(b) << (18 - 6 * k);
        }
        out.extend_from_slice(&acc.to_be_bytes()[1..c.len()]);
    }
    out
}

/// Run comb, killing it after `limit` (a hang is a failure, not a stuck suite).
fn comb_within(args: &[&str], limit: Duration) -> std::process::Output {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t.elapsed() > limit {
            child.kill().unwrap();
            panic!("comb {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    // SAFETY: a valid C string.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(path)
        .map(|m| m.file_type().is_fifo())
        .unwrap_or(false)
}

#[test]
fn fifos_and_devices_are_refused_never_read() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    mkfifo(&fifo);
    let limit = Duration::from_secs(30);
    // As the groom, and as `compare`'s input.
    for args in [
        vec!["check", fifo.to_str().unwrap()],
        vec!["check", "/dev/zero"],
        vec!["compare", fifo.to_str().unwrap(), "/dev/zero"],
    ] {
        let o = comb_within(&args, limit);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("not a regular file"), "{args:?}: {}", stderr(&o));
    }
    // As the mesh and as the hair map a groom names.
    let g = write(
        dir.path(),
        "mesh.ron",
        &format!("(version: 1, scalp: (mesh: \"{}\"))", fifo.display()),
    );
    let o = comb_within(&["check", g.to_str().unwrap()], limit);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let sphere = super::repo().join("assets/sphere.glb");
    let g2 = write(
        dir.path(),
        "map.ron",
        &format!(
            "(version: 1, scalp: (mesh: \"{}\", hair_map: \"/dev/urandom\"))",
            sphere.display()
        ),
    );
    let o = comb_within(&["check", g2.to_str().unwrap()], limit);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("character device"), "{}", stderr(&o));
}

/// A PNG whose header claims `w x h` pixels (CRCs right, image data a stub).
fn png_claiming(w: u32, h: u32) -> Vec<u8> {
    fn crc(bytes: &[u8]) -> u32 {
        let mut c = 0xFFFF_FFFFu32;
        for &b in bytes {
            c ^= b as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
            }
        }
        !c
    }
    let chunk = |kind: &[u8], data: &[u8]| {
        let mut out = (data.len() as u32).to_be_bytes().to_vec();
        let mut body = kind.to_vec();
        body.extend_from_slice(data);
        out.extend_from_slice(&body);
        out.extend_from_slice(&crc(&body).to_be_bytes());
        out
    };
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 0, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(chunk(b"IHDR", &ihdr));
    png.extend(chunk(b"IDAT", &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01]));
    png.extend(chunk(b"IEND", &[]));
    png
}

#[test]
fn a_hair_map_too_large_is_refused_before_decoding() {
    let t = Instant::now();
    let e = groom::hairmap::HairMap::decode(&png_claiming(22_000, 22_000), "bomb.png")
        .unwrap_err()
        .to_string();
    assert!(e.contains("22000 x 22000"), "{e}");
    let e = groom::hairmap::HairMap::decode(&png_claiming(16_000, 16_000), "wide.png")
        .unwrap_err()
        .to_string();
    assert!(e.contains("8192 x 8192"), "{e}");
    // Past every limit in both dimensions: the same size rule, never the decoder's "Memory limit exceeded".
    for side in [40_000, 100_000, 1 << 20, (1u32 << 31) - 1] {
        let e = groom::hairmap::HairMap::decode(&png_claiming(side, side), "huge.png")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("{side} x {side} pixels")) && e.contains("8192 x 8192"),
            "{e}"
        );
    }
    assert!(t.elapsed() < Duration::from_secs(2), "{:?}", t.elapsed());
}

#[test]
fn outputs_that_are_not_regular_files_or_are_inputs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let g = write(dir.path(), "g.ron", &groom_text("    guides: (count: 8),"));
    let before = std::fs::read(&g).unwrap();
    let (gs, d) = (g.to_str().unwrap().to_string(), dir.path());
    let out = d.join("out.guides");
    let fifo = d.join("fifo.guides");
    mkfifo(&fifo);
    let cases: Vec<Vec<String>> = vec![
        vec!["bake".into(), gs.clone(), "-o".into(), gs.clone()],
        vec!["render".into(), gs.clone(), "-o".into(), gs.clone()],
        vec!["export-usd".into(), gs.clone(), "-o".into(), gs.clone()],
        vec![
            "bake".into(),
            gs.clone(),
            "-o".into(),
            out.display().to_string(),
            "--strands".into(),
            out.display().to_string(),
        ],
        vec![
            "render".into(),
            gs.clone(),
            "-o".into(),
            d.join("x.exr").display().to_string(),
            "--png".into(),
            d.join("x.exr").display().to_string(),
        ],
        vec!["bake".into(), gs.clone(), "-o".into(), fifo.display().to_string()],
        vec!["bake".into(), gs.clone(), "-o".into(), d.display().to_string()],
        vec!["bench".into(), "--quick".into(), "--out".into(), gs.clone()],
        vec![
            "bench".into(),
            "--quick".into(),
            "--out".into(),
            d.join("bench").display().to_string(),
            "--tradeoffs".into(),
            fifo.display().to_string(),
        ],
    ];
    let mut cases = cases;
    if cfg!(feature = "view") {
        cases.push(vec![
            "view".into(),
            gs.clone(),
            "--screenshot".into(),
            fifo.display().to_string(),
        ]);
        cases.push(vec!["view".into(), gs.clone(), "--screenshot".into(), gs.clone()]);
    }
    for args in cases {
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let o = comb_within(&a, Duration::from_secs(60));
        assert_eq!(o.status.code(), Some(2), "{a:?}: {}", stderr(&o));
    }
    assert_eq!(std::fs::read(&g).unwrap(), before, "the input is untouched");
    assert!(is_fifo(&fifo), "the FIFO is still a FIFO");
    assert!(!out.exists() && !d.join("x.exr").exists());
}

#[test]
fn a_failed_second_output_leaves_no_first_output_and_no_directory() {
    let dir = tempfile::tempdir().unwrap();
    let g = write(dir.path(), "g.ron", &groom_text("    guides: (count: 8),"));
    std::fs::write(dir.path().join("blocker"), b"a file").unwrap();
    let first = dir.path().join("new/dir/out.guides");
    let second = dir.path().join("blocker/strands.guides");
    let o = comb(&[
        "bake",
        g.to_str().unwrap(),
        "-o",
        first.to_str().unwrap(),
        "--strands",
        second.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!first.exists(), "the first output is not committed");
    assert!(!dir.path().join("new").exists(), "the directory it created is removed");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_stale_temp_file_of_a_killed_run_is_removed_by_the_next_write() {
    let dir = tempfile::tempdir().unwrap();
    let g = write(dir.path(), "g.ron", &groom_text("    guides: (count: 8),"));
    let stale = dir.path().join(".out.guides.4999999.tmp");
    std::fs::write(&stale, vec![0u8; 1 << 20]).unwrap();
    let out = dir.path().join("out.guides");
    let o = comb(&["bake", g.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.exists() && !stale.exists());
}

#[test]
fn sigterm_exits_with_143_and_leaves_no_temp_file() {
    let dir = tempfile::tempdir().unwrap();
    let g = write(
        dir.path(),
        "g.ron",
        &groom_text("    guides: (count: 400),\n    outputs: (width: 1280, height: 720),"),
    );
    let out = dir.path().join("out.exr");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
        .args(["render", g.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    // SAFETY: a plain kill on our child's pid.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let status = child.wait_with_output().unwrap().status;
    assert_eq!(status.code(), Some(143), "{status:?}");
    let temps: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(temps.is_empty(), "{temps:?}");
}

#[test]
fn the_vulkan_driver_gets_a_runtime_dir_when_none_is_set() {
    let dir = tempfile::tempdir().unwrap();
    let g = write(
        dir.path(),
        "g.ron",
        &groom_text("    guides: (count: 4),\n    outputs: (width: 32, height: 24),"),
    );
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
        .args([
            "render",
            g.to_str().unwrap(),
            "-o",
            dir.path().join("o.exr").to_str().unwrap(),
        ])
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("XDG_RUNTIME_DIR"), "{}", stderr(&o));
}

#[test]
fn integers_past_their_range_are_errors_quoting_what_was_typed() {
    for (set, typed) in [
        ("guides.seed=1e300", "1e300"),
        ("guides.seed=42949672951", "42949672951"),
        ("guides.count=4294967296", "4294967296"),
    ] {
        let o = comb(&["check", "--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}");
        assert!(stderr(&o).contains(typed), "{set}: {}", stderr(&o));
    }
    let o = comb(&["render", "-o", "/tmp/never.exr", "--width", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--width"), "{}", stderr(&o));
}

fn open_error(bytes: &[u8]) -> GroomError {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("g.ron");
    std::fs::write(&p, bytes).unwrap();
    match groom::open(Some(&p), &[]) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

#[test]
fn a_byte_order_mark_is_accepted_and_a_bad_byte_is_located() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bom.ron");
    std::fs::write(&p, format!("\u{FEFF}{}", groom_text(""))).unwrap();
    groom::open(Some(&p), &[]).expect("a UTF-8 BOM is not an error");
    let mut bytes = groom_text("    strands: (radius: 0.001),").into_bytes();
    let line3 = bytes.iter().enumerate().filter(|(_, b)| **b == b'\n').nth(1).unwrap().0 + 1;
    bytes.insert(line3 + 4, 0xFF);
    match open_error(&bytes) {
        GroomError::Syntax { line, col, message, .. } => {
            assert_eq!((line, col), (3, 5), "{message}");
            assert!(message.contains("0xFF"), "{message}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn output_layers_are_checked_where_they_are_written() {
    let o = comb(&["check", "--set", "outputs.layers=beauty,peel.99"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("peel.99"), "{}", stderr(&o));
    let text = groom_text("    outputs: (\n        layers: [\"beauty\", \"bogus\"],\n    ),");
    let m = open_error(text.as_bytes()).to_string();
    assert!(m.contains("g.ron:5:") && m.contains("bogus"), "{m}");
}

#[test]
fn compare_refuses_images_with_nan_and_says_read_errors_are_read_errors() {
    let dir = tempfile::tempdir().unwrap();
    let nan = dir.path().join("nan.exr");
    exr::prelude::write_rgba_file(&nan, 4, 4, |x, _| {
        (if x == 1 { f32::NAN } else { 0.5 }, 0.5f32, 0.5f32, 1.0f32)
    })
    .unwrap();
    let ok = dir.path().join("ok.exr");
    exr::prelude::write_rgba_file(&ok, 4, 4, |_, _| (0.5f32, 0.5f32, 0.5f32, 1.0f32)).unwrap();
    let o = comb(&["compare", nan.to_str().unwrap(), ok.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("NaN"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("--layer"), "no --layer was given: {}", stderr(&o));
    let junk = dir.path().join("junk.exr");
    std::fs::write(&junk, b"not an exr").unwrap();
    let o = comb(&["compare", junk.to_str().unwrap(), ok.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("cannot read EXR") && !stderr(&o).contains("encode"),
        "{}",
        stderr(&o)
    );
}

fn baked_with(edit: impl FnOnce(&mut groom::baked::Baked)) -> PathBuf {
    let scene = groom::scene(groom::open(None, &["guides.count=8".into()]).unwrap()).unwrap();
    let mut baked = groom::to_baked(&scene);
    edit(&mut baked);
    let path = std::env::temp_dir().join(format!(
        "comb-hostile-{}-{}.guides",
        std::process::id(),
        baked.guides.count() + baked.groom_ron.len()
    ));
    std::fs::write(&path, groom::baked::encode(&baked)).unwrap();
    path
}

#[test]
fn baked_files_with_nonsense_are_refused_and_name_themselves() {
    type Edit = Box<dyn FnOnce(&mut groom::baked::Baked)>;
    let cases: Vec<(&str, Edit)> = vec![
        ("NaN", Box::new(|b| b.guides.uvs[3].x = f32::NAN)),
        ("normal", Box::new(|b| b.guides.normals[2] = glam::Vec3::ZERO)),
        (
            "no guides",
            Box::new(|b| {
                let g = &mut b.guides;
                g.roots.clear();
                g.normals.clear();
                g.uvs.clear();
                g.lengths.clear();
                g.points.clear();
            }),
        ),
    ];
    for (want, edit) in cases {
        let p = baked_with(edit);
        let e = groom::open(Some(&p), &[])
            .and_then(groom::scene)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        std::fs::remove_file(&p).ok();
        assert!(e.contains(want), "{want}: {e}");
    }
    // An error in the embedded groom names the baked file, not the groom it came from.
    let p = baked_with(|b| b.groom_ron = b.groom_ron.replacen("radius:", "radius: -1.0, _was:", 1));
    let e = groom::open(Some(&p), &[]).map(|_| ()).unwrap_err().to_string();
    std::fs::remove_file(&p).ok();
    assert!(e.contains(&p.display().to_string()), "{e}");
}

#[test]
fn placement_that_cannot_finish_stops_at_once_and_says_how_many_fit() {
    let mut img = image::RgbaImage::new(256, 256);
    img.put_pixel(3, 3, image::Rgba([255, 255, 255, 255]));
    let mut png = Vec::new();
    image::DynamicImage::ImageRgba8(img)
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let map = groom::hairmap::HairMap::decode(&png, "one_pixel.png").unwrap();
    let scene = groom::scene(groom::open(None, &["guides.count=8".into()]).unwrap()).unwrap();
    let t = Instant::now();
    let e = groom::placement::place(&scene.mesh, Some(&map), 1_000_000, 1.0, 1, "big.ron")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("big.ron") && e.contains("will not fit") && e.contains("about"),
        "{e}"
    );
    assert!(t.elapsed() < Duration::from_secs(10), "{:?}", t.elapsed());
}

#[test]
fn work_too_big_for_this_machine_is_refused_before_anything_is_allocated() {
    let t = Instant::now();
    for args in [
        vec!["check", "--set", "guides.count=1000000"],
        vec!["render", "-o", "/tmp/comb-never.exr", "--set", "guides.count=1000000"],
        vec![
            "bake",
            "-o",
            "/tmp/comb-never.guides",
            "--strands",
            "/tmp/comb-never-strands.guides",
            "--set",
            "guides.count=1000000",
        ],
        vec![
            "export-usd",
            "-o",
            "/tmp/comb-never.usda",
            "--strands",
            "--set",
            "guides.count=1000000",
        ],
    ] {
        let o = comb_within(&args, Duration::from_secs(60));
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("guides.count") && stderr(&o).contains("GiB"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    assert!(
        t.elapsed() < Duration::from_secs(60),
        "refused without baking: {:?}",
        t.elapsed()
    );
    assert!(!Path::new("/tmp/comb-never.exr").exists() && !Path::new("/tmp/comb-never.guides").exists());
}

#[test]
fn images_larger_than_the_device_draws_are_refused_with_the_field() {
    let o = comb_within(
        &[
            "render",
            "-o",
            "/tmp/comb-never-big.exr",
            "--set",
            "outputs.width=16384",
            "--set",
            "outputs.height=16384",
            "--set",
            "guides.count=4",
        ],
        Duration::from_secs(120),
    );
    // lavapipe's largest texture is 16384: either the estimate (memory) or the device limit refuses, never a wgpu error.
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("outputs.") || stderr(&o).contains("GiB"),
        "{}",
        stderr(&o)
    );
}

/// Peak resident memory (bytes) of `comb render args --timings`, as comb reports it from its own VmHWM (getrusage on
/// the child would count this test process's memory at the fork too).
fn peak_rss(args: &[&str]) -> u64 {
    let o = comb(&[args, &["--timings"]].concat());
    assert!(o.status.success(), "comb {args:?} failed: {}", stderr(&o));
    let e = stderr(&o);
    let line = e
        .lines()
        .find_map(|l| l.strip_prefix("peak memory: "))
        .unwrap_or_else(|| panic!("no peak memory line: {e}"));
    (line.trim_end_matches(" MiB").parse::<f64>().unwrap() * (1 << 20) as f64) as u64
}

#[test]
fn the_memory_estimate_is_not_below_a_measured_peak() {
    let loaded = groom::open(None, &["guides.count=2000".into()]).unwrap();
    let scalp = groom::scalp_size(loaded.groom()).unwrap();
    let estimate: u64 = comb::render::output::gpu_memory_estimate(&loaded.groom().groom, 2000, false, scalp, None)
        .iter()
        .map(|(_, b)| b)
        .sum();
    let peak = peak_rss(&["render", "-o", "/tmp/comb-estimate.exr", "--set", "guides.count=2000"]);
    std::fs::remove_file("/tmp/comb-estimate.exr").ok();
    eprintln!("estimate {} MiB, measured peak {} MiB", estimate >> 20, peak >> 20);
    assert!(
        estimate as f64 >= 0.9 * peak as f64,
        "estimate {estimate} is below the measured peak {peak}"
    );
    assert!(
        estimate < 3 * peak,
        "estimate {estimate} is far above the measured peak {peak}"
    );
}

#[test]
fn the_exact_peel_composites_as_it_goes_and_still_gives_the_requested_peel_layers() {
    use comb::render::Layer;
    // A budget of one fragment per pixel overflows the lists: the exact peel runs until empty.
    let o = [
        "outputs.width=64",
        "outputs.height=48",
        "guides.count=150",
        "strands.per_guide=6",
        "strands.radius=0.006",
        "shadows.enabled=false",
        "transparency.method=exact",
        "transparency.exact_budget=1",
    ];
    let (f, _) = super::gpu::render(&o, vec![Layer::Beauty, Layer::Peel(0), Layer::Peel(1), Layer::Depth]);
    assert!(f.peel_layers > 2, "{} layers peeled", f.peel_layers);
    let p0 = f.layer(&Layer::Peel(0)).unwrap();
    assert!(p0.iter().any(|v| *v > 0.0), "peel.0 holds the nearest layer");
    // The beauty is the peel layers under-composited over the scalp: it covers at least what peel.0 covers.
    let beauty = f.layer(&Layer::Beauty).unwrap();
    let covered = |img: &[f32]| img.chunks_exact(4).filter(|p| p[3] > 0.0).count();
    assert!(covered(beauty) >= covered(p0));
    assert!(f.layer(&Layer::Depth).unwrap().iter().all(|d| d.is_finite()));
}

#[test]
fn a_groom_named_without_a_folder_resolves_its_assets_in_the_current_directory() {
    // `cd grooms && comb check g.ron`: the groom's folder is the empty path; every asset resolves against `.`.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bytes = gltf(1, |_| {});
    let doc: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    let payload = doc["buffers"][0]["uri"]
        .as_str()
        .unwrap()
        .split_once(";base64,")
        .unwrap()
        .1
        .to_string();
    std::fs::write(d.join("tri.bin"), decode64(&payload)).unwrap();
    std::fs::create_dir(d.join("dir.bin")).unwrap();
    mkfifo(&d.join("pipe.bin"));
    std::fs::write(d.parent().unwrap().join("comb-outside.bin"), decode64(&payload)).ok();
    for (uri, expect) in [
        ("tri.bin", None),
        ("dir.bin", Some("directory")),
        ("pipe.bin", Some("FIFO")),
        ("../comb-outside.bin", Some("leaves the glTF's folder")),
        ("missing.bin", Some("No such file")),
    ] {
        let mesh = gltf(1, |d| d["buffers"][0]["uri"] = json!(uri));
        std::fs::write(d.join("m.gltf"), mesh).unwrap();
        std::fs::copy(super::repo().join("assets/hairmap.png"), d.join("map.png")).unwrap();
        std::fs::write(
            d.join("c.usda"),
            "#usda 1.0\ndef BasisCurves \"hair\" {\n    uniform token type = \"linear\"\n    int[] curveVertexCounts = [2]\n    point3f[] points = [(0.2, 0.2, 0), (0.2, 0.2, 0.5)]\n}\n",
        )
        .unwrap();
        std::fs::write(
            d.join("g.ron"),
            "(version: 1, scalp: (mesh: \"m.gltf\", hair_map: Some(\"map.png\")), guides: (count: 4))",
        )
        .unwrap();
        std::fs::write(
            d.join("imported.ron"),
            "(version: 1, scalp: (mesh: \"m.gltf\", hair_map: None), guides: (source: Some(\"c.usda\")))",
        )
        .unwrap();
        for groom in ["g.ron", "imported.ron"] {
            let t = Instant::now();
            let o = std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
                .args(["check", groom])
                .current_dir(d)
                .output()
                .unwrap();
            let err = stderr(&o);
            assert!(t.elapsed() < Duration::from_secs(20), "{uri}: {:?}", t.elapsed());
            match expect {
                None => assert!(o.status.success(), "{groom}, buffer {uri}: {err}"),
                Some(why) => {
                    assert_eq!(o.status.code(), Some(2), "{groom}, buffer {uri}: {err}");
                    assert!(err.contains(why), "{groom}, buffer {uri}: expected {why:?} in {err}");
                }
            }
        }
    }
    std::fs::remove_file(d.parent().unwrap().join("comb-outside.bin")).ok();
}

#[test]
fn the_memory_estimate_counts_a_scalp_heavy_scene_and_its_closed_test_is_cheap() {
    // 3,000 instances of a 2,000-triangle mesh: 6,000,000 triangles and 18,000,000 vertices, 100 guides.
    let dir = tempfile::tempdir().unwrap();
    let mesh = gltf(2000, |d| {
        let nodes: Vec<serde_json::Value> = (0..3000)
            .map(|i| json!({"mesh": 0, "translation": [(i % 60) as f32 * 1.5, (i / 60) as f32 * 1.5, 0.0]}))
            .collect();
        d["scenes"] = json!([{"nodes": (0..3000).collect::<Vec<_>>()}]);
        d["nodes"] = json!(nodes);
    });
    std::fs::write(dir.path().join("crowd.gltf"), mesh).unwrap();
    let g = write(
        dir.path(),
        "g.ron",
        "(version: 1, scalp: (mesh: \"crowd.gltf\", hair_map: None), guides: (count: 100), outputs: (width: 320, height: 180))",
    );
    let loaded = groom::open(Some(&g), &[]).unwrap();
    let scalp = groom::scalp_size(loaded.groom()).unwrap();
    assert_eq!((scalp.triangles, scalp.vertices), (6_000_000, 18_000_000));
    let parts = comb::render::output::gpu_memory_estimate(&loaded.groom().groom, 100, false, scalp, None);
    let estimate: u64 = parts.iter().map(|(_, b)| b).sum();
    let (largest, _) = parts.iter().max_by_key(|(_, b)| *b).unwrap();
    assert!(largest.starts_with("scalp"), "the scalp dominates: {parts:?}");
    let out = dir.path().join("crowd.exr");
    let t = Instant::now();
    let peak = peak_rss(&["render", g.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    eprintln!(
        "scalp-heavy: estimate {} MiB, measured peak {} MiB, render {:?}",
        estimate >> 20,
        peak >> 20,
        t.elapsed()
    );
    assert!(
        estimate as f64 >= 0.9 * peak as f64 && estimate < 3 * peak,
        "estimate {estimate} against the measured peak {peak}"
    );
    // `comb check` prints the scalp's share.
    let o = comb(&["check", g.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("scalp mesh"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

#[test]
fn the_closed_mesh_test_is_linear_and_agrees_with_the_definition() {
    use comb::render::scene::closed_winding;
    use glam::Vec3;
    // A closed octahedron, both windings, and open or inconsistent versions of it.
    let p = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    let out: Vec<u32> = vec![0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5];
    assert_eq!(closed_winding(&p, &out), Some(true));
    let flipped: Vec<u32> = out.chunks(3).flat_map(|t| [t[0], t[2], t[1]]).collect();
    assert_eq!(closed_winding(&p, &flipped), Some(false));
    assert_eq!(closed_winding(&p, &out[..21]), None, "one face missing");
    let mut one_flipped = out.clone();
    one_flipped.swap(1, 2);
    assert_eq!(closed_winding(&p, &one_flipped), None, "one face the other way");
    let doubled: Vec<u32> = out.iter().chain(&out).copied().collect();
    assert_eq!(closed_winding(&p, &doubled), None, "every edge twice");
    // 2,000,000 triangles: well under a second a million in a release build.
    let n = 1000u32;
    let grid: Vec<Vec3> = (0..=n)
        .flat_map(|y| (0..=n).map(move |x| Vec3::new(x as f32, y as f32, 0.0)))
        .collect();
    let mut idx = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let a = y * (n + 1) + x;
            idx.extend([a, a + 1, a + n + 1, a + 1, a + n + 2, a + n + 1]);
        }
    }
    let t = Instant::now();
    assert_eq!(closed_winding(&grid, &idx), None, "a grid is open");
    // A guard against quadratic work (hours at this size), not a timing: a debug build on a loaded 2-core machine took 33 s.
    assert!(t.elapsed() < Duration::from_secs(180), "{:?}", t.elapsed());
}

#[test]
fn a_git_lfs_pointer_in_place_of_a_mesh_or_hair_map_is_named_as_one() {
    let dir = tempfile::tempdir().unwrap();
    let pointer = "version https://git-lfs.github.com/spec/v1\noid sha256:abc123\nsize 4096\n";
    std::fs::write(dir.path().join("head.glb"), pointer).unwrap();
    std::fs::write(dir.path().join("map.png"), pointer).unwrap();
    std::fs::copy(super::repo().join("assets/hairmap.png"), dir.path().join("good.png")).unwrap();
    std::fs::copy(super::repo().join("assets/sphere.glb"), dir.path().join("good.glb")).unwrap();
    for (mesh, map, field) in [("head.glb", "good.png", "head.glb"), ("good.glb", "map.png", "map.png")] {
        let g = write(
            dir.path(),
            "g.ron",
            &format!("(version: 1, scalp: (mesh: \"{mesh}\", hair_map: Some(\"{map}\")))"),
        );
        let o = comb(&["check", g.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.contains(field)
                && err.contains("Git LFS pointer (oid sha256:abc123, 4096 bytes)")
                && err.contains("git lfs pull"),
            "{err}"
        );
    }
}

#[test]
fn a_scalp_texture_that_is_not_an_image_a_fifo_or_outside_the_folder_is_a_clear_error() {
    let textured = |uri: &str| {
        let uri = uri.to_string();
        gltf(2, move |doc| {
            doc["meshes"][0]["primitives"][0]["material"] = json!(0);
            doc["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
            doc["textures"] = json!([{"source": 0}]);
            doc["images"] = json!([{ "uri": uri }]);
        })
    };
    let dir = tempfile::tempdir().unwrap();
    // Not a PNG or JPEG (a data URI of text).
    let e = mesh_error(&textured("data:image/png;base64,aGVsbG8gd29ybGQ="), None);
    assert!(
        e.contains("image 0 cannot be decoded") && e.contains("scalp.use_material"),
        "{e}"
    );
    // A FIFO beside the glTF: refused without blocking.
    let fifo = dir.path().join("t.png");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let e = mesh_error(&textured("t.png"), Some(dir.path()));
    assert!(
        e.contains("image 0 (`t.png`)") && e.contains("not a regular file"),
        "{e}"
    );
    // A file outside the glTF's folder.
    let inner = dir.path().join("inner");
    std::fs::create_dir(&inner).unwrap();
    std::fs::write(dir.path().join("outside.png"), b"not read").unwrap();
    let e = mesh_error(&textured("../outside.png"), Some(&inner));
    assert!(e.contains("leaves the glTF's folder"), "{e}");
    // Materials not read: the same file loads and takes scalp.color.
    let m = mesh::load_gltf_with(&textured("t.png"), "t.gltf", Some(dir.path()), false).unwrap();
    assert!(m.texture.is_none() && m.base_color.iter().all(|f| f.w == 0.0));
}
