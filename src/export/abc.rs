//! Alembic export: curves (guides or strands) in; an Ogawa `.abc` archive with one ICurves object (`/Groom/guides` or `/Groom/strands`) out, laid out as AbcCoreOgawa writes it so Alembic 1.8 readers (Blender, Houdini, Maya, Unreal) open it.
//!
//! What is written, one sample at time 0 (the default time sampling): `P` (float points,
//! comb's Y-up metres as they are), `nVertices`, `curveBasisAndType`, `.selfBnds`, `width`
//! (per vertex, 2 x radius, tapering as comb draws them), the root UV as `uv` (uniform, v
//! flipped to Alembic's bottom-left origin), and in `.arbGeomParams` Unreal's groom
//! attributes at uniform scope: `groom_guide`, `groom_group_id`, `groom_root_uv`,
//! `groom_color` (linear RGB) and, in blend mode, `groom_closest_guides` and
//! `groom_guide_weights` (3 per curve). Guides are cubic Catmull-Rom (nonperiodic; every
//! curve reaches its root and tip, as comb's guides and Blender's Catmull-Rom do: Alembic
//! has no pinned wrap), strands are linear (what comb draws between strand vertices).
//!
//! The layout (see `groom/import/ogawa.rs` for how it is read): groups are written after
//! their children, so every reference points backwards; every sample's data starts with
//! its 16-byte MurmurHash3 (x64, 128-bit) digest, as Alembic keys its samples. The 32
//! bytes after each object's child headers hold comb's own digests of its properties and
//! children (Alembic's use SpookyHash; readers only compare them).

use super::usd::Curves;

const DATA: u64 = 1 << 63;
/// The Alembic library version whose layout this follows (1.8.12); readers require >= 9999.
const LIBRARY_VERSION: i32 = 10812;

/// How the curves' vertices define them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveKind {
    /// Cubic Catmull-Rom through every vertex (comb's guides).
    CatmullRom,
    /// Straight segments (comb's strands).
    Linear,
}

/// Archive metadata and naming.
#[derive(Clone, Debug)]
pub struct ArchiveInfo {
    /// The curves object's name under `/Groom`.
    pub object_name: String,
    /// The curves' basis.
    pub kind: CurveKind,
    /// Free text written as the archive's `_ai_Description`.
    pub description: String,
}

/// MurmurHash3 x64 128 of `data` (seed 0), as Alembic keys array samples.
pub fn murmur3_x64_128(data: &[u8]) -> [u8; 16] {
    const C1: u64 = 0x87c3_7b91_1142_53d5;
    const C2: u64 = 0x4cf5_ad43_2745_937f;
    let (mut h1, mut h2) = (0u64, 0u64);
    let mix1 = |k: u64| k.wrapping_mul(C1).rotate_left(31).wrapping_mul(C2);
    let mix2 = |k: u64| k.wrapping_mul(C2).rotate_left(33).wrapping_mul(C1);
    let blocks = data.chunks_exact(16);
    let tail = blocks.remainder();
    for b in blocks {
        let k1 = u64::from_le_bytes(b[..8].try_into().unwrap_or_default());
        let k2 = u64::from_le_bytes(b[8..].try_into().unwrap_or_default());
        h1 ^= mix1(k1);
        h1 = h1
            .rotate_left(27)
            .wrapping_add(h2)
            .wrapping_mul(5)
            .wrapping_add(0x52dc_e729);
        h2 ^= mix2(k2);
        h2 = h2
            .rotate_left(31)
            .wrapping_add(h1)
            .wrapping_mul(5)
            .wrapping_add(0x3849_5ab5);
    }
    let (mut k1, mut k2) = (0u64, 0u64);
    for (i, &b) in tail.iter().enumerate() {
        if i < 8 {
            k1 |= (b as u64) << (8 * i);
        } else {
            k2 |= (b as u64) << (8 * (i - 8));
        }
    }
    if tail.len() > 8 {
        h2 ^= mix2(k2);
    }
    if !tail.is_empty() {
        h1 ^= mix1(k1);
    }
    let len = data.len() as u64;
    h1 ^= len;
    h2 ^= len;
    h1 = h1.wrapping_add(h2);
    h2 = h2.wrapping_add(h1);
    let fmix = |mut k: u64| {
        k ^= k >> 33;
        k = k.wrapping_mul(0xff51_afd7_ed55_8ccd);
        k ^= k >> 33;
        k = k.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        k ^ (k >> 33)
    };
    h1 = fmix(h1);
    h2 = fmix(h2);
    h1 = h1.wrapping_add(h2);
    h2 = h2.wrapping_add(h1);
    let mut out = [0u8; 16];
    out[..8].copy_from_slice(&h1.to_le_bytes());
    out[8..].copy_from_slice(&h2.to_le_bytes());
    out
}

