//! Baked guide files (`.guides`): a `GuideSet` + the groom it came from in, a small versioned little-endian file out, and back.
//!
//! Layout (docs/guides-format.md is the normative description):
//!
//! ```text
//! offset size  field
//!      0    8  magic  b"COMBGDS\0"
//!      8    4  format version (2; version 1 files, without per-guide attributes, are read too)
//!     12    4  guide count G
//!     16    4  control points per guide C
//!     20    4  groom RON length R (bytes, UTF-8)
//!     24    4  groom origin length O (bytes, UTF-8: the groom's absolute path, or "" when embedded)
//!     28    4  attribute flags: 1 radius, 2 colour, 4 group (version 2; 0 in version 1)
//!     32    8  FNV-1a 64 of everything after the header
//!     40   24  reserved (0)
//!     64    R  groom RON, then O origin bytes, then zero padding to a multiple of 4
//!      .  12G  root positions   [f32; 3]
//!      .  12G  root normals     [f32; 3]
//!      .   8G  root UVs         [f32; 2]
//!      .   4G  guide lengths    f32
//!      . 12GC  control points   [f32; 3], guide-major, root first
//!      .   4G  root radius      f32        (flag 1: imported widths / 2)
//!      .  12G  colour           [f32; 3]   (flag 2: imported displayColor, linear)
//!      .   4G  group id         u32        (flag 4: imported groom_group_id)
//!      .  4GC  point radius     f32        (flag 8: imported widths / 2 along the curve, per control point)
//!      . 12GC  point colour     [f32; 3]   (flag 16: imported colour along the curve, linear)
//!      .  4GC  point roughness  f32        (flag 32: imported groom_roughness, per control point)
//! ```
//!
//! The reader checks magic, version and every count against the file length before
//! allocating, then verifies the checksum: truncated, corrupt or hostile files are
//! errors, never panics or huge allocations.

use super::error::{GroomError, Result};
use super::guides::GuideSet;
use glam::{Vec2, Vec3};
use std::path::Path;

/// File magic of baked guides.
pub const MAGIC: [u8; 8] = *b"COMBGDS\0";
/// Current format version.
pub const FORMAT_VERSION: u32 = 2;
/// Attribute flag: per-guide root radius.
pub const HAS_RADIUS: u32 = 1;
/// Attribute flag: per-guide colour.
pub const HAS_COLOR: u32 = 2;
/// Attribute flag: per-guide group id.
pub const HAS_GROUP: u32 = 4;
/// Attribute flag: radius per control point.
pub const HAS_POINT_RADIUS: u32 = 8;
/// Attribute flag: colour per control point.
pub const HAS_POINT_COLOR: u32 = 16;
/// Attribute flag: roughness multiplier per control point.
pub const HAS_POINT_ROUGHNESS: u32 = 32;
/// Every attribute flag this build reads.
const KNOWN_FLAGS: u32 = HAS_RADIUS | HAS_COLOR | HAS_GROUP | HAS_POINT_RADIUS | HAS_POINT_COLOR | HAS_POINT_ROUGHNESS;

/// The attribute flags of a guide set (which optional per-guide arrays it carries).
fn flags_of(g: &GuideSet) -> u32 {
    let on = |v: bool, f: u32| if v { f } else { 0 };
    on(!g.radius.is_empty(), HAS_RADIUS)
        | on(!g.color.is_empty(), HAS_COLOR)
        | on(!g.group.is_empty(), HAS_GROUP)
        | on(!g.point_radius.is_empty(), HAS_POINT_RADIUS)
        | on(!g.point_color.is_empty(), HAS_POINT_COLOR)
        | on(!g.point_roughness.is_empty(), HAS_POINT_ROUGHNESS)
}

/// Bytes per guide of the optional arrays `flags` names, for `control_points` per guide.
fn attr_bytes(flags: u32, control_points: u64) -> Option<u64> {
    let on = |f: u32, n: u64| if flags & f != 0 { n } else { 0 };
    let per_point = on(HAS_POINT_RADIUS, 4) + on(HAS_POINT_COLOR, 12) + on(HAS_POINT_ROUGHNESS, 4);
    (on(HAS_RADIUS, 4) + on(HAS_COLOR, 12) + on(HAS_GROUP, 4)).checked_add(per_point.checked_mul(control_points)?)
}
/// Header size in bytes.
pub const HEADER_SIZE: usize = 64;
/// Largest groom text accepted (a groom is a few KiB).
pub const MAX_GROOM_TEXT: usize = 16 << 20;

