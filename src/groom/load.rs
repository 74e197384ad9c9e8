//! Groom loading: RON text (file or embedded) + `--set` overrides in, a validated `Groom` with its asset resolver out.

use super::error::{nearest, GroomError, Result};
use super::schema::{self, Groom, GROOM_VERSION};
use std::path::{Path, PathBuf};

/// The seed's default scene, embedded so `comb` works with no file at all.
pub const DEFAULT_GROOM: &str = include_str!("../../grooms/hairball.ron");

/// Assets bundled in the binary, by their path relative to the repository root.
const EMBEDDED_ASSETS: &[(&str, &[u8])] = &[
    ("assets/sphere.glb", include_bytes!("../../assets/sphere.glb")),
    ("assets/hairmap.png", include_bytes!("../../assets/hairmap.png")),
];

/// Where a groom came from, and so where its relative asset paths point.
#[derive(Clone, Debug, PartialEq)]
pub enum Origin {
    /// A file on disk: assets resolve relative to its directory.
    File(PathBuf),
    /// The embedded default groom: assets resolve to the bundled copies (as if it lived in grooms/).
    Embedded,
}

impl Origin {
    /// How errors name this groom.
    pub fn display_name(&self) -> String {
        match self {
            Origin::File(p) => p.display().to_string(),
            Origin::Embedded => "<embedded grooms/hairball.ron>".to_string(),
        }
    }

    /// Read an asset referenced by the groom (`path` as written in it): a regular file of at most `cap` bytes.
    pub fn read_asset(&self, path: &str, cap: u64) -> std::io::Result<Vec<u8>> {
        match self {
            Origin::File(file) => super::read::read_regular(&self.resolve(path).unwrap_or_else(|| file.clone()), cap),
            Origin::Embedded => {
                let key = normalize_relative(Path::new("grooms").join(path).as_path());
                EMBEDDED_ASSETS
                    .iter()
                    .find(|(name, _)| *name == key)
                    .map(|(_, bytes)| bytes.to_vec())
                    .ok_or_else(|| {
                        std::io::Error::new(
                            std::io::ErrorKind::NotFound,
                            format!("not a bundled asset (bundled: {})", bundled_names()),
                        )
                    })
            }
        }
    }

    /// The on-disk path an asset reference points to (None for embedded grooms).
    pub fn resolve(&self, path: &str) -> Option<PathBuf> {
        match self {
            Origin::File(file) => {
                let p = Path::new(path);
                Some(if p.is_absolute() {
                    p.to_path_buf()
                } else {
                    super::read::folder_of(file).join(p)
                })
            }
            Origin::Embedded => None,
        }
    }

    /// How errors name an asset of this groom.
    pub fn asset_name(&self, path: &str) -> String {
        match self.resolve(path) {
            Some(p) => p.display().to_string(),
            None => format!("<bundled {path}>"),
        }
    }
}