/// An Ogawa stream written front to back: data and groups appended, each group after its children.
struct Ogawa {
    out: Vec<u8>,
}

impl Ogawa {
    fn new(capacity: usize) -> Self {
        let mut out = Vec::with_capacity(capacity + 64);
        out.extend_from_slice(b"Ogawa");
        out.push(0); // frozen: set once everything is written
        out.extend_from_slice(&[0, 1]); // format version 1, big-endian
        out.extend_from_slice(&0u64.to_le_bytes()); // root group offset
        Ogawa { out }
    }

    /// Append data made of `parts`; its reference (empty data when it has no bytes).
    fn data(&mut self, parts: &[&[u8]]) -> u64 {
        let size: usize = parts.iter().map(|p| p.len()).sum();
        if size == 0 {
            return DATA;
        }
        let at = self.out.len() as u64;
        self.out.extend_from_slice(&(size as u64).to_le_bytes());
        for p in parts {
            self.out.extend_from_slice(p);
        }
        at | DATA
    }

    /// Append a group of `children`; its reference (the empty group when it has none).
    fn group(&mut self, children: &[u64]) -> u64 {
        if children.is_empty() {
            return 0;
        }
        let at = self.out.len() as u64;
        self.out.extend_from_slice(&(children.len() as u64).to_le_bytes());
        for c in children {
            self.out.extend_from_slice(&c.to_le_bytes());
        }
        at
    }

    fn finish(mut self, root: u64) -> Vec<u8> {
        self.out[8..16].copy_from_slice(&root.to_le_bytes());
        self.out[5] = 0xff;
        self.out
    }
}

/// Short metadata strings shared by index (1 ..= 254), as AbcCoreOgawa's map; longer ones are written inline (255).
#[derive(Default)]
struct MetaMap {
    strings: Vec<String>,
}

impl MetaMap {
    fn index(&mut self, meta: &str) -> u32 {
        if meta.is_empty() {
            return 0;
        }
        if meta.len() >= 256 {
            return 255;
        }
        if let Some(i) = self.strings.iter().position(|s| s == meta) {
            return i as u32 + 1;
        }
        if self.strings.len() < 254 {
            self.strings.push(meta.to_string());
            return self.strings.len() as u32;
        }
        255
    }
}

/// Alembic's POD codes comb writes.
#[derive(Clone, Copy)]
enum Pod {
    Bool = 0,
    U8 = 1,
    I32 = 6,
    F32 = 10,
    F64 = 11,
}

/// A compound property being filled: its children's groups and headers.
#[derive(Default)]
struct Compound {
    groups: Vec<u64>,
    headers: Vec<u8>,
}

/// Push `v` in the 1, 2 or 4 bytes size hint `hint` says.
fn push_hinted(buf: &mut Vec<u8>, v: u32, hint: u32) {
    match hint {
        0 => buf.push(v as u8),
        1 => buf.extend_from_slice(&(v as u16).to_le_bytes()),
        _ => buf.extend_from_slice(&v.to_le_bytes()),
    }
}

struct Writer {
    ogawa: Ogawa,
    meta: MetaMap,
}

impl Writer {
    /// A property header: compound (`pod` None) or scalar/array with one sample at time sampling 0.
    fn header(&mut self, c: &mut Compound, name: &str, meta: &str, value: Option<(bool, Pod, u8, bool)>) {
        let size_hint = |n: usize| {
            if n > 255 && n < 65536 {
                1
            } else if n >= 65536 {
                2
            } else {
                0
            }
        };
        let hint = size_hint(name.len().max(meta.len()).max(1));
        let index = self.meta.index(meta);
        let mut info = (hint << 2) | (index << 20);
        if let Some((array, pod, extent, scalar_like)) = value {
            info |= if array { 2 } else { 1 } | u32::from(scalar_like);
            info |= (pod as u32) << 4;
            info |= 0x800; // one sample: the same over all samples
            info |= 0x400; // homogenous
            info |= (extent as u32) << 12;
            push_hinted(&mut c.headers, info, 2);
            push_hinted(&mut c.headers, 1, hint); // samples
        } else {
            push_hinted(&mut c.headers, info, 2);
        }
        push_hinted(&mut c.headers, name.len() as u32, hint);
        c.headers.extend_from_slice(name.as_bytes());
        if index == 255 {
            push_hinted(&mut c.headers, meta.len() as u32, hint);
            c.headers.extend_from_slice(meta.as_bytes());
        }
    }