/// A baked file's contents.
#[derive(Clone, Debug, PartialEq)]
pub struct Baked {
    /// The guides.
    pub guides: GuideSet,
    /// The validated groom they were baked from, as RON.
    pub groom_ron: String,
    /// The groom file's absolute path at bake time ("" for the embedded groom).
    pub origin: String,
}

/// True when `bytes` start with the baked-guide magic.
pub fn is_baked(bytes: &[u8]) -> bool {
    bytes.len() >= 8 && bytes[..8] == MAGIC
}

/// FNV-1a 64-bit over `bytes`, eight bytes at a time where possible.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for b in bytes {
        hash ^= *b as u64;
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

fn padded(n: usize) -> usize {
    n.div_ceil(4) * 4
}

/// Serialise a baked file.
pub fn encode(baked: &Baked) -> Vec<u8> {
    let g = &baked.guides;
    let text_len = baked.groom_ron.len() + baked.origin.len();
    let mut body = Vec::with_capacity(padded(text_len) + g.count() * 36 + g.points.len() * 12);
    body.extend_from_slice(baked.groom_ron.as_bytes());
    body.extend_from_slice(baked.origin.as_bytes());
    body.resize(padded(text_len), 0);
    body.extend_from_slice(bytemuck::cast_slice(&g.roots));
    body.extend_from_slice(bytemuck::cast_slice(&g.normals));
    body.extend_from_slice(bytemuck::cast_slice(&g.uvs));
    body.extend_from_slice(bytemuck::cast_slice(&g.lengths));
    body.extend_from_slice(bytemuck::cast_slice(&g.points));
    body.extend_from_slice(bytemuck::cast_slice(&g.radius));
    body.extend_from_slice(bytemuck::cast_slice(&g.color));
    body.extend_from_slice(bytemuck::cast_slice(&g.group));
    body.extend_from_slice(bytemuck::cast_slice(&g.point_radius));
    body.extend_from_slice(bytemuck::cast_slice(&g.point_color));
    body.extend_from_slice(bytemuck::cast_slice(&g.point_roughness));
    let mut out = Vec::with_capacity(HEADER_SIZE + body.len());
    out.extend_from_slice(&MAGIC);
    for v in [
        FORMAT_VERSION,
        g.count() as u32,
        g.control_points,
        baked.groom_ron.len() as u32,
        baked.origin.len() as u32,
        flags_of(g),
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&fnv1a64(&body).to_le_bytes());
    out.resize(HEADER_SIZE, 0);
    out.extend_from_slice(&body);
    out
}

struct Header {
    guides: usize,
    control_points: usize,
    groom_len: usize,
    origin_len: usize,
    flags: u32,
    checksum: u64,
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"))
}