fn bundled_names() -> String {
    EMBEDDED_ASSETS
        .iter()
        .map(|(n, _)| format!("../{n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Lexically normalise `a/b/../c` to `a/c` (no filesystem access).
fn normalize_relative(path: &Path) -> String {
    let mut parts: Vec<&str> = Vec::new();
    for c in path.components() {
        match c {
            std::path::Component::ParentDir => {
                parts.pop();
            }
            std::path::Component::Normal(s) => parts.push(s.to_str().unwrap_or("")),
            _ => {}
        }
    }
    parts.join("/")
}

/// A groom with its origin, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedGroom {
    /// The settings.
    pub groom: Groom,
    /// Where it came from.
    pub origin: Origin,
}

impl LoadedGroom {
    /// The files this groom reads besides itself, resolved, with what each is: the scalp mesh, the hair map and the
    /// curves file of imported guides (whether or not they exist yet; none for the embedded groom's bundled assets).
    pub fn assets(&self) -> Vec<(PathBuf, &'static str)> {
        let g = &self.groom;
        let named = [
            (Some(&g.scalp.mesh), "scalp mesh"),
            (g.scalp.hair_map.as_ref(), "hair map"),
            (g.guides.source.as_ref(), "guides source"),
        ];
        named
            .into_iter()
            .filter_map(|(p, what)| Some((self.origin.resolve(p?)?, what)))
            .collect()
    }
}

fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Parse groom text. `file` names it in errors. Applies `hair_type` presets to the
/// strand fields, and `preset` presets to the fields, the text does not set itself. Does not validate ranges.
pub fn parse(text: &str, file: &str) -> Result<Groom> {
    let mut groom: Groom = ron_options().from_str(text).map_err(|e| syntax_error(e, file))?;
    check_words(text, file, &groom)?;
    if groom.hair_type.is_none() && groom.preset.is_none() {
        return Ok(groom);
    }
    let written: ron::Value = ron_options().from_str(text).map_err(|e| syntax_error(e, file))?;
    let settings = groom
        .hair_type
        .map(|h| h.settings())
        .into_iter()
        .chain(groom.preset.map(|p| p.settings()));
    for (path, value) in settings.flatten().collect::<Vec<_>>() {
        let (section, field) = path.split_once('.').unwrap_or(("", path));
        if !sets_field(&written, section, field) {
            apply_override(&mut groom, &format!("{path}={value}"))?;
        }
    }
    Ok(groom)
}

/// Apply every setting of a preset or hair type (a `--set preset=...` override: it wins over the file, later `--set`s
/// win over it).
fn apply_settings(groom: &mut Groom, settings: &[(&str, &str)]) -> Result<()> {
    for (path, value) in settings {
        apply_override(groom, &format!("{path}={value}"))?;
    }
    Ok(())
}

fn sets_field(root: &ron::Value, section: &str, field: &str) -> bool {
    let get = |v: &ron::Value, key: &str| -> Option<ron::Value> {
        match v {
            ron::Value::Map(map) => map
                .iter()
                .find(|(k, _)| matches!(k, ron::Value::String(s) if s == key))
                .map(|(_, v)| v.clone()),
            _ => None,
        }
    };
    get(root, section).and_then(|s| get(&s, field)).is_some()
}

fn syntax_error(e: ron::error::SpannedError, file: &str) -> GroomError {
    let message = match &e.code {
        ron::Error::NoSuchStructField { expected, found, outer } => {
            let within = outer
                .as_deref()
                .map(|o| format!(" in {}", section_name(o)))
                .unwrap_or_default();
            let hint = match nearest(found, expected.iter().copied()) {
                Some(n) => format!("; did you mean `{n}`?"),
                None => String::new(),
            };
            format!("unknown field `{found}`{within}{hint} (valid: {})", expected.join(", "))
        }
        ron::Error::NoSuchEnumVariant { expected, found, .. } => {
            let hint = match nearest(found, expected.iter().copied()) {
                Some(n) => format!("; did you mean `{n}`?"),
                None => String::new(),
            };
            format!("unknown value `{found}`{hint} (allowed: {})", expected.join(", "))
        }
        other => other.to_string(),
    };
    GroomError::Syntax {
        file: file.to_string(),
        line: e.position.line,
        col: e.position.col,
        message,
    }
}

/// Serde struct names to the section names users write.
fn section_name(struct_name: &str) -> String {
    let lower = struct_name.to_ascii_lowercase();
    if schema::SECTIONS.contains(&lower.as_str()) {
        format!("section `{lower}`")
    } else if lower == "groom" {
        "the groom".to_string()
    } else {
        format!("`{struct_name}`")
    }
}

/// A number-or-auto field (`shadows.map_size`) that RON read as a bare word must say `auto` in the text (RON hands any
/// bare word over as a unit value, the word itself lost).
fn check_words(text: &str, file: &str, groom: &Groom) -> Result<()> {
    if groom.shadows.map_size != schema::MapSize::Auto {
        return Ok(());
    }
    let Some((line, col)) = locate(text, "shadows.map_size") else {
        return Ok(());
    };
    let start = text.split('\n').take(line - 1).map(|l| l.len() + 1).sum::<usize>() + col - 1;
    let after = text[start..].split_once(':').map_or("", |(_, v)| v);
    let lead = after.len() - after.trim_start().len();
    let value = after.trim_start();
    let word: String = value
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect();
    if word == "auto" {
        return Ok(());
    }
    let word = if word.is_empty() {
        value
            .chars()
            .take_while(|c| !matches!(c, ',' | '\n'))
            .take(16)
            .collect()
    } else {
        word
    };
    let at = start + (text[start..].len() - after.len()) + lead;
    let line = text[..at].matches('\n').count() + 1;
    let col = at - text[..at].rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    Err(GroomError::Syntax {
        file: file.to_string(),
        line,
        col,
        message: format!("shadows.map_size takes a size in texels (a whole number) or auto, got `{word}`"),
    })
}

/// Find `section: ... field:` in the text, for locating semantic errors (best effort). A list entry's field
/// (`animation.keys[2].value`) is the entry's n-th `field:` after `section: ... list:` (every entry writes it).
pub fn locate(text: &str, path: &str) -> Option<(usize, usize)> {
    let (section, field) = path.split_once('.').unwrap_or(("", path));
    let entry = field.split_once('[').and_then(|(list, rest)| {
        let (index, key) = rest.split_once("].")?;
        Some((list, index.parse::<usize>().ok()?, key))
    });
    let find_key = |from: usize, key: &str| -> Option<usize> {
        let mut start = from;
        while let Some(i) = text[start..].find(key) {
            let at = start + i;
            let before_ok =
                at == 0 || !text.as_bytes()[at - 1].is_ascii_alphanumeric() && text.as_bytes()[at - 1] != b'_';
            let rest = text[at + key.len()..].trim_start();
            if before_ok && rest.starts_with(':') {
                return Some(at);
            }
            start = at + key.len();
        }
        None
    };
    let from = if section.is_empty() { 0 } else { find_key(0, section)? };
    let at = match entry {
        None => find_key(from, field)?,
        Some((list, index, key)) => {
            let mut at = find_key(from, list)?;
            for _ in 0..=index {
                at = find_key(at + 1, key)?;
            }
            at
        }
    };
    let line = text[..at].matches('\n').count() + 1;
    let col = at - text[..at].rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    Some((line, col))
}

/// Check every numeric field against its range and finiteness, plus cross-field rules.
/// `where_is(path)` names the origin of a field's value in errors (file:line:col or `--set`).
pub fn validate(groom: &Groom, where_is: &dyn Fn(&str) -> String) -> Result<()> {
    if groom.version != GROOM_VERSION {
        return Err(GroomError::Invalid {
            file: where_is("version"),
            path: "version".into(),
            message: format!(
                "version {} is not supported: this comb reads version {GROOM_VERSION}",
                groom.version
            ),
        });
    }
    for spec in schema::fields() {
        let (Some(get), Some((min, max))) = (spec.get, spec.range) else {
            continue;
        };
        let values = get(groom);
        // f32 fields are compared at f32 precision, so `1e-4` written in a file is inside `1e-4 ..=`.
        let (min, max) = if spec.integer {
            (min, max)
        } else {
            (min as f32 as f64, max as f32 as f64)
        };
        let format_value = |v: f64| {
            if spec.integer || !v.is_finite() {
                format_value(v)
            } else {
                format!("{}", v as f32)
            }
        };
        let shown = if values.len() == 1 {
            format_value(values[0])
        } else {
            format!(
                "({})",
                values.iter().map(|v| format_value(*v)).collect::<Vec<_>>().join(", ")
            )
        };
        if values.iter().any(|v| !v.is_finite()) {
            return Err(GroomError::NotFinite {
                file: where_is(spec.path),
                path: spec.path.into(),
                value: shown,
            });
        }
        if values.iter().any(|&v| v < min || v > max) {
            let (min, max) = spec.range.unwrap_or((min, max));
            return Err(GroomError::OutOfRange {
                file: where_is(spec.path),
                path: spec.path.into(),
                value: shown,
                min,
                max,
                unit: if spec.unit.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", spec.unit)
                },
            });
        }
    }
    let cam = &groom.camera;
    if cam.near >= cam.far {
        return Err(GroomError::Invalid {
            file: where_is("camera.near"),
            path: "camera.near".into(),
            message: format!("near ({}) must be less than far ({})", cam.near, cam.far),
        });
    }
    if groom.scalp.mesh.trim().is_empty() {
        return Err(GroomError::Invalid {
            file: where_is("scalp.mesh"),
            path: "scalp.mesh".into(),
            message: "a scalp mesh path is required".into(),
        });
    }
    if groom.outputs.layers.is_empty() {
        return Err(GroomError::Invalid {
            file: where_is("outputs.layers"),
            path: "outputs.layers".into(),
            message: "at least one output layer is required (e.g. [\"beauty\"])".into(),
        });
    }
    // Layer names and counts are checked here, with the location, so `check` refuses what `render` would.
    super::outputs::requested(groom).map_err(|message| GroomError::Invalid {
        file: where_is("outputs.layers"),
        path: "outputs.layers".into(),
        message,
    })?;
    super::animation::validate_keys(groom, &|i, field| where_is(&format!("animation.keys[{i}].{field}")))?;
    validate_instances(groom, where_is)?;
    Ok(())
}

/// Every crowd placement finite and in range, and not too many of them.
fn validate_instances(groom: &Groom, where_is: &dyn Fn(&str) -> String) -> Result<()> {
    let list = &groom.crowd.instances;
    if list.len() > schema::MAX_INSTANCES {
        return Err(GroomError::Invalid {
            file: where_is("crowd.instances"),
            path: "crowd.instances".into(),
            message: format!(
                "{} placements; at most {} are allowed",
                list.len(),
                schema::MAX_INSTANCES
            ),
        });
    }
    for (i, inst) in list.iter().enumerate() {
        let fields: [(&str, Vec<f32>, f32, f32); 3] = [
            ("translate", inst.translate.to_vec(), -1e6, 1e6),
            ("rotate", inst.rotate.to_vec(), -3600.0, 3600.0),
            ("scale", vec![inst.scale], 1e-3, 1e3),
        ];
        for (field, values, lo, hi) in fields {
            if let Some(v) = values.iter().find(|v| !(v.is_finite() && (lo..=hi).contains(*v))) {
                let path = format!("crowd.instances[{i}].{field}");
                return Err(GroomError::Invalid {
                    file: where_is(&path),
                    message: format!(
                        "`{}` is out of range for {path}: {lo} ..= {hi}",
                        format_value(*v as f64)
                    ),
                    path,
                });
            }
        }
    }
    Ok(())
}

fn format_value(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else {
        format!("{v}")
    }
}

/// One override of a groom field, typed: a `comb schema` path and its value, as `--set PATH=VALUE` writes it. Code that
/// builds grooms (the bench's cases) holds these and reads them back by path, never by parsing `PATH=VALUE` text.
#[derive(Clone, Debug, PartialEq)]
pub struct Set {
    /// The field's schema path (`strands.radius`).
    pub path: &'static str,
    /// Its value as `--set` takes it (`0.002`, `(0, 5, 5)`, `depth_peel`).
    pub value: String,
}

impl Set {
    /// Set `path` to `value`.
    pub fn new(path: &'static str, value: impl std::fmt::Display) -> Set {
        Set {
            path,
            value: value.to_string(),
        }
    }

    /// As `--set` arguments, for [`load_text`] and [`super::open`].
    pub fn args(sets: &[Set]) -> Vec<String> {
        sets.iter().map(Set::to_string).collect()
    }
}

impl std::fmt::Display for Set {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}={}", self.path, self.value)
    }
}