    /// An array property of one sample: `values` (little-endian PODs), `count` values of `extent` PODs.
    fn array(
        &mut self,
        c: &mut Compound,
        name: &str,
        meta: &str,
        (pod, extent): (Pod, u8),
        values: &[u8],
        count: usize,
    ) {
        let key = murmur3_x64_128(values);
        let data = self.ogawa.data(&[&key, values]);
        let dims = DATA; // rank 1: the reader takes the count from the data's size
        c.groups.push(self.ogawa.group(&[data, dims]));
        self.header(c, name, meta, Some((true, pod, extent, count == 1)));
    }

    /// A scalar property of one sample.
    fn scalar(&mut self, c: &mut Compound, name: &str, meta: &str, (pod, extent): (Pod, u8), value: &[u8]) {
        let key = murmur3_x64_128(value);
        let data = self.ogawa.data(&[&key, value]);
        c.groups.push(self.ogawa.group(&[data]));
        self.header(c, name, meta, Some((false, pod, extent, true)));
    }

    /// Close a compound: its group (children, then headers); the parent gets its header when `name` is given.
    fn close(&mut self, c: Compound, parent: Option<(&mut Compound, &str, &str)>) -> u64 {
        let mut children = c.groups;
        if !c.headers.is_empty() {
            children.push(self.ogawa.data(&[&c.headers]));
        }
        let group = self.ogawa.group(&children);
        if let Some((p, name, meta)) = parent {
            p.groups.push(group);
            self.header(p, name, meta, None);
        }
        group
    }

    /// An object's group: its properties, its children (name, metadata, group), their headers and the hashes.
    fn object(&mut self, properties: u64, children: &[(&str, &str, u64)]) -> u64 {
        let mut headers = Vec::new();
        for (name, meta, _) in children {
            push_hinted(&mut headers, name.len() as u32, 2);
            headers.extend_from_slice(name.as_bytes());
            let index = self.meta.index(meta);
            push_hinted(&mut headers, index, 0);
            if index == 255 {
                push_hinted(&mut headers, meta.len() as u32, 2);
                headers.extend_from_slice(meta.as_bytes());
            }
        }
        // The properties' group record (its child count and references) stands for them.
        let record = match properties as usize {
            0 => &[][..],
            at => {
                let count = u64::from_le_bytes(self.ogawa.out[at..at + 8].try_into().unwrap_or_default());
                &self.ogawa.out[at..at + 8 + 8 * count as usize]
            }
        };
        let properties_hash = murmur3_x64_128(record);
        let children_hash = murmur3_x64_128(&headers);
        headers.extend_from_slice(&properties_hash);
        headers.extend_from_slice(&children_hash);
        let mut refs = vec![properties];
        refs.extend(children.iter().map(|c| c.2));
        refs.push(self.ogawa.data(&[&headers]));
        self.ogawa.group(&refs)
    }
}

fn f32_bytes(values: impl IntoIterator<Item = f32>) -> Vec<u8> {
    values.into_iter().flat_map(f32::to_le_bytes).collect()
}

fn i32_bytes(values: impl IntoIterator<Item = i32>) -> Vec<u8> {
    values.into_iter().flat_map(i32::to_le_bytes).collect()
}

/// GeomParam metadata: scope, POD name and extents, interpretation.
fn geom_param(scope: &str, pod: &str, extent: u8, array_extent: u8, interpretation: &str) -> String {
    let mut m = format!("arrayExtent={array_extent};geoScope={scope};");
    if !interpretation.is_empty() {
        m += &format!("interpretation={interpretation};");
    }
    m + &format!("isGeomParam=true;podExtent={extent};podName={pod}")
}

