//! Alembic's container (Ogawa, as AbcCoreOgawa lays it out): a `.abc` file's bytes (and a time) in; its object tree, every property's header and the bytes of any property's sample nearest that time (the first without one) out, every offset and count checked against the file.
//!
//! Ogawa is a tree of *groups* and *data*. The file opens with 16 bytes: `"Ogawa"`, a frozen
//! byte (0xff once the writer finished), a 16-bit big-endian format version (1) and the
//! little-endian u64 offset of the root group. A group is a u64 child count and that many
//! u64 child references; a reference with the high bit set is data (its offset is the low
//! 63 bits; 0 is empty data), otherwise a group (0 is the empty group). Data is a u64 size
//! and that many bytes.
//!
//! AbcCoreOgawa on top: the root group holds six children, (data) the AbcCoreOgawa layout
//! version (i32 0), (data) the Alembic library version (i32 >= 9999), (group) the top
//! object, (data) the archive's metadata, (data) the time samplings and (data) the indexed
//! metadata (up to 254 short strings that headers refer to by index). An object's group
//! holds its property compound first, then one group per child object, then its child
//! object headers (name, metadata) followed by 32 bytes of hashes. A compound property's
//! group holds one group per property, then their headers: a u32 info word (property type,
//! size hint, POD, extent, sample flags, metadata index), sample counts, the name and the
//! metadata, sizes written in 1, 2 or 4 bytes as the size hint says. A scalar property's
//! group holds one data per stored sample, an array property's two (the values, then their
//! dimensions, empty for a flat array); every sample's data starts with a 16-byte digest of
//! its values. A property stores only the samples that change: its header holds its sample
//! count, the first and last changed index (flag 0x200; flag 0x800: every sample is the same,
//! one is stored; else 1 and count - 1) and its time sampling's index (flag 0x100; else 0).
//! Sample i is stored sample 0 before the first changed index, i - first + 1 up to the last,
//! and the last stored one after it. The archive's time samplings each hold a max sample
//! count (u32), a time per cycle (f64), a count n (u32) and n times (f64): sample i's time is
//! `times[0] + i x per_cycle` (uniform, n = 1: the start and the step), `times[i % n] + (i / n)
//! x per_cycle` (cyclic), or `times[i]` (acyclic: per_cycle is f64::MAX / 32). comb reads the
//! sample nearest the time asked for ([`TimeSampling::nearest`]), sample 0 without one.
//!
//! The reader treats the file as hostile: every offset, count and size is checked against
//! the file before it is used, allocations are bounded by what the file holds, no group is
//! read twice (a cycle of group offsets is refused, and so is a group shared by two parents,
//! which Alembic never writes), and objects and compounds nest at most [`MAX_DEPTH`] deep.

use std::collections::HashSet;

/// Deepest nesting of objects, and of compound properties inside an object, that is read.
pub const MAX_DEPTH: usize = 128;
/// The high bit of a child reference: data, not a group.
const DATA: u64 = 1 << 63;
/// Bytes of the digest before every sample's values.
pub const KEY_BYTES: usize = 16;
/// A time sampling's time per cycle when its times are acyclic (Alembic's AcyclicTimePerCycle, f64::MAX / 32).
const ACYCLIC_TIME_PER_CYCLE: f64 = f64::MAX / 32.0;

/// When a property's samples are (one of the archive's time samplings).
#[derive(Clone, Debug, PartialEq)]
pub struct TimeSampling {
    /// Time per cycle, seconds ([`ACYCLIC_TIME_PER_CYCLE`]: acyclic).
    pub per_cycle: f64,
    /// The times of one cycle (uniform: one, the start), or every sample's (acyclic).
    pub times: Vec<f64>,
}

impl TimeSampling {
    /// The time of sample `i` (acyclic samples past the stored times hold the last time).
    pub fn time_of(&self, i: u32) -> f64 {
        let n = self.times.len().max(1) as u64;
        if self.per_cycle >= ACYCLIC_TIME_PER_CYCLE || !self.per_cycle.is_finite() {
            return self.times.get(i as usize).or(self.times.last()).copied().unwrap_or(0.0);
        }
        self.times[(i as u64 % n) as usize] + (i as u64 / n) as f64 * self.per_cycle
    }