/// Apply one `PATH=VALUE` override, with the same paths as `comb schema`.
/// Numeric values accept `1.5` or `(1, 2, 3)`; enums their RON names; paths plain text; Option fields `None` and
/// `Some(VALUE)` as `comb schema` prints them (or a bare VALUE); lists are comma separated.
pub fn apply_override(groom: &mut Groom, arg: &str) -> Result<String> {
    let err = |message: String| GroomError::Override {
        arg: arg.to_string(),
        message,
    };
    let (path, value) = arg
        .split_once('=')
        .ok_or_else(|| err("expected PATH=VALUE, e.g. strands.radius=0.002".into()))?;
    let (path, value) = (path.trim(), value.trim());
    let path = match schema::renamed_fields().iter().find(|(old, _)| *old == path) {
        Some(&(old, new)) => {
            schema::note_renamed(new, old, new);
            new
        }
        None => path,
    };
    let Some(spec) = schema::field(path) else {
        let hint = nearest(path, schema::fields().iter().map(|f| f.path))
            .map(|n| format!("; did you mean `{n}`?"))
            .unwrap_or_default();
        return Err(err(format!("unknown field `{path}`{hint} (see `comb schema`)")));
    };
    // A number-or-auto field (shadows.map_size) reads the word itself.
    if value == "auto" && spec.ty.ends_with(" or auto") {
        return set_json(groom, path, serde_json::Value::String(value.into()), arg);
    }
    if let Some(set) = spec.set {
        let body = value.trim_start_matches('(').trim_end_matches(')');
        let parts: Vec<f64> = body
            .split(',')
            .map(|s| parse_number(s.trim()))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| err(format!("`{value}` is not a number (type {})", spec.ty)))?;
        // A number-or-auto field set to auto has no components; it still takes one number.
        let want = spec.get.map(|g| g(groom).len()).unwrap_or(1).max(1);
        if parts.len() != want {
            return Err(err(format!("{path} takes {want} number(s), got {}", parts.len())));
        }
        if spec.integer && parts.iter().any(|v| v.fract() != 0.0 || *v < 0.0) {
            return Err(err(format!("{path} takes a non-negative integer, got `{value}`")));
        }
        // An integer past what the field holds is an error quoting what was typed, never silently clamped.
        let largest = spec.range.map_or(u32::MAX as f64, |(_, hi)| hi.min(u32::MAX as f64));
        if spec.integer && parts.iter().any(|v| *v > largest) {
            let range = spec
                .range
                .map(|(lo, hi)| format!("allowed {lo} ..= {hi}"))
                .unwrap_or_else(|| format!("at most {}", u32::MAX));
            return Err(err(format!("`{value}` is out of range for {path}: {range}")));
        }
        if parts.iter().any(|v| !v.is_finite()) {
            return Err(GroomError::NotFinite {
                file: "--set".into(),
                path: path.into(),
                value: value.into(),
            });
        }
        set(groom, &parts);
        return Ok(path.to_string());
    }
    if spec.ty == "Vec<Instance>" {
        // A RON list: --set 'crowd.instances=[(translate: (2, 0, 0)), (translate: (-2, 0, 0), rotate: (0, 45, 0))]'.
        groom.crowd.instances = ron_options()
            .from_str(value)
            .map_err(|e| err(format!("{} (a RON list of (translate, rotate, scale))", e.code)))?;
        return Ok(path.to_string());
    }
    if spec.ty == "Vec<Key>" {
        // A RON list, as the file writes it: --set 'animation.keys=[(path: "light.intensity", frame: 1, value: 2)]'.
        groom.animation.keys = ron_options()
            .from_str(value)
            .map_err(|e| err(format!("{} (a RON list of (path, frame, value, interp))", e.code)))?;
        return Ok(path.to_string());
    }
    // An Option field reads the schema's own spellings: `None` (or `none`, or nothing) clears it, `Some(VALUE)` sets
    // it; a bare VALUE is `Some` too. What is inside `Some(...)` is checked as the field's own type below.
    let (ty, value) = match spec.ty.strip_prefix("Option<").and_then(|t| t.strip_suffix('>')) {
        Some(inner) => match option_value(value).map_err(|m| err(format!("{path}: {m}")))? {
            None => return set_json(groom, path, serde_json::Value::Null, arg),
            Some(v) => (inner, v),
        },
        None => (spec.ty.as_str(), value.to_string()),
    };
    let value = value.as_str();
    let json_value = match ty {
        "bool" => match value {
            "true" => serde_json::Value::Bool(true),
            "false" => serde_json::Value::Bool(false),
            _ => return Err(err(format!("{path} takes true or false, got `{value}`"))),
        },
        "Vec<String>" => serde_json::Value::Array(
            value
                .split(',')
                .map(|s| serde_json::Value::String(s.trim().to_string()))
                .filter(|v| v != "")
                .collect(),
        ),
        _ if !spec.choices.is_empty()
            && !spec.choices.contains(&value)
            && !spec.renamed.iter().any(|r| r.0 == value) =>
        {
            let hint = nearest(value, spec.choices.iter().copied())
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            return Err(err(format!(
                "`{value}` is not allowed for {path}{hint} (allowed: {})",
                spec.choices.join(", ")
            )));
        }
        _ => serde_json::Value::String(value.to_string()),
    };
    set_json(groom, path, json_value, arg)
}