/// Check a header against the total file length; returns the expected body layout.
fn check_header(head: &[u8], file_len: u64, name: &str) -> Result<Header> {
    let err = |message: String| GroomError::Baked {
        path: name.to_string(),
        message,
    };
    if head.len() < HEADER_SIZE || file_len < HEADER_SIZE as u64 {
        return Err(err(format!(
            "file is {file_len} bytes, shorter than the {HEADER_SIZE}-byte header"
        )));
    }
    if head[..8] != MAGIC {
        return Err(err("wrong magic (expected COMBGDS)".into()));
    }
    let version = u32_at(head, 8);
    if version != 1 && version != FORMAT_VERSION {
        return Err(err(format!(
            "format version {version} is not supported (this comb reads 1 and {FORMAT_VERSION})"
        )));
    }
    let header = Header {
        guides: u32_at(head, 12) as usize,
        control_points: u32_at(head, 16) as usize,
        groom_len: u32_at(head, 20) as usize,
        origin_len: u32_at(head, 24) as usize,
        flags: u32_at(head, 28),
        checksum: u64::from_le_bytes(head[32..40].try_into().expect("8 bytes")),
    };
    if (version == 1 && header.flags != 0) || header.flags & !KNOWN_FLAGS != 0 {
        return Err(err(format!(
            "attribute flags {:#x} are not valid for format version {version} (known: radius 1, colour 2, group 4, point radius 8, point colour 16, point roughness 32)",
            header.flags
        )));
    }
    if header.control_points < 2 || header.control_points > 64 {
        return Err(err(format!(
            "{} control points per guide is outside 2 ..= 64",
            header.control_points
        )));
    }
    if header.groom_len + header.origin_len > MAX_GROOM_TEXT {
        return Err(err("groom text length is implausibly large".into()));
    }
    let expected = (|| {
        let cp = header.control_points as u64;
        let per_guide = (36 + attr_bytes(header.flags, cp)?).checked_add(12u64.checked_mul(cp)?)?;
        let arrays = per_guide.checked_mul(header.guides as u64)?;
        (HEADER_SIZE as u64)
            .checked_add(padded(header.groom_len + header.origin_len) as u64)?
            .checked_add(arrays)
    })()
    .ok_or_else(|| err("counts overflow".into()))?;
    if expected != file_len {
        return Err(err(format!(
            "{} guides x {} control points need {expected} bytes, but the file has {file_len} (truncated or corrupt)",
            header.guides, header.control_points
        )));
    }
    Ok(header)
}

/// A baked file's arrays borrowed in place from its bytes (no copy).
#[derive(Clone, Copy, Debug)]
pub struct GuidesView<'a> {
    /// Control points per guide.
    pub control_points: u32,
    /// Root positions.
    pub roots: &'a [Vec3],
    /// Root normals.
    pub normals: &'a [Vec3],
    /// Root UVs.
    pub uvs: &'a [Vec2],
    /// Guide lengths.
    pub lengths: &'a [f32],
    /// Control points, guide-major.
    pub points: &'a [Vec3],
    /// Per-guide root radius (empty when the file has none).
    pub radius: &'a [f32],
    /// Per-guide linear colour (empty when the file has none).
    pub color: &'a [Vec3],
    /// Per-guide group id (empty when the file has none).
    pub group: &'a [u32],
    /// Radius per control point (empty when the file has none).
    pub point_radius: &'a [f32],
    /// Linear colour per control point (empty when the file has none).
    pub point_color: &'a [Vec3],
    /// Roughness multiplier per control point (empty when the file has none).
    pub point_roughness: &'a [f32],
    /// The groom RON text.
    pub groom_ron: &'a str,
    /// The groom origin.
    pub origin: &'a str,
}