    /// The sample of `samples` whose time is nearest `t` (the earlier of two as near): for uniform sampling
    /// round((t - start) / step) clamped to the samples, else a search of the (sorted) times.
    pub fn nearest(&self, t: f64, samples: u32) -> u32 {
        if samples <= 1 {
            return 0;
        }
        let last = samples - 1;
        if self.times.len() == 1 && self.per_cycle > 0.0 && self.per_cycle < ACYCLIC_TIME_PER_CYCLE {
            let x = ((t - self.times[0]) / self.per_cycle).clamp(0.0, last as f64);
            // Round half down: the earlier of two samples as near.
            let i = (x - 0.5).ceil().max(0.0) as u32;
            return i.min(last);
        }
        // Cyclic or acyclic: times increase with the index; binary search for the first sample at or after t.
        let (mut lo, mut hi) = (0u32, last);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.time_of(mid) < t {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        if lo > 0 && (t - self.time_of(lo - 1)) <= (self.time_of(lo) - t) {
            lo - 1
        } else {
            lo
        }
    }
}

/// Alembic's plain old data types, in their on-disk numbering.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pod {
    /// 1 byte, 0 or 1.
    Bool,
    /// u8.
    U8,
    /// i8.
    I8,
    /// u16.
    U16,
    /// i16.
    I16,
    /// u32.
    U32,
    /// i32.
    I32,
    /// u64.
    U64,
    /// i64.
    I64,
    /// IEEE half.
    F16,
    /// f32.
    F32,
    /// f64.
    F64,
    /// NUL-terminated 8-bit strings.
    String,
    /// NUL-terminated 32-bit strings.
    Wstring,
}

impl Pod {
    /// The POD of its on-disk number.
    pub fn from_code(code: u32) -> Option<Pod> {
        use Pod::*;
        [
            Bool, U8, I8, U16, I16, U32, I32, U64, I64, F16, F32, F64, String, Wstring,
        ]
        .get(code as usize)
        .copied()
    }

    /// Bytes of one value (strings: 0, they have no fixed size).
    pub fn bytes(self) -> usize {
        use Pod::*;
        match self {
            Bool | U8 | I8 => 1,
            U16 | I16 | F16 => 2,
            U32 | I32 | F32 => 4,
            U64 | I64 | F64 => 8,
            String | Wstring => 0,
        }
    }

    /// Alembic's name of it (`float32_t`), for messages and metadata.
    pub fn name(self) -> &'static str {
        use Pod::*;
        match self {
            Bool => "bool_t",
            U8 => "uint8_t",
            I8 => "int8_t",
            U16 => "uint16_t",
            I16 => "int16_t",
            U32 => "uint32_t",
            I32 => "int32_t",
            U64 => "uint64_t",
            I64 => "int64_t",
            F16 => "float16_t",
            F32 => "float32_t",
            F64 => "float64_t",
            String => "string",
            Wstring => "wstring",
        }
    }
}

/// What a property is.
#[derive(Clone, Debug, PartialEq)]
pub enum Kind {
    /// Named sub-properties.
    Compound(Vec<Property>),
    /// One value (of `extent` PODs) per sample.
    Scalar,
    /// An array of values per sample.
    Array,
}

/// One property: its header, and where its samples are.
#[derive(Clone, Debug, PartialEq)]
pub struct Property {
    /// Its name (`P`, `.geom`, `groom_guide`).
    pub name: String,
    /// Its metadata (`key=value;...`).
    pub meta: String,
    /// Compound, scalar or array.
    pub kind: Kind,
    /// The values' POD (scalar and array).
    pub pod: Pod,
    /// PODs per value (3 for a point).
    pub extent: u8,
    /// Samples it has (scalar and array).
    pub samples: u32,
    /// Its time sampling (an index into the archive's, checked).
    pub time_sampling: u32,
    /// The first and last sample that differ from the one before (0, 0: every sample is sample 0).
    changed: (u32, u32),
    /// The references its group holds: one (scalar) or two (array) per stored sample.
    stored: Vec<u64>,
}

impl Property {
    /// The stored sample that holds sample `i`.
    fn stored_index(&self, i: u32) -> u32 {
        let (first, last) = self.changed;
        if (first == 0 && last == 0) || i < first {
            0
        } else if i >= last {
            last.saturating_sub(first).saturating_add(1)
        } else {
            i - first + 1
        }
    }
}