/// Render curves as an Alembic archive: `/Groom` (an identity IXform) holding one ICurves object.
pub fn to_abc(curves: &Curves, info: &ArchiveInfo) -> Vec<u8> {
    let n = curves.vertex_counts.len();
    let mut w = Writer {
        ogawa: Ogawa::new(curves.points.len() * 16 + n * 48),
        meta: MetaMap::default(),
    };
    let root_version = w.ogawa.data(&[&0i32.to_le_bytes()]);
    let library = w.ogawa.data(&[&LIBRARY_VERSION.to_le_bytes()]);

    // The curves' .geom compound.
    let mut geom = Compound::default();
    let pad = curves.widths.iter().fold(0.0f32, |m, x| m.max(*x)) as f64 * 0.5;
    let (lo, hi) = curves.points.iter().fold(
        (glam::DVec3::splat(f64::MAX), glam::DVec3::splat(f64::MIN)),
        |(lo, hi), p| (lo.min(p.as_dvec3()), hi.max(p.as_dvec3())),
    );
    let bounds: Vec<u8> = if curves.points.is_empty() {
        [0.0f64; 6].iter().flat_map(|x| x.to_le_bytes()).collect()
    } else {
        (lo - pad)
            .to_array()
            .iter()
            .chain((hi + pad).to_array().iter())
            .flat_map(|x| x.to_le_bytes())
            .collect()
    };
    w.scalar(&mut geom, ".selfBnds", "interpretation=box", (Pod::F64, 6), &bounds);
    let p = f32_bytes(curves.points.iter().flat_map(|p| p.to_array()));
    w.array(
        &mut geom,
        "P",
        "geoScope=vtx;interpretation=point",
        (Pod::F32, 3),
        &p,
        curves.points.len(),
    );
    let counts = i32_bytes(curves.vertex_counts.iter().map(|&c| c as i32));
    w.array(&mut geom, "nVertices", "", (Pod::I32, 1), &counts, n);
    let basis_and_type = match info.kind {
        CurveKind::CatmullRom => [0u8, 0, 3, 3], // cubic, nonperiodic, catmullrom
        CurveKind::Linear => [1u8, 0, 0, 0],     // linear, nonperiodic, no basis
    };
    w.scalar(&mut geom, "curveBasisAndType", "", (Pod::U8, 4), &basis_and_type);
    let widths = f32_bytes(curves.widths.iter().copied());
    let width_meta = geom_param("vtx", "float32_t", 1, 1, "");
    w.array(
        &mut geom,
        "width",
        &width_meta,
        (Pod::F32, 1),
        &widths,
        curves.widths.len(),
    );
    // UVs in Alembic's convention (origin bottom left) from comb's (glTF's, origin top left).
    let uv = f32_bytes(curves.root_uvs.iter().flat_map(|uv| [uv.x, 1.0 - uv.y]));
    let uv_meta = geom_param("uni", "float32_t", 2, 1, "vector");
    if !curves.root_uvs.is_empty() {
        w.array(&mut geom, "uv", &uv_meta, (Pod::F32, 2), &uv, n);
    }
    let mut arb = Compound::default();
    let int_meta = geom_param("uni", "int32_t", 1, 1, "");
    let guide = i32_bytes(curves.guide.iter().map(|&g| i32::from(g)));
    w.array(&mut arb, "groom_guide", &int_meta, (Pod::I32, 1), &guide, n);
    let group = i32_bytes(curves.group.iter().map(|&g| g.min(i32::MAX as u32) as i32));
    w.array(&mut arb, "groom_group_id", &int_meta, (Pod::I32, 1), &group, n);
    if !curves.root_uvs.is_empty() {
        w.array(&mut arb, "groom_root_uv", &uv_meta, (Pod::F32, 2), &uv, n);
    }
    if !curves.vertex_colors.is_empty() {
        // An imported file's colour along its curves: per point.
        let color = f32_bytes(curves.vertex_colors.iter().flat_map(|c| c.to_array()));
        let meta = geom_param("vtx", "float32_t", 3, 1, "rgb");
        w.array(
            &mut arb,
            "groom_color",
            &meta,
            (Pod::F32, 3),
            &color,
            curves.vertex_colors.len(),
        );
    } else if !curves.colors.is_empty() {
        let color = f32_bytes(curves.colors.iter().flat_map(|c| c.to_array()));
        let meta = geom_param("uni", "float32_t", 3, 1, "rgb");
        w.array(&mut arb, "groom_color", &meta, (Pod::F32, 3), &color, n);
    }
    if !curves.vertex_roughness.is_empty() {
        // An imported file's roughness along its curves: per point.
        let roughness = f32_bytes(curves.vertex_roughness.iter().copied());
        let meta = geom_param("vtx", "float32_t", 1, 1, "");
        w.array(
            &mut arb,
            "groom_roughness",
            &meta,
            (Pod::F32, 1),
            &roughness,
            curves.vertex_roughness.len(),
        );
    }
    if !curves.closest.is_empty() {
        let closest = i32_bytes(curves.closest.iter().flatten().map(|&g| g.min(i32::MAX as u32) as i32));
        let meta = geom_param("uni", "int32_t", 1, 3, "");
        w.array(&mut arb, "groom_closest_guides", &meta, (Pod::I32, 1), &closest, 3 * n);
        let weights = f32_bytes(curves.weights.iter().flatten().copied());
        let meta = geom_param("uni", "float32_t", 1, 3, "");
        w.array(&mut arb, "groom_guide_weights", &meta, (Pod::F32, 1), &weights, 3 * n);
    }
    w.close(arb, Some((&mut geom, ".arbGeomParams", "")));
    let curve_schema = "schema=AbcGeom_Curve_v2;schemaBaseType=AbcGeom_GeomBase_v1";
    let mut curve_props = Compound::default();
    w.close(geom, Some((&mut curve_props, ".geom", curve_schema)));
    let curve_props = w.close(curve_props, None);
    let curve_object = w.object(curve_props, &[]);

    // /Groom: an identity xform that inherits (no ops).
    let mut xform = Compound::default();
    w.scalar(&mut xform, ".inherits", "", (Pod::Bool, 1), &[1]);
    let mut groom_props = Compound::default();
    w.close(xform, Some((&mut groom_props, ".xform", "schema=AbcGeom_Xform_v3")));
    let groom_props = w.close(groom_props, None);
    let curve_meta = format!("{curve_schema};schemaObjTitle=AbcGeom_Curve_v2:.geom");
    let groom = w.object(groom_props, &[(info.object_name.as_str(), &curve_meta, curve_object)]);
    let top = w.object(
        0,
        &[(
            "Groom",
            "schema=AbcGeom_Xform_v3;schemaObjTitle=AbcGeom_Xform_v3:.xform",
            groom,
        )],
    );

    let clean = |s: &str| s.replace([';', '='], " ");
    let archive_meta = format!(
        "_ai_Application=comb {};_ai_Description={}",
        env!("CARGO_PKG_VERSION"),
        clean(&info.description)
    );
    let archive_meta = w.ogawa.data(&[archive_meta.as_bytes()]);
    // One time sampling (index 0, the default): 1 sample max, 1 unit per cycle, a sample at 0.
    let mut times = Vec::new();
    times.extend_from_slice(&1u32.to_le_bytes());
    times.extend_from_slice(&1.0f64.to_le_bytes());
    times.extend_from_slice(&1u32.to_le_bytes());
    times.extend_from_slice(&0.0f64.to_le_bytes());
    let times = w.ogawa.data(&[&times]);
    let mut indexed = Vec::new();
    for s in &w.meta.strings {
        indexed.push(s.len() as u8);
        indexed.extend_from_slice(s.as_bytes());
    }
    let indexed = w.ogawa.data(&[&indexed]);
    let root = w
        .ogawa
        .group(&[root_version, library, top, archive_meta, times, indexed]);
    w.ogawa.finish(root)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::groom::import::alembic;

    #[test]
    fn murmur3_matches_the_reference_vectors() {
        // MurmurHash3_x64_128, seed 0 (h1 then h2, little-endian), from the reference implementation.
        let hex = |b: [u8; 16]| b.iter().map(|x| format!("{x:02x}")).collect::<String>();
        assert_eq!(hex(murmur3_x64_128(b"")), "00000000000000000000000000000000");
        assert_eq!(
            hex(murmur3_x64_128(b"The quick brown fox jumps over the lazy dog")),
            "6c1b07bc7bbc4be347939ac4a93c437a"
        );
        // Tails longer and shorter than 8 bytes (values from Alembic's own Murmur3.cpp).
        let bytes: Vec<u8> = (0..37u8).map(|i| i.wrapping_mul(7).wrapping_add(1)).collect();
        assert_eq!(hex(murmur3_x64_128(&bytes)), "c8ea16559874ba3caade71df947ed25e");
        assert_eq!(hex(murmur3_x64_128(&bytes[..9])), "7aa40052b0b4b7d97ad2a1c74a942274");
    }

    fn sample_curves() -> Curves {
        let counts = vec![3u32, 5, 4];
        let total: u32 = counts.iter().sum();
        Curves {
            points: (0..total)
                .map(|i| glam::Vec3::new(i as f32, (i * i) as f32 * 0.1, -0.5))
                .collect(),
            widths: (0..total).map(|i| 0.01 + i as f32 * 0.001).collect(),
            colors: vec![glam::Vec3::new(0.1, 0.2, 0.3); 3],
            root_uvs: vec![
                glam::Vec2::new(0.25, 0.75),
                glam::Vec2::new(0.5, 0.0),
                glam::Vec2::new(1.0, 1.0),
            ],
            guide: vec![true, false, true],
            group: vec![0, 7, 2],
            closest: vec![[0, 1, 2]; 3],
            weights: vec![[0.5, 0.25, 0.25]; 3],
            vertex_counts: counts,
            ..Default::default()
        }
    }

    #[test]
    fn comb_reads_back_what_it_writes() {
        let curves = sample_curves();
        for kind in [CurveKind::CatmullRom, CurveKind::Linear] {
            let info = ArchiveInfo {
                object_name: "guides".into(),
                kind,
                description: "t; = x".into(),
            };
            let bytes = to_abc(&curves, &info);
            let opts = alembic::Options {
                object: None,
                scale: 1.0,
                strict: true,
                time: None,
            };
            let raw = alembic::read(&bytes, "t.abc", &opts).unwrap();
            assert_eq!(raw.len(), 1);
            let r = &raw[0];
            assert_eq!(r.name, "t.abc:/Groom/guides");
            let (basis, wrap) = match kind {
                CurveKind::CatmullRom => (
                    crate::groom::import::Basis::CatmullRom,
                    crate::groom::import::Wrap::Pinned,
                ),
                CurveKind::Linear => (
                    crate::groom::import::Basis::Linear,
                    crate::groom::import::Wrap::Nonperiodic,
                ),
            };
            assert_eq!((r.basis, r.wrap), (basis, wrap));
            assert_eq!(r.counts, curves.vertex_counts);
            assert_eq!(r.points, curves.points);
            assert_eq!(r.radius, vec![0.005, 0.0065, 0.009]);
            assert_eq!(r.color, curves.colors);
            assert_eq!(r.uv, curves.root_uvs);
            assert_eq!(r.guide, curves.guide);
            assert_eq!(r.group, curves.group);
        }
    }
}

