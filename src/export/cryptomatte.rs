//! Cryptomatte: a deep image's samples with a name per sample (guide, group or strand; "scalp") in; per-pixel IDs ranked by coverage as EXR parts, with the header metadata (name, hash, conversion, manifest) of the open Cryptomatte specification (Psyop, v1.2) out.
//!
//! An ID is MurmurHash3_x86_32 of the name (seed 0) with its exponent bits nudged off 0 and 255 so the float it is
//! stored as is finite and normal; channel set `{layer}NN` holds ranks 2NN and 2NN + 1 as (ID, coverage, ID,
//! coverage). A sample's coverage is what it shows of the pixel: its alpha times the transmittance in front of it, so
//! a pixel's coverages sum to its alpha (the scalp's included) when every ID fits the ranks.

use super::deep::DeepImage;
use super::exr::{Attr, Part};
use std::collections::HashMap;

/// MurmurHash3_x86_32 of `bytes` with seed 0.
pub fn murmur3_32(bytes: &[u8]) -> u32 {
    let (c1, c2) = (0xcc9e_2d51u32, 0x1b87_3593u32);
    let mut h = 0u32;
    let blocks = bytes.chunks_exact(4);
    let tail = blocks.remainder();
    for b in blocks {
        let mut k = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        k = k.wrapping_mul(c1).rotate_left(15).wrapping_mul(c2);
        h ^= k;
        h = h.rotate_left(13).wrapping_mul(5).wrapping_add(0xe654_6b64);
    }
    let mut k = 0u32;
    for (i, &b) in tail.iter().enumerate() {
        k |= (b as u32) << (8 * i);
    }
    if !tail.is_empty() {
        h ^= k.wrapping_mul(c1).rotate_left(15).wrapping_mul(c2);
    }
    h ^= bytes.len() as u32;
    h ^= h >> 16;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^ (h >> 16)
}

/// The ID bits of a name: its hash with the exponent kept off 0 and 255 (no denormal, infinite or NaN float).
pub fn id_bits(name: &str) -> u32 {
    let h = murmur3_32(name.as_bytes());
    let exponent = (h >> 23) & 0xff;
    if exponent == 0 || exponent == 255 {
        h ^ (1 << 23)
    } else {
        h
    }
}

/// A layer's key in the metadata: the first 7 hex digits of its name's hash.
pub fn layer_key(layer: &str) -> String {
    format!("{:08x}", murmur3_32(layer.as_bytes()))[..7].to_string()
}

/// One Cryptomatte layer of a frame.
#[derive(Clone, Debug)]
pub struct Matte {
    /// The part, named after the layer, with every channel set and the `cryptomatte/<key>/...` attributes in its header.
    pub part: Part,
    /// Ranks written.
    pub ranks: usize,
    /// Pixels whose IDs did not all fit the ranks, and the most coverage one of them lost.
    pub truncated: (usize, f32),
}

/// IDs past this many are left out of the manifest (a compositor still picks by clicking; names need the manifest).
pub const MAX_MANIFEST: usize = 100_000;