/// One object: its path, metadata, properties and children.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// `/Hair/hair`; `/` for the top object.
    pub path: String,
    /// Its metadata (`schema=AbcGeom_Curve_v2;...`).
    pub meta: String,
    /// Its top compound's properties.
    pub properties: Vec<Property>,
    /// Its child objects.
    pub children: Vec<Object>,
}

impl Object {
    /// The property of this name among its top properties.
    pub fn property(&self, name: &str) -> Option<&Property> {
        self.properties.iter().find(|p| p.name == name)
    }
}

impl Property {
    /// The sub-property of this name (a compound's), or None.
    pub fn child(&self, name: &str) -> Option<&Property> {
        match &self.kind {
            Kind::Compound(c) => c.iter().find(|p| p.name == name),
            _ => None,
        }
    }

    /// A compound's sub-properties (empty otherwise).
    pub fn children(&self) -> &[Property] {
        match &self.kind {
            Kind::Compound(c) => c,
            _ => &[],
        }
    }
}

/// A value in a `key=value;key=value` metadata string.
pub fn meta_get<'m>(meta: &'m str, key: &str) -> Option<&'m str> {
    meta.split(';')
        .find_map(|kv| kv.split_once('=').filter(|(k, _)| *k == key).map(|(_, v)| v))
}

/// An Alembic archive read from bytes: its metadata and object tree.
#[derive(Debug)]
pub struct Archive<'a> {
    bytes: &'a [u8],
    /// The archive's own metadata (`_ai_Application=...`).
    pub meta: String,
    /// The top object (`/`).
    pub top: Object,
    /// The time samplings properties refer to (index 0 first).
    pub time_samplings: Vec<TimeSampling>,
    /// Read every property at the sample nearest this time, seconds (None: sample 0).
    pub time: Option<f64>,
}

/// The sample of a property read: its values' bytes (after the digest) and how many values they are.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// The values, little-endian, `count * extent` PODs.
    pub bytes: &'a [u8],
    /// Number of values (of `extent` PODs each).
    pub count: usize,
    /// The POD.
    pub pod: Pod,
    /// PODs per value.
    pub extent: usize,
}

impl Sample<'_> {
    /// POD `k` of value `i` as f64 (callers keep `i < count`, `k < extent`); strings read as 0.
    pub fn get(&self, i: usize, k: usize) -> f64 {
        let n = self.pod.bytes();
        let o = (i * self.extent + k) * n;
        let b = &self.bytes[o..o + n];
        match self.pod {
            Pod::Bool | Pod::U8 => b[0] as f64,
            Pod::I8 => b[0] as i8 as f64,
            Pod::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Pod::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Pod::F16 => half::f16::from_le_bytes([b[0], b[1]]).to_f64(),
            Pod::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Pod::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Pod::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Pod::U64 => u64::from_le_bytes(b.try_into().unwrap_or_default()) as f64,
            Pod::I64 => i64::from_le_bytes(b.try_into().unwrap_or_default()) as f64,
            Pod::F64 => f64::from_le_bytes(b.try_into().unwrap_or_default()),
            Pod::String | Pod::Wstring => 0.0,
        }
    }
}

/// Reads groups and data, each checked against the file, no group twice.
struct Ogawa<'a> {
    bytes: &'a [u8],
    seen: HashSet<u64>,
}

impl<'a> Ogawa<'a> {
    fn u64_at(&self, pos: u64, what: &str) -> Result<u64, String> {
        let len = self.bytes.len() as u64;
        if pos.checked_add(8).is_none_or(|end| end > len) {
            return Err(format!("{what}: offset {pos} is past the end of the {len}-byte file"));
        }
        let p = pos as usize;
        Ok(u64::from_le_bytes(self.bytes[p..p + 8].try_into().unwrap_or_default()))
    }