/// The value of an Option field as `--set` spells it: `Ok(None)` for `None`, `none` or nothing; `Ok(Some(inner))` for
/// `Some(inner)`, `Some("inner")`, `"inner"` or a bare `inner` (a file named None is `Some("None")` or `./None`).
fn option_value(value: &str) -> std::result::Result<Option<String>, String> {
    if value.is_empty() || value == "None" || value == "none" {
        return Ok(None);
    }
    let inner = match value.strip_prefix("Some").map(str::trim_start) {
        Some(rest) if rest.starts_with('(') => rest[1..]
            .strip_suffix(')')
            .map(str::trim)
            .ok_or_else(|| format!("`{value}` has no closing `)` (write None or Some(\"VALUE\"))"))?,
        _ => value,
    };
    if inner.is_empty() {
        return Err(format!("`{value}` holds no value (write None or Some(\"VALUE\"))"));
    }
    if inner.starts_with('"') {
        return ron::from_str::<String>(inner)
            .map(Some)
            .map_err(|e| format!("`{inner}` is not a quoted string ({})", e.code));
    }
    Ok(Some(inner.to_string()))
}

/// Set the field at `path` to a JSON value and read the groom back through serde (its own checks and defaults).
fn set_json(groom: &mut Groom, path: &str, json_value: serde_json::Value, arg: &str) -> Result<String> {
    let err = |message: String| GroomError::Override {
        arg: arg.to_string(),
        message,
    };
    let mut tree = serde_json::to_value(&*groom).map_err(|e| err(e.to_string()))?;
    let mut slot = &mut tree;
    for key in path.split('.') {
        let map = slot
            .as_object_mut()
            .ok_or_else(|| err(format!("`{path}` is not a field")))?;
        slot = map.entry(key.to_string()).or_insert(serde_json::Value::Null);
    }
    *slot = json_value;
    *groom = serde_json::from_value(tree).map_err(|e| err(e.to_string()))?;
    if let (Some(hair_type), "hair_type") = (groom.hair_type, path) {
        apply_settings(groom, hair_type.settings())?;
    }
    if let (Some(preset), "preset") = (groom.preset, path) {
        apply_settings(groom, preset.settings())?;
    }
    Ok(path.to_string())
}