/// The Cryptomatte layer `layer` of a deep image whose sample i is named `names[name_of[i]]`, with at most `max_ranks`
/// ranks (a frame writes as many as its most crowded pixel needs, rounded up to even).
pub fn matte(
    layer: &str,
    deep: &DeepImage,
    names: &[String],
    name_of: impl Fn(u32) -> usize,
    max_ranks: usize,
) -> Matte {
    let pixels = deep.offsets.len().saturating_sub(1);
    let ids: Vec<f32> = names.iter().map(|n| f32::from_bits(id_bits(n))).collect();
    // Per pixel: (name index, coverage) summed per name, ranked by coverage (ties: by ID bits, for stable files).
    let mut ranked: Vec<Vec<(usize, f32)>> = Vec::with_capacity(pixels);
    let mut used = vec![false; names.len()];
    let mut cover: HashMap<usize, f32> = HashMap::new();
    for p in 0..pixels {
        cover.clear();
        let mut transmit = 1.0f32;
        for i in deep.pixel(p) {
            let a = deep.rgba[i][3];
            *cover.entry(name_of(deep.strand[i])).or_insert(0.0) += transmit * a;
            transmit *= 1.0 - a;
        }
        let mut list: Vec<(usize, f32)> = cover.iter().map(|(&n, &c)| (n, c)).filter(|&(_, c)| c > 0.0).collect();
        list.sort_by(|a, b| b.1.total_cmp(&a.1).then(ids[a.0].to_bits().cmp(&ids[b.0].to_bits())));
        for &(n, _) in &list {
            used[n] = true;
        }
        ranked.push(list);
    }
    let needed = ranked.iter().map(Vec::len).max().unwrap_or(0);
    let ranks = needed.clamp(2, max_ranks.max(2)).div_ceil(2) * 2;
    let mut truncated = (0usize, 0.0f32);
    let sets = ranks / 2;
    let mut channels: Vec<(String, Vec<f32>)> = Vec::with_capacity(4 * sets);
    for set in 0..sets {
        for (c, letter) in ["R", "G", "B", "A"].iter().enumerate() {
            let rank = 2 * set + c / 2;
            let values = ranked
                .iter()
                .map(|list| {
                    list.get(rank)
                        .map_or(0.0, |&(n, cov)| if c % 2 == 0 { ids[n] } else { cov })
                })
                .collect();
            channels.push((format!("{layer}{set:02}.{letter}"), values));
        }
    }
    for list in &ranked {
        if list.len() > ranks {
            truncated.0 += 1;
            truncated.1 = truncated.1.max(list[ranks..].iter().map(|x| x.1).sum());
        }
    }
    let key = layer_key(layer);
    let mut metadata = vec![
        (format!("cryptomatte/{key}/name"), Attr::Text(layer.to_string())),
        (format!("cryptomatte/{key}/hash"), Attr::Text("MurmurHash3_32".into())),
        (
            format!("cryptomatte/{key}/conversion"),
            Attr::Text("uint32_to_float32".into()),
        ),
    ];
    let present: Vec<usize> = (0..names.len()).filter(|&n| used[n]).collect();
    if present.len() <= MAX_MANIFEST {
        let entries: Vec<String> = present
            .iter()
            .map(|&n| {
                format!(
                    "{}:\"{:08x}\"",
                    serde_json::Value::String(names[n].clone()),
                    ids[n].to_bits()
                )
            })
            .collect();
        metadata.push((
            format!("cryptomatte/{key}/manifest"),
            Attr::Text(format!("{{{}}}", entries.join(","))),
        ));
    }
    let part = Part {
        name: layer.to_string(),
        width: deep.width,
        height: deep.height,
        channels,
        half: false,
        metadata: super::exr::Metadata(metadata),
    };
    Matte { part, ranks, truncated }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::deep::{Sample, SCALP};

    #[test]
    fn murmur3_matches_the_reference_vectors() {
        // Published MurmurHash3_x86_32 values (seed 0).
        assert_eq!(murmur3_32(b""), 0);
        assert_eq!(murmur3_32(b"hello"), 0x248b_fa47);
        assert_eq!(murmur3_32(b"The quick brown fox jumps over the lazy dog"), 0x2e4f_f723);
        for i in 0..20_000 {
            let f = f32::from_bits(id_bits(&format!("strand_{i}")));
            assert!(f.is_finite() && (f == 0.0 || f.is_normal()), "strand_{i}: {f}");
        }
    }

    #[test]
    fn coverage_sums_to_alpha_and_ranks_fit_the_crowded_pixel() {
        let mut deep = DeepImage::with_capacity(1, 1, 3);
        deep.push_pixel(&[
            Sample {
                z: 1.0,
                rgba: [0.1, 0.1, 0.1, 0.5],
                strand: 0,
            },
            Sample {
                z: 2.0,
                rgba: [0.1, 0.1, 0.1, 0.5],
                strand: 1,
            },
            Sample {
                z: 3.0,
                rgba: [0.2, 0.2, 0.2, 1.0],
                strand: SCALP,
            },
        ]);
        let names = vec!["guide_0".to_string(), "guide_1".to_string(), "scalp".to_string()];
        let m = matte(
            "crypto_guide",
            &deep,
            &names,
            |s| if s == SCALP { 2 } else { s as usize },
            16,
        );
        assert_eq!(m.ranks, 4);
        let cov: f32 = m
            .part
            .channels
            .iter()
            .filter(|(n, _)| n.ends_with(".G") || n.ends_with(".A"))
            .map(|(_, v)| v[0])
            .sum();
        assert!((cov - deep.flatten()[3]).abs() < 1e-6, "{cov}");
        assert_eq!(
            m.part.channels[0].1[0].to_bits(),
            id_bits("guide_0"),
            "rank 0 is the front strand (coverage 0.5)"
        );
        assert!(m
            .part
            .metadata
            .0
            .iter()
            .any(|(k, v)| k.ends_with("/manifest") && matches!(v, Attr::Text(t) if t.contains("\"scalp\""))));
    }
}