#[cfg(test)]
mod speed {
    /// `cargo test --release --lib alembic_speed -- --ignored --nocapture`
    #[test]
    #[ignore = "timing: run in release"]
    fn alembic_speed() {
        let (strands, n) = (100_000usize, 20usize);
        let curves = super::Curves {
            vertex_counts: vec![n as u32; strands],
            points: (0..strands * n).map(|i| glam::Vec3::new(i as f32, 1.0, 2.0)).collect(),
            widths: vec![0.002; strands * n],
            colors: vec![glam::Vec3::splat(0.5); strands],
            root_uvs: vec![glam::Vec2::splat(0.5); strands],
            guide: vec![true; strands],
            group: vec![0; strands],
            ..Default::default()
        };
        let info = super::ArchiveInfo {
            object_name: "hair".into(),
            kind: super::CurveKind::CatmullRom,
            description: String::new(),
        };
        let bytes = super::to_abc(&curves, &info);
        let opts = crate::groom::import::alembic::Options {
            object: None,
            scale: 1.0,
            strict: false,
            time: None,
        };
        let mut times: Vec<f64> = (0..7)
            .map(|_| {
                let t = std::time::Instant::now();
                let c = crate::groom::import::alembic::read(&bytes, "t.abc", &opts).unwrap();
                assert_eq!(c[0].points.len(), strands * n);
                t.elapsed().as_secs_f64()
            })
            .collect();
        times.sort_by(f64::total_cmp);
        println!(
            "{} MB: read median {:.3} s (min {:.3})",
            bytes.len() / 1_000_000,
            times[3],
            times[0]
        );
        assert!(times[3] < 0.3);
    }
}
