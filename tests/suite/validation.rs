//! Every validation path: syntax, types, unknown fields, ranges, NaN, versions, missing and bad assets, overrides.

use super::{groom_text, write};
use comb::groom::{self, load, GroomError};

fn load_err(text: &str) -> GroomError {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "g.ron", text);
    match groom::open(Some(&path), &[]).and_then(groom::scene) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

fn message(text: &str) -> String {
    load_err(text).to_string()
}

#[test]
fn syntax_errors_carry_file_line_and_column() {
    let m = message("(\n    version: 1,\n    strands: (radius: 0.1\n)\n");
    assert!(m.contains("g.ron:"), "{m}");
    assert!(
        matches!(
            load_err("(\n  version: 1,\n  strands: (radius: 0.1\n)\n"),
            GroomError::Syntax { line: 4.., .. }
        ),
        "{m}"
    );
}

#[test]
fn type_errors_carry_the_location() {
    match load_err("(\n    version: 1,\n    strands: (per_guide: \"many\"),\n)") {
        GroomError::Syntax { line, col, .. } => assert_eq!((line, col), (3, 26), "points at the bad value"),
        e => panic!("{e}"),
    }
    let m = message("(\n    version: 1,\n    strands: (per_guide: -3),\n)");
    assert!(m.contains(":3:"), "{m}");
}

#[test]
fn unknown_fields_suggest_the_nearest_name() {
    let m = message("(\n    version: 1,\n    strands: (\n        radus: 0.1,\n    ),\n)");
    assert!(m.contains(":4:"), "{m}");
    assert!(m.contains("unknown field `radus`"), "{m}");
    assert!(m.contains("did you mean `radius`"), "{m}");
    let m = message("(version: 1, strnds: ())");
    assert!(m.contains("did you mean `strands`"), "{m}");
    let m = message("(version: 1, shading: (model: marschner))");
    assert!(m.contains("did you mean `seed_marschner`"), "{m}");
}

#[test]
fn out_of_range_names_path_value_range_and_line() {
    let m = message(&groom_text("    strands: (\n        vertices: 99,\n    ),"));
    assert!(m.contains("strands.vertices = 99"), "{m}");
    assert!(m.contains("2 ..= 64"), "{m}");
    assert!(m.contains("g.ron:5:"), "{m}");
    let m = message(&groom_text("    light: (position: (0, 0, 20000)),"));
    assert!(m.contains("light.position = (0, 0, 20000)"), "{m}");
}

#[test]
fn crowd_placements_out_of_range_name_the_entry_and_line() {
    // The second entry's scale; the first leaves it out, so its line is found through the list.
    let m = message(&groom_text(
        "    crowd: (instances: [(translate: (1, 0, 0)), (scale: 1e9)]),",
    ));
    assert!(m.contains("crowd.instances[1].scale"), "{m}");
    assert!(m.contains("0.001 ..= 1000"), "{m}");
    assert!(m.contains("g.ron:4:"), "{m}");
    let m = message(&groom_text("    crowd: (instances: [(rotate: (0, inf, 0))]),"));
    assert!(m.contains("crowd.instances[0].rotate"), "{m}");
}

#[test]
fn nan_and_infinities_are_rejected() {
    for v in ["NaN", "inf", "-inf"] {
        let m = message(&groom_text(&format!("    strands: (radius: {v}),")));
        assert!(
            m.contains("strands.radius") && m.contains("not a finite number"),
            "{v}: {m}"
        );
    }
}

#[test]
fn cross_field_rules() {
    let m = message(&groom_text("    camera: (near: 10.0, far: 1.0),"));
    assert!(m.contains("camera.near") && m.contains("less than far"), "{m}");
}

#[test]
fn version_is_checked() {
    let m = message("(version: 7)");
    assert!(m.contains("version 7 is not supported"), "{m}");
    let m = message("(strands: ())");
    assert!(m.contains("version"), "missing version must be an error: {m}");
}

#[test]
fn missing_files_name_the_path() {
    let m = message("(version: 1, scalp: (mesh: \"no/such/mesh.glb\"))");
    assert!(m.contains("no/such/mesh.glb") && m.contains("scalp.mesh"), "{m}");
    let m = message(&format!(
        "(version: 1, scalp: (mesh: \"{}\", hair_map: \"missing.png\"))",
        super::repo().join("assets/sphere.glb").display()
    ));
    assert!(m.contains("missing.png") && m.contains("scalp.hair_map"), "{m}");
    let err = groom::open(Some(std::path::Path::new("/no/such/groom.ron")), &[]).unwrap_err();
    assert!(err.to_string().contains("/no/such/groom.ron"));
}

