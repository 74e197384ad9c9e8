//! Baked guide files: determinism, round trip, and truncated, corrupt or hostile files.

use comb::groom::{self, baked, load};

fn default_scene() -> groom::Scene {
    groom::bake(load::load_default(&[]).unwrap()).unwrap()
}

#[test]
fn two_bakes_are_byte_identical() {
    let a = baked::encode(&groom::to_baked(&default_scene()));
    let b = baked::encode(&groom::to_baked(&default_scene()));
    assert_eq!(a, b);
    assert_eq!(&a[..8], b"COMBGDS\0");
}

#[test]
fn round_trip_through_a_file() {
    let scene = default_scene();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("h.guides");
    comb::export::atomic::write_atomic(&path, &baked::encode(&groom::to_baked(&scene))).unwrap();
    let back = baked::read(&path).unwrap();
    assert_eq!(back.guides, scene.guides);
    assert_eq!(load::parse(&back.groom_ron, "baked").unwrap(), scene.loaded.groom);
    // A baked file opens as an input like a groom does, and keeps its guides.
    match groom::open(Some(&path), &[]).unwrap() {
        groom::Input::Baked(g, guides) => {
            assert_eq!(*guides, scene.guides);
            assert_eq!(g.groom, scene.loaded.groom);
        }
        other => panic!("opened as {other:?}"),
    }
    // Overrides that change the guides re-bake; others keep the baked guides.
    assert!(matches!(
        groom::open(Some(&path), &["guides.count=10".into()]).unwrap(),
        groom::Input::Groom(_)
    ));
    assert!(matches!(
        groom::open(Some(&path), &["strands.radius=0.01".into()]).unwrap(),
        groom::Input::Baked(..)
    ));
}

#[test]
fn truncated_and_corrupt_files_are_errors() {
    let bytes = baked::encode(&groom::to_baked(&default_scene()));
    for cut in [0, 7, 8, 40, 63, 64, 65, bytes.len() / 2, bytes.len() - 1] {
        let e = baked::decode(&bytes[..cut], "cut").unwrap_err().to_string();
        assert!(e.contains("not a valid baked guide file"), "{cut}: {e}");
    }
    let mut flipped = bytes.clone();
    let at = bytes.len() - 5;
    flipped[at] ^= 0x40;
    assert!(baked::decode(&flipped, "f")
        .unwrap_err()
        .to_string()
        .contains("checksum"));
    let mut magic = bytes.clone();
    magic[0] = b'X';
    assert!(baked::decode(&magic, "m").unwrap_err().to_string().contains("magic"));
    let mut version = bytes.clone();
    version[8] = 9;
    assert!(baked::decode(&version, "v")
        .unwrap_err()
        .to_string()
        .contains("version 9"));
}

#[test]
fn hostile_counts_are_rejected_before_allocating() {
    let mut bytes = baked::encode(&groom::to_baked(&default_scene()));
    bytes[12..16].copy_from_slice(&u32::MAX.to_le_bytes()); // 4 billion guides
    let e = baked::decode(&bytes, "h").unwrap_err().to_string();
    assert!(e.contains("truncated or corrupt"), "{e}");
    bytes[16..20].copy_from_slice(&1000u32.to_le_bytes());
    assert!(baked::decode(&bytes, "h")
        .unwrap_err()
        .to_string()
        .contains("control points"));
    let mut text = baked::encode(&groom::to_baked(&default_scene()));
    text[20..24].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(baked::decode(&text, "t").is_err());
    // Through the file reader too (the header is checked against the file size first).
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hostile.guides");
    std::fs::write(&path, &bytes).unwrap();
    assert!(baked::read(&path).is_err());
    assert!(groom::open(Some(&path), &[]).is_err());
}

#[test]
fn random_garbage_never_panics() {
    let mut state = 0x1234_5678u32;
    for len in [0usize, 1, 63, 64, 65, 100, 1000] {
        for _ in 0..50 {
            let mut bytes: Vec<u8> = (0..len)
                .map(|_| {
                    state = comb::groom::rng::pcg_hash(state);
                    state as u8
                })
                .collect();
            if len >= 8 {
                bytes[..8].copy_from_slice(&baked::MAGIC);
            }
            if len >= 12 {
                bytes[8..12].copy_from_slice(&1u32.to_le_bytes());
            }
            let _ = baked::decode(&bytes, "garbage");
        }
    }
}

#[test]
fn a_view_borrows_the_arrays_in_place() {
    let scene = default_scene();
    let bytes = baked::encode(&groom::to_baked(&scene));
    let view = baked::view(&bytes, "v").unwrap();
    assert_eq!(view.points, &scene.guides.points[..]);
    let start = bytes.as_ptr() as usize;
    let end = start + bytes.len();
    assert!(
        (start..end).contains(&(view.points.as_ptr() as usize)),
        "points are borrowed from the file bytes, not copied"
    );
    // A misaligned copy of the bytes still decodes (through an aligned copy).
    let mut shifted = vec![0u8; bytes.len() + 1];
    shifted[1..].copy_from_slice(&bytes);
    assert_eq!(baked::decode(&shifted[1..], "s").unwrap().guides, scene.guides);
}