    /// The child references of the group `child` refers to (empty for the empty group).
    fn group(&mut self, child: u64, what: &str) -> Result<Vec<u64>, String> {
        if child & DATA != 0 {
            return Err(format!("{what}: expected a group but the reference {child:#x} is data"));
        }
        if child == 0 {
            return Ok(vec![]);
        }
        if child < 16 {
            return Err(format!(
                "{what}: group offset {child} lies inside the 16-byte file header"
            ));
        }
        if !self.seen.insert(child) {
            return Err(format!(
                "{what}: the group at offset {child} is reached a second time: a cycle of group offsets (or a group shared by two parents, which Alembic never writes)"
            ));
        }
        let n = self.u64_at(child, what)?;
        let room = (self.bytes.len() as u64 - child - 8) / 8;
        if n > room {
            return Err(format!(
                "{what}: the group at offset {child} claims {n} children but the {}-byte file has room for {room}",
                self.bytes.len()
            ));
        }
        let start = (child + 8) as usize;
        Ok(self.bytes[start..start + 8 * n as usize]
            .chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap_or_default()))
            .collect())
    }

    /// The bytes of the data `child` refers to (empty for empty data).
    fn data(&self, child: u64, what: &str) -> Result<&'a [u8], String> {
        if child & DATA == 0 {
            return Err(format!("{what}: expected data but the reference {child:#x} is a group"));
        }
        let pos = child & !DATA;
        if pos == 0 {
            return Ok(&[]);
        }
        let size = self.u64_at(pos, what)?;
        let len = self.bytes.len() as u64;
        let start = pos + 8;
        if size > len - start {
            return Err(format!(
                "{what}: the data at offset {pos} claims {size} bytes but only {} remain in the {len}-byte file",
                len - start
            ));
        }
        Ok(&self.bytes[start as usize..(start + size) as usize])
    }
}

/// A cursor over header bytes, for size-hinted integers and strings.
struct Cursor<'b> {
    buf: &'b [u8],
    pos: usize,
}

impl<'b> Cursor<'b> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'b [u8], String> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.buf.len())
            .ok_or_else(|| {
                format!(
                    "{what}: needs {n} bytes at byte {} of a {}-byte header",
                    self.pos,
                    self.buf.len()
                )
            })?;
        let s = &self.buf[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    fn uint(&mut self, hint: u32, what: &str) -> Result<u32, String> {
        Ok(match hint {
            0 => self.take(1, what)?[0] as u32,
            1 => {
                let b = self.take(2, what)?;
                u16::from_le_bytes([b[0], b[1]]) as u32
            }
            2 => {
                let b = self.take(4, what)?;
                u32::from_le_bytes([b[0], b[1], b[2], b[3]])
            }
            _ => return Err(format!("{what}: size hint {hint} is not 0, 1 or 2")),
        })
    }

    fn text(&mut self, n: u32, what: &str) -> Result<String, String> {
        let b = self.take(n as usize, what)?;
        String::from_utf8(b.to_vec()).map_err(|_| format!("{what}: is not UTF-8"))
    }

    fn done(&self) -> bool {
        self.pos >= self.buf.len()
    }
}