fn parse_number(s: &str) -> Option<f64> {
    match s.to_ascii_lowercase().as_str() {
        "nan" => Some(f64::NAN),
        "inf" | "+inf" | "infinity" => Some(f64::INFINITY),
        "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
        _ => s.parse().ok(),
    }
}

/// Groom bytes as text: a leading UTF-8 byte-order mark is dropped; a byte that is not UTF-8 is an error at its line
/// and column.
pub fn utf8(bytes: Vec<u8>, file: &str) -> Result<String> {
    let bytes = match bytes.strip_prefix(b"\xEF\xBB\xBF") {
        Some(rest) => rest.to_vec(),
        None => bytes,
    };
    String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = valid.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let col = String::from_utf8_lossy(&valid[line_start..]).chars().count() + 1;
        GroomError::Syntax {
            file: file.to_string(),
            line,
            col,
            message: format!(
                "byte 0x{:02X} is not UTF-8 (a groom is UTF-8 RON text)",
                e.as_bytes()[valid.len()]
            ),
        }
    })
}

/// The warning for an old spelling: where it was written and its name now (a field, or a value of one).
pub fn renamed_warning(renamed: &schema::Renamed, where_is: &dyn Fn(&str) -> String) -> String {
    let schema::Renamed { path, old, new } = renamed;
    if old.contains('.') {
        format!(
            "{}: `{old}` is now called `{new}` (the old name is still read)",
            where_is(old)
        )
    } else {
        format!(
            "{}: {path} `{old}` is now called `{new}` (the old name is still read)",
            where_is(path)
        )
    }
}