#[test]
fn a_corrupt_mesh_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "junk.glb", "this is not a gltf file");
    let g = write(
        dir.path(),
        "g.ron",
        "(version: 1, scalp: (mesh: \"junk.glb\", hair_map: None))",
    );
    let m = groom::open(Some(&g), &[])
        .and_then(groom::scene)
        .unwrap_err()
        .to_string();
    assert!(m.contains("junk.glb") && m.contains("glTF"), "{m}");
}

/// A one-primitive .gltf with an embedded base64 buffer: 3 vertices (+ optional UVs), `mode`.
fn tiny_gltf(mode: u32, with_uv: bool) -> String {
    use std::fmt::Write;
    let positions: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let uvs: [f32; 6] = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
    let mut bytes: Vec<u8> = bytemuck::cast_slice(&positions).to_vec();
    if with_uv {
        bytes.extend_from_slice(bytemuck::cast_slice(&uvs));
    }
    let b64 = base64(&bytes);
    let mut attrs = String::from("\"POSITION\": 0");
    let mut accessors = String::from(
        r#"{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]}"#,
    );
    let mut views = String::from(r#"{"buffer": 0, "byteOffset": 0, "byteLength": 36}"#);
    if with_uv {
        attrs += ", \"TEXCOORD_0\": 1";
        accessors += r#", {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}"#;
        views += r#", {"buffer": 0, "byteOffset": 36, "byteLength": 24}"#;
    }
    let mut s = String::new();
    let _ = write!(
        s,
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
"meshes": [{{"primitives": [{{"attributes": {{{attrs}}}, "mode": {mode}}}]}}],
"accessors": [{accessors}], "bufferViews": [{views}],
"buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#,
        bytes.len()
    );
    s
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |acc, (i, b)| acc | (*b as u32) << (16 - 8 * i));
        for i in 0..4 {
            out.push(if i <= chunk.len() {
                A[(n >> (18 - 6 * i) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    out
}

#[test]
fn a_gltf_triangle_loads_and_grows_hair() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "tri.gltf", &tiny_gltf(4, true));
    let g = write(
        dir.path(),
        "g.ron",
        "(version: 1, scalp: (mesh: \"tri.gltf\", hair_map: None), guides: (count: 50))",
    );
    let scene = groom::open(Some(&g), &[]).and_then(groom::scene).unwrap();
    assert_eq!(scene.mesh.triangle_count(), 1);
    assert_eq!(scene.guides.count(), 50);
    for p in &scene.guides.roots {
        assert!(
            p.z.abs() < 1e-6 && p.x >= -1e-6 && p.y >= -1e-6 && p.x + p.y <= 1.0 + 1e-6,
            "{p}"
        );
    }
}

#[test]
fn non_triangle_primitives_and_missing_uvs_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "lines.gltf", &tiny_gltf(1, true));
    write(dir.path(), "nouv.gltf", &tiny_gltf(4, false));
    for (file, expect) in [("lines.gltf", "triangle list"), ("nouv.gltf", "TEXCOORD_0")] {
        let g = write(
            dir.path(),
            "g.ron",
            &format!("(version: 1, scalp: (mesh: \"{file}\", hair_map: None))"),
        );
        let m = groom::open(Some(&g), &[])
            .and_then(groom::scene)
            .unwrap_err()
            .to_string();
        assert!(m.contains(file) && m.contains(expect), "{m}");
    }
}

#[test]
fn an_all_transparent_hair_map_is_an_error_not_a_hang() {
    let dir = tempfile::tempdir().unwrap();
    image::RgbaImage::from_pixel(16, 16, image::Rgba([255, 255, 255, 3]))
        .save(dir.path().join("empty.png"))
        .unwrap();
    let g = write(
        dir.path(),
        "g.ron",
        &format!(
            "(version: 1, scalp: (mesh: \"{}\", hair_map: \"empty.png\"))",
            super::repo().join("assets/sphere.glb").display()
        ),
    );
    let m = groom::open(Some(&g), &[])
        .and_then(groom::scene)
        .unwrap_err()
        .to_string();
    assert!(m.contains("empty.png") && m.contains("grows no hair"), "{m}");
}

#[test]
fn a_nearly_empty_hair_map_stops_after_bounded_attempts() {
    // One opaque texel in 512 x 512: bilinear sampling almost never reaches 0.05.
    let dir = tempfile::tempdir().unwrap();
    let mut img = image::RgbaImage::from_pixel(512, 512, image::Rgba([0, 0, 0, 0]));
    img.put_pixel(3, 500, image::Rgba([0, 0, 0, 14]));
    img.save(dir.path().join("sparse.png")).unwrap();
    let g = write(
        dir.path(),
        "g.ron",
        &format!(
            "(version: 1, guides: (count: 100), scalp: (mesh: \"{}\", hair_map: \"sparse.png\"))",
            super::repo().join("assets/sphere.glb").display()
        ),
    );
    let m = groom::open(Some(&g), &[])
        .and_then(groom::scene)
        .unwrap_err()
        .to_string();
    assert!(m.contains("placed only") && m.contains("attempts"), "{m}");
}

#[test]
fn override_errors_name_the_argument() {
    let cases = [
        ("strands.radius=5", "out of range"),
        ("strands.radius=abc", "not a number"),
        ("strands.radiu=0.1", "did you mean `strands.radius`"),
        ("strands.per_guide=2.5", "integer"),
        ("light.position=(1,2)", "3 number"),
        ("shading.model=phong", "allowed: kajiya_kay"),
        ("strands.radius", "PATH=VALUE"),
        ("strands.opacity=nan", "not a finite number"),
    ];
    for (arg, expect) in cases {
        let m = load::load_default(&[arg.to_string()]).unwrap_err().to_string();
        assert!(m.contains(expect), "{arg}: {m}");
        assert!(m.contains("--set"), "{arg}: {m}");
    }
}

#[test]
fn hostile_text_never_panics() {
    let samples = [
        "",
        "(",
        ")",
        "(version: 1, strands: (((((((",
        "\u{0}\u{1}",
        "(version: 99999999999999999999)",
        "[1, 2, 3]",
        "(version: 1, strands: (vertices: 1e400))",
    ];
    for s in samples {
        assert!(
            load::parse(s, "x").is_err() || load::load_text(s, load::Origin::Embedded, &[]).is_err(),
            "{s:?} was accepted"
        );
    }
}

#[test]
fn range_ends_written_as_decimals_are_inside_the_range() {
    // 1e-4 and 0.1 are not exact in f32: the ends of every range must still be accepted.
    for arg in [
        "camera.distance=0.0001",
        "strands.radius=0.1",
        "strands.max_length=0.01",
        "camera.pitch=-89.9",
        "camera.near=0.000001",
    ] {
        load::load_default(&[arg.to_string()]).unwrap_or_else(|e| panic!("{arg}: {e}"));
    }
    let m = load::load_default(&["strands.radius=0.10001".to_string()])
        .unwrap_err()
        .to_string();
    assert!(m.contains("strands.radius = 0.10001 is out of range"), "{m}");
}

#[test]
fn shadows_map_size_is_a_number_or_auto() {
    use comb::groom::schema::MapSize;
    let size = |o: &[&str]| {
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        load::load_default(&o).unwrap().groom.shadows.map_size
    };
    assert_eq!(size(&[]), MapSize::Fixed(1024), "the default");
    assert_eq!(size(&["shadows.map_size=auto"]), MapSize::Auto);
    assert_eq!(
        size(&["shadows.map_size=auto", "shadows.map_size=512"]),
        MapSize::Fixed(512)
    );
    // In a file, both spellings; written back, auto stays a bare word and reads back.
    let dir = tempfile::tempdir().unwrap();
    for (text, want) in [("auto", MapSize::Auto), ("2048", MapSize::Fixed(2048))] {
        let path = write(
            dir.path(),
            "g.ron",
            &groom_text(&format!("    shadows: (map_size: {text}),")),
        );
        let loaded = groom::open(Some(&path), &[]).unwrap();
        let g = &loaded.groom().groom;
        assert_eq!(g.shadows.map_size, want, "{text}");
        let again = load::to_ron(g);
        assert!(again.contains(&format!("map_size: {text}")), "{again}");
    }
    // Anything else is a located error naming the field and what it takes.
    let m = message(&groom_text("    shadows: (map_size: big),"));
    assert!(m.contains("g.ron:4:") && m.contains("auto"), "{m}");
    let m = message(&groom_text("    shadows: (map_size: 9000),"));
    assert!(
        m.contains("shadows.map_size = 9000") && m.contains("16 ..= 8192"),
        "{m}"
    );
    for (arg, expect) in [
        ("shadows.map_size=big", "not a number"),
        ("shadows.map_size=8", "out of range"),
        ("shadows.map_size=100.5", "integer"),
    ] {
        let m = load::load_default(&[arg.to_string()]).unwrap_err().to_string();
        assert!(m.contains(expect) && m.contains("--set"), "{arg}: {m}");
    }
}