impl<'a> Archive<'a> {
    /// Parse an archive's header, metadata and whole object tree (headers only: sample values are read on demand).
    pub fn parse(bytes: &'a [u8]) -> Result<Archive<'a>, String> {
        if bytes.len() < 16 || &bytes[0..5] != b"Ogawa" {
            let start = String::from_utf8_lossy(&bytes[..bytes.len().min(5)]).into_owned();
            return Err(format!(
                "not an Alembic (Ogawa) file: it starts with {start:?}, not \"Ogawa\" (HDF5 Alembic files are not read)"
            ));
        }
        if bytes[5] != 0xff {
            return Err(
                "the Ogawa file was not closed by its writer (its frozen byte is not 0xff): it is incomplete".into(),
            );
        }
        let version = u16::from_be_bytes([bytes[6], bytes[7]]);
        if version != 1 {
            return Err(format!("Ogawa format version {version} is not supported: allowed 1"));
        }
        let mut o = Ogawa {
            bytes,
            seen: HashSet::new(),
        };
        let root_ref = o.u64_at(8, "the root group")?;
        let root = o.group(root_ref, "the root group")?;
        let is_data = |i: usize| root.get(i).is_some_and(|c| c & DATA != 0);
        if root.len() < 6 || !(is_data(0) && is_data(1) && !is_data(2) && is_data(3) && is_data(4) && is_data(5)) {
            return Err(format!(
                "not an Alembic archive: its root group holds {} children, not the six (version, library version, top object, metadata, time samplings, indexed metadata) AbcCoreOgawa writes",
                root.len()
            ));
        }
        let int = |b: &[u8]| (b.len() == 4).then(|| i32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        let layout = int(o.data(root[0], "the archive version")?);
        if layout != Some(0) {
            return Err(format!(
                "AbcCoreOgawa layout version {layout:?} is not supported: allowed 0"
            ));
        }
        let library = int(o.data(root[1], "the Alembic library version")?);
        if library.is_none_or(|v| v < 9999) {
            return Err(format!(
                "Alembic library version {library:?} is not supported: allowed 9999 or later"
            ));
        }
        let meta = String::from_utf8_lossy(o.data(root[3], "the archive metadata")?).into_owned();
        let time_samplings = time_samplings(o.data(root[4], "the time samplings")?)?;
        let indexed = indexed_metadata(o.data(root[5], "the indexed metadata")?)?;
        let top = read_object(&mut o, root[2], "/".into(), String::new(), &indexed, 0)?;
        check_samplings(&top, time_samplings.len())?;
        Ok(Archive {
            bytes,
            meta,
            top,
            time_samplings,
            time: None,
        })
    }

    /// The sample of a scalar or array property nearest the archive's time (sample 0 without one); `path` names it in
    /// messages. None when it has no samples.
    pub fn sample(&self, prop: &Property, path: &str) -> Result<Option<Sample<'a>>, String> {
        let index = match (self.time, self.time_samplings.get(prop.time_sampling as usize)) {
            (Some(t), Some(ts)) => ts.nearest(t, prop.samples),
            _ => 0,
        };
        self.sample_at(prop, index, path)
    }

    /// Sample `index` of a scalar or array property; `path` names it in messages. None when it has no samples; an
    /// index past its samples, or one its group does not store, is an error.
    pub fn sample_at(&self, prop: &Property, index: u32, path: &str) -> Result<Option<Sample<'a>>, String> {
        let o = Ogawa {
            bytes: self.bytes,
            seen: HashSet::new(),
        };
        let what = format!("{path} sample {index}");
        if prop.samples == 0 || prop.stored.is_empty() {
            return Ok(None);
        }
        if index >= prop.samples {
            return Err(format!("{what}: past its last sample ({} samples)", prop.samples));
        }
        let per = if prop.kind == Kind::Array { 2 } else { 1 };
        let at = prop.stored_index(index) as usize * per;
        if at + per > prop.stored.len() {
            return Err(format!(
                "{what}: stored sample {} is not in its group ({} stored)",
                prop.stored_index(index),
                prop.stored.len() / per
            ));
        }
        let size = prop.pod.bytes() * prop.extent as usize;
        if size == 0 {
            return Err(format!(
                "{path}: {} values of extent {} are not read by comb",
                prop.pod.name(),
                prop.extent
            ));
        }
        let data = o.data(prop.stored[at], &what)?;
        if data.is_empty() {
            return Ok(Some(Sample {
                bytes: &[],
                count: 0,
                pod: prop.pod,
                extent: prop.extent as usize,
            }));
        }
        if data.len() < KEY_BYTES {
            return Err(format!(
                "{what}: {} bytes is shorter than the 16-byte digest every sample starts with",
                data.len()
            ));
        }
        let values = &data[KEY_BYTES..];
        if values.len() % size != 0 {
            return Err(format!(
                "{what}: {} bytes of values is not a whole number of {} x {} values ({size} bytes each)",
                values.len(),
                prop.extent,
                prop.pod.name()
            ));
        }
        let count = values.len() / size;
        if prop.kind == Kind::Scalar && count != 1 {
            return Err(format!("{what}: a scalar property holds {count} values, not 1"));
        }
        if let (Kind::Array, Some(&dims_ref)) = (&prop.kind, prop.stored.get(at + 1)) {
            let dims = o.data(dims_ref, &format!("{what} dimensions"))?;
            if !dims.is_empty() {
                let product = dims.chunks_exact(8).try_fold(1u64, |p, d| {
                    p.checked_mul(u64::from_le_bytes(d.try_into().unwrap_or_default()))
                });
                if dims.len() % 8 != 0 || product != Some(count as u64) {
                    return Err(format!(
                        "{what}: its dimensions ({} bytes) do not multiply to its {count} values",
                        dims.len()
                    ));
                }
            }
        }
        Ok(Some(Sample {
            bytes: values,
            count,
            pod: prop.pod,
            extent: prop.extent as usize,
        }))
    }
}