/// Parse, apply overrides and validate groom text from `origin`.
pub fn load_text(text: &str, origin: Origin, overrides: &[String]) -> Result<LoadedGroom> {
    load_text_named(text, origin, overrides, None)
}

/// [`load_text`], with errors naming `name` instead of the origin (a baked file's embedded groom: the user has the
/// baked file, not the groom it was baked from).
pub fn load_text_named(text: &str, origin: Origin, overrides: &[String], name: Option<&str>) -> Result<LoadedGroom> {
    let text = text.strip_prefix('\u{FEFF}').unwrap_or(text);
    let name = name.map(str::to_string).unwrap_or_else(|| origin.display_name());
    schema::take_renamed();
    let mut groom = parse(text, &name)?;
    for &(old, new) in schema::renamed_fields() {
        if locate(text, old).is_some() {
            schema::note_renamed(new, old, new);
        }
    }
    let mut overridden = Vec::new();
    for arg in overrides {
        let path = apply_override(&mut groom, arg)?;
        // An old field name typed in `--set` is found under it too (its warning names the override).
        if let Some((typed, _)) = arg.split_once('=').filter(|(typed, _)| typed.trim() != path) {
            overridden.push((typed.trim().to_string(), arg.clone()));
        }
        overridden.push((path, arg.clone()));
    }
    let where_is = |path: &str| -> String {
        // A list entry's field (`animation.keys[0].value`) comes from the override of its list, when there is one.
        let list = path.split_once('[').map_or(path, |(list, _)| list);
        if let Some((_, arg)) = overridden.iter().rev().find(|(p, _)| p == path || p == list) {
            return format!("--set {arg}");
        }
        // An entry that leaves the field out (a default) is located at its list.
        match locate(text, path).or_else(|| locate(text, list)) {
            Some((line, col)) => format!("{name}:{line}:{col}"),
            None => name.clone(),
        }
    };
    validate(&groom, &where_is)?;
    for renamed in schema::take_renamed() {
        eprintln!("warning: {}", renamed_warning(&renamed, &where_is));
    }
    Ok(LoadedGroom { groom, origin })
}

/// Load a groom file from disk.
pub fn load_file(path: &Path, overrides: &[String]) -> Result<LoadedGroom> {
    let bytes = super::read::read_regular(path, super::read::MAX_GROOM_BYTES).map_err(|source| GroomError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let text = utf8(bytes, &path.display().to_string())?;
    load_text(&text, Origin::File(path.to_path_buf()), overrides)
}

/// Load the embedded default groom.
pub fn load_default(overrides: &[String]) -> Result<LoadedGroom> {
    load_text(DEFAULT_GROOM, Origin::Embedded, overrides)
}

/// The groom as pretty RON with stable field order (for saving and for baked files).
pub fn to_ron(groom: &Groom) -> String {
    let config = ron::ser::PrettyConfig::new()
        .depth_limit(3)
        .struct_names(false)
        .separate_tuple_members(false);
    ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .to_string_pretty(groom, config)
        .expect("a Groom always serialises")
}