/// Borrow a baked file's arrays in place. The bytes must be 4-byte aligned (any `Vec<u8>`
/// from the allocator is); the header, counts and checksum are checked first.
pub fn view<'a>(bytes: &'a [u8], name: &str) -> Result<GuidesView<'a>> {
    let err = |message: String| GroomError::Baked {
        path: name.to_string(),
        message,
    };
    let header = check_header(bytes, bytes.len() as u64, name)?;
    let body = &bytes[HEADER_SIZE..];
    if fnv1a64(body) != header.checksum {
        return Err(err("checksum mismatch: the file is corrupt".into()));
    }
    let text_end = header.groom_len + header.origin_len;
    let groom_ron =
        std::str::from_utf8(&body[..header.groom_len]).map_err(|_| err("groom text is not UTF-8".into()))?;
    let origin =
        std::str::from_utf8(&body[header.groom_len..text_end]).map_err(|_| err("origin is not UTF-8".into()))?;
    let mut at = padded(text_end);
    let mut take = |len: usize| {
        let slice = &body[at..at + len];
        at += len;
        slice
    };
    let cast = |b: &'a [u8]| -> Result<&'a [f32]> {
        bytemuck::try_cast_slice(b).map_err(|e| err(format!("arrays are not 4-byte aligned in memory: {e:?}")))
    };
    let vec3s = |f: &'a [f32]| -> &'a [Vec3] { bytemuck::cast_slice(f) };
    let (g, c) = (header.guides, header.control_points);
    let roots = vec3s(cast(take(12 * g))?);
    let normals = vec3s(cast(take(12 * g))?);
    let uvs: &[Vec2] = bytemuck::cast_slice(cast(take(8 * g))?);
    let lengths = cast(take(4 * g))?;
    let points = vec3s(cast(take(12 * g * c))?);
    let on = |f: u32| if header.flags & f != 0 { g } else { 0 };
    let radius = cast(take(4 * on(HAS_RADIUS)))?;
    let color = vec3s(cast(take(12 * on(HAS_COLOR)))?);
    let group: &[u32] = bytemuck::cast_slice(cast(take(4 * on(HAS_GROUP)))?);
    let point_radius = cast(take(4 * c * on(HAS_POINT_RADIUS)))?;
    let point_color = vec3s(cast(take(12 * c * on(HAS_POINT_COLOR)))?);
    let point_roughness = cast(take(4 * c * on(HAS_POINT_ROUGHNESS)))?;
    if g == 0 {
        return Err(err("holds no guides".into()));
    }
    let bad = |x: &f32| !x.is_finite() || *x < 0.0;
    if points
        .iter()
        .chain(roots)
        .chain(normals)
        .chain(color)
        .chain(point_color)
        .any(|v| !v.is_finite())
        || uvs.iter().any(|uv| !uv.is_finite())
        || lengths
            .iter()
            .chain(radius)
            .chain(point_radius)
            .chain(point_roughness)
            .any(bad)
    {
        return Err(err("contains NaN, infinite or negative values".into()));
    }
    if let Some(i) = normals.iter().position(|n| (n.length() - 1.0).abs() > 1e-3) {
        return Err(err(format!(
            "root normal {i} has length {} (normals are unit vectors)",
            normals[i].length()
        )));
    }
    Ok(GuidesView {
        control_points: c as u32,
        roots,
        normals,
        uvs,
        lengths,
        points,
        radius,
        color,
        group,
        point_radius,
        point_color,
        point_roughness,
        groom_ron,
        origin,
    })
}

/// Parse a baked file held in memory into owned arrays. `name` names it in errors.
pub fn decode(bytes: &[u8], name: &str) -> Result<Baked> {
    if bytes.as_ptr() as usize % 4 != 0 {
        // Rare: a sub-slice at an odd address. Copy into aligned storage first.
        let mut aligned: Vec<u32> = vec![0; bytes.len().div_ceil(4)];
        bytemuck::cast_slice_mut::<u32, u8>(&mut aligned)[..bytes.len()].copy_from_slice(bytes);
        return decode(&bytemuck::cast_slice::<u32, u8>(&aligned)[..bytes.len()], name);
    }
    let v = view(bytes, name)?;
    let guides = GuideSet {
        control_points: v.control_points,
        roots: v.roots.to_vec(),
        normals: v.normals.to_vec(),
        uvs: v.uvs.to_vec(),
        lengths: v.lengths.to_vec(),
        points: v.points.to_vec(),
        radius: v.radius.to_vec(),
        color: v.color.to_vec(),
        group: v.group.to_vec(),
        point_radius: v.point_radius.to_vec(),
        point_color: v.point_color.to_vec(),
        point_roughness: v.point_roughness.to_vec(),
        blend: None,
    };
    Ok(Baked {
        guides,
        groom_ron: v.groom_ron.to_string(),
        origin: v.origin.to_string(),
    })
}

/// Read a baked file from disk: the header is checked against the file size before the body is read.
pub fn read(path: &Path) -> Result<Baked> {
    use std::io::Read;
    let name = path.display().to_string();
    let read_err = |source| GroomError::Read {
        path: path.to_path_buf(),
        source,
    };
    let mut file = super::read::open_regular(path).map_err(read_err)?;
    let len = file.metadata().map_err(read_err)?.len();
    if len > super::read::MAX_BAKED_BYTES {
        return Err(GroomError::Baked {
            path: name,
            message: format!(
                "{len} bytes is over the {}-byte limit for baked files",
                super::read::MAX_BAKED_BYTES
            ),
        });
    }
    let mut head = vec![0u8; HEADER_SIZE.min(len as usize)];
    file.read_exact(&mut head).map_err(read_err)?;
    check_header(&head, len, &name)?;
    let mut bytes = head;
    bytes.reserve_exact((len as usize).saturating_sub(HEADER_SIZE));
    file.read_to_end(&mut bytes).map_err(read_err)?;
    decode(&bytes, &name)
}