/// The archive's time samplings, each checked (times finite, a positive time per cycle).
fn time_samplings(buf: &[u8]) -> Result<Vec<TimeSampling>, String> {
    let mut c = Cursor { buf, pos: 0 };
    let mut out = Vec::new();
    while !c.done() {
        let what = format!("time sampling {}", out.len());
        c.take(4, &what)?; // max sample count
        let per_cycle = f64::from_le_bytes(c.take(8, &what)?.try_into().unwrap_or_default());
        let n = c.uint(2, &format!("{what}'s sample count"))?;
        if n == 0 {
            return Err(format!("{what} stores no sample times"));
        }
        let times: Vec<f64> = c
            .take(8 * n as usize, &format!("{what}'s times"))?
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap_or_default()))
            .collect();
        if per_cycle.is_nan() || per_cycle <= 0.0 || times.iter().any(|t| !t.is_finite()) {
            return Err(format!(
                "{what}: time per cycle {per_cycle} and times must be finite and the time per cycle > 0"
            ));
        }
        out.push(TimeSampling { per_cycle, times });
    }
    if out.is_empty() {
        // AbcCoreOgawa always writes the identity sampling first; an archive without any reads as if it had it.
        out.push(TimeSampling {
            per_cycle: 1.0,
            times: vec![0.0],
        });
    }
    Ok(out)
}

/// Every property's time sampling index names one of the archive's `count`.
fn check_samplings(object: &Object, count: usize) -> Result<(), String> {
    fn props(list: &[Property], path: &str, count: usize) -> Result<(), String> {
        for p in list {
            if let Kind::Compound(children) = &p.kind {
                props(children, &format!("{path}/{}", p.name), count)?;
            } else if p.time_sampling as usize >= count {
                return Err(format!(
                    "{path}/{}: time sampling {} is not one of the archive's {count}",
                    p.name, p.time_sampling
                ));
            }
        }
        Ok(())
    }
    props(&object.properties, &object.path, count)?;
    object.children.iter().try_for_each(|c| check_samplings(c, count))
}

/// The indexed metadata: index 0 is the empty string, then each stored one.
fn indexed_metadata(buf: &[u8]) -> Result<Vec<String>, String> {
    if buf.len() > 65536 {
        return Err(format!(
            "the indexed metadata is {} bytes, past its 65536-byte limit",
            buf.len()
        ));
    }
    let mut out = vec![String::new()];
    let mut c = Cursor { buf, pos: 0 };
    while !c.done() {
        let n = c.uint(0, "indexed metadata")?;
        out.push(c.text(n, "indexed metadata")?);
    }
    Ok(out)
}

fn metadata_at(indexed: &[String], index: u32, what: &str) -> Result<String, String> {
    indexed.get(index as usize).cloned().ok_or_else(|| {
        format!(
            "{what}: metadata index {index} is past the {} indexed metadata strings",
            indexed.len()
        )
    })
}

fn read_object(
    o: &mut Ogawa,
    group_ref: u64,
    path: String,
    meta: String,
    indexed: &[String],
    depth: usize,
) -> Result<Object, String> {
    if depth > MAX_DEPTH {
        return Err(format!("{path}: objects nest deeper than {MAX_DEPTH} levels"));
    }
    let children = o.group(group_ref, &format!("object {path}"))?;
    let mut object = Object {
        path: path.clone(),
        meta,
        properties: vec![],
        children: vec![],
    };
    if children.is_empty() {
        return Ok(object);
    }
    if children[0] & DATA == 0 {
        object.properties = read_compound(o, children[0], &format!("{path} properties"), indexed, depth)?;
    }
    let Some(&last) = children.last().filter(|c| *c & DATA != 0) else {
        return Ok(object);
    };
    let headers = o.data(last, &format!("{path} child headers"))?;
    if headers.len() <= 32 {
        return Ok(object);
    }
    let mut c = Cursor {
        buf: &headers[..headers.len() - 32],
        pos: 0,
    };
    let mut index = 1;
    while !c.done() {
        let what = format!("{path} child header {}", index - 1);
        let n = c.uint(2, &what)?;
        if n == 0 {
            return Err(format!("{what}: an object has an empty name"));
        }
        let name = c.text(n, &what)?;
        if name.contains('/') {
            return Err(format!("{what}: object name {name:?} holds a '/'"));
        }
        let m = c.uint(0, &what)?;
        let child_meta = if m == 0xff {
            let n = c.uint(2, &what)?;
            c.text(n, &what)?
        } else {
            metadata_at(indexed, m, &what)?
        };
        // The child's group sits at `index`, before the headers (the last child).
        let Some(&child) = children.get(index).filter(|_| index < children.len() - 1) else {
            return Err(format!(
                "{what}: the object {path} has more child headers than child groups ({})",
                children.len().saturating_sub(2)
            ));
        };
        let child_path = if path == "/" {
            format!("/{name}")
        } else {
            format!("{path}/{name}")
        };
        object
            .children
            .push(read_object(o, child, child_path, child_meta, indexed, depth + 1)?);
        index += 1;
    }
    Ok(object)
}

fn read_compound(
    o: &mut Ogawa,
    group_ref: u64,
    path: &str,
    indexed: &[String],
    depth: usize,
) -> Result<Vec<Property>, String> {
    if depth > MAX_DEPTH {
        return Err(format!(
            "{path}: compound properties nest deeper than {MAX_DEPTH} levels"
        ));
    }
    let children = o.group(group_ref, path)?;
    let Some(&last) = children.last().filter(|c| *c & DATA != 0) else {
        return Ok(vec![]);
    };
    let buf = o.data(last, &format!("{path} headers"))?;
    let mut c = Cursor { buf, pos: 0 };
    let mut out = Vec::new();
    while !c.done() {
        let what = format!("{path} property header {}", out.len());
        let info = c.uint(2, &what)?;
        let hint = (info >> 2) & 3;
        let ptype = info & 3;
        let (mut pod, mut extent, mut samples) = (Pod::U8, 0u8, 0u32);
        let (mut time_sampling, mut changed) = (0u32, (0u32, 0u32));
        if ptype != 0 {
            let code = (info >> 4) & 0xf;
            pod = Pod::from_code(code).ok_or_else(|| format!("{what}: POD type {code} is not one Alembic has"))?;
            extent = ((info >> 12) & 0xff) as u8;
            samples = c.uint(hint, &what)?;
            changed = if info & 0x200 != 0 {
                (c.uint(hint, &what)?, c.uint(hint, &what)?)
            } else if info & 0x800 != 0 {
                (0, 0)
            } else {
                (1, samples.saturating_sub(1))
            };
            if changed.0 > changed.1 && changed != (1, 0) {
                return Err(format!(
                    "{what}: first changed sample {} is after the last {}",
                    changed.0, changed.1
                ));
            }
            if info & 0x100 != 0 {
                time_sampling = c.uint(hint, &what)?;
            }
        }
        let n = c.uint(hint, &what)?;
        if n == 0 {
            return Err(format!("{what}: a property has an empty name"));
        }
        let name = c.text(n, &what)?;
        let m = (info >> 20) & 0xff;
        let meta = if m == 0xff {
            let n = c.uint(hint, &what)?;
            c.text(n, &what)?
        } else {
            metadata_at(indexed, m, &what)?
        };
        let index = out.len();
        let Some(&child) = children.get(index).filter(|_| index < children.len() - 1) else {
            return Err(format!(
                "{what} ({name}): {path} has more property headers than property groups ({})",
                children.len() - 1
            ));
        };
        let sub = format!("{path}/{name}");
        let (kind, stored) = if ptype == 0 {
            (
                Kind::Compound(read_compound(o, child, &sub, indexed, depth + 1)?),
                vec![],
            )
        } else {
            let kind = if ptype == 1 { Kind::Scalar } else { Kind::Array };
            (kind, o.group(child, &sub)?)
        };
        out.push(Property {
            name,
            meta,
            kind,
            pod,
            extent,
            samples,
            time_sampling,
            changed,
            stored,
        });
    }
    Ok(out)
}
