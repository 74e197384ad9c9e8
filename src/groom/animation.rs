//! Animation: a groom and a frame number in; the groom of that frame (turntable yaw, orbiting light, keyed fields) out, a pure function of the two.
//!
//! The `animation` section (schema.rs) holds a turntable (`turntable_degrees` of camera yaw every `period_frames`
//! frames from `start_frame`), a light orbit (the light turned about the vertical axis through `camera.target` by
//! `light_orbit_degrees` over the same period) and keys: `(path, frame, value, interp)` on any numeric schema field,
//! validated against the field table like `--set` (the path must be a numeric field, the value inside its range).
//! Between two keys of a path the value moves by the first key's `interp` (linear, or smooth: a smoothstep, with no
//! overshoot, so a value between two in-range keys stays in range); before the first key and after the last it holds.
//! Everything is computed in f64 from the frame number alone, so any process renders frame f identically.

use super::error::{GroomError, Result};
pub use super::keys::{Interp, Key, KeyValue};
use super::schema::{self, FieldSpec, Groom};

/// Fields a key may not animate: the frame size is one for a whole range (a movie, a farm's outputs), and the
/// animation section does not animate itself.
fn keyable(spec: &FieldSpec) -> std::result::Result<(), String> {
    if spec.path.starts_with("animation.") {
        return Err("the animation section cannot be keyed".into());
    }
    if spec.path.starts_with("outputs.") {
        return Err("the image size is one for the whole frame range and cannot be keyed".into());
    }
    if spec.set.is_none() || spec.range.is_none() {
        return Err(format!(
            "only numeric fields can be keyed; {} is {}",
            spec.path, spec.ty
        ));
    }
    Ok(())
}

/// Check every key against the field table: a keyable numeric path, the field's component count, finite values inside
/// its range (the integer rule of integer fields). `where_is(i, field)` locates key `i`'s `path` or `value` in errors.
pub fn validate_keys(groom: &Groom, where_is: &dyn Fn(usize, &str) -> String) -> Result<()> {
    for (i, key) in groom.animation.keys.iter().enumerate() {
        let at = |field: &str| where_is(i, field);
        let field_path = format!("animation.keys[{i}].path");
        let Some(spec) = schema::field(&key.path) else {
            let numeric = schema::fields().iter().filter(|f| keyable(f).is_ok()).map(|f| f.path);
            let hint = super::error::nearest(&key.path, numeric)
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            return Err(GroomError::Invalid {
                file: at("path"),
                path: field_path,
                message: format!(
                    "unknown field `{}`{hint} (any numeric field of `comb schema` but animation.* and outputs.*)",
                    key.path
                ),
            });
        };
        keyable(spec).map_err(|message| GroomError::Invalid {
            file: at("path"),
            path: field_path.clone(),
            message: format!("`{}`: {message}", key.path),
        })?;
        let values = key.value.components();
        let want = spec.get.map_or(1, |get| get(groom).len()).max(1);
        let value_path = format!("animation.keys[{i}].value ({})", spec.path);
        let shown = if values.len() == 1 {
            format!("{}", values[0])
        } else {
            format!(
                "({})",
                values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", ")
            )
        };
        if values.len() != want {
            return Err(GroomError::Invalid {
                file: at("value"),
                path: value_path,
                message: format!("{} takes {want} number(s), got {shown}", spec.path),
            });
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err(GroomError::NotFinite {
                file: at("value"),
                path: value_path,
                value: shown,
            });
        }
        let (min, max) = spec.range.unwrap_or((f64::MIN, f64::MAX));
        // f32 fields compare at f32 precision, as the loader's range check does.
        let (lo, hi) = if spec.integer {
            (min, max)
        } else {
            (min as f32 as f64, max as f32 as f64)
        };
        let as_field = |v: f64| if spec.integer { v } else { v as f32 as f64 };
        if values.iter().any(|&v| as_field(v) < lo || as_field(v) > hi) {
            let unit = if spec.unit.is_empty() {
                String::new()
            } else {
                format!(" ({})", spec.unit)
            };
            return Err(GroomError::OutOfRange {
                file: at("value"),
                path: value_path,
                value: shown,
                min,
                max,
                unit,
            });
        }
        if spec.integer && values.iter().any(|v| v.fract() != 0.0) {
            return Err(GroomError::Invalid {
                file: at("value"),
                path: value_path,
                message: format!("{} takes an integer, got {shown}", spec.path),
            });
        }
    }
    Ok(())
}

/// The smoothstep ease of `t` in 0..=1.
pub fn smoothstep(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

/// The value of one path's keys at `frame` (keys in any order; equal frames: the last written wins).
pub fn sample(keys: &[&Key], frame: f64) -> Option<Vec<f64>> {
    let mut sorted: Vec<&Key> = keys.to_vec();
    // Stable: of keys on the same frame the last written comes last, and wins below.
    sorted.sort_by_key(|k| k.frame);
    let first = sorted.first()?;
    if frame <= first.frame as f64 {
        return Some(
            sorted
                .iter()
                .rev()
                .find(|k| k.frame == first.frame)
                .unwrap_or(first)
                .value
                .components(),
        );
    }
    for pair in sorted.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if frame < b.frame as f64 && b.frame > a.frame {
            let t = (frame - a.frame as f64) / (b.frame - a.frame) as f64;
            let t = match a.interp {
                Interp::Linear => t,
                Interp::Smooth => smoothstep(t),
            };
            let (va, vb) = (a.value.components(), b.value.components());
            return Some(va.iter().zip(&vb).map(|(x, y)| x + (y - x) * t).collect());
        }
    }
    sorted.last().map(|k| k.value.components())
}

/// True when the groom animates anything.
pub fn is_animated(groom: &Groom) -> bool {
    let a = &groom.animation;
    a.turntable_degrees != 0.0 || a.light_orbit_degrees != 0.0 || !a.keys.is_empty()
}

/// The groom at `frame`: keyed fields set, then the camera yawed and the light turned. The result is validated again by
/// the caller ([`super::load::validate`]): a light orbit can carry a far light past its range.
pub fn at_frame(groom: &Groom, frame: u32) -> Groom {
    let mut g = groom.clone();
    let a = &groom.animation;
    let mut paths: Vec<&str> = a.keys.iter().map(|k| k.path.as_str()).collect();
    paths.sort_unstable();
    paths.dedup();
    for path in paths {
        let keys: Vec<&Key> = a.keys.iter().filter(|k| k.path == path).collect();
        if let (Some(spec), Some(values)) = (schema::field(path), sample(&keys, frame as f64)) {
            if let Some(set) = spec.set {
                set(&mut g, &values);
            }
        }
    }
    let turn = (frame as f64 - a.start_frame as f64) / a.period_frames.max(1) as f64;
    if a.turntable_degrees != 0.0 {
        // Wrapped into -180 ..= 180 so the yaw stays inside camera.yaw's range whatever the frame.
        let yaw = g.camera.yaw as f64 + a.turntable_degrees as f64 * turn;
        g.camera.yaw = ((yaw + 180.0).rem_euclid(360.0) - 180.0) as f32;
    }
    if a.light_orbit_degrees != 0.0 {
        let angle = (a.light_orbit_degrees as f64 * turn).to_radians();
        let (s, c) = angle.sin_cos();
        let centre = g.camera.target.map(|v| v as f64);
        let p = g.light.position.map(|v| v as f64);
        let (dx, dz) = (p[0] - centre[0], p[2] - centre[2]);
        // Turned about +Y in the sense camera yaw turns (a point at yaw y, x = sin y and z = cos y, goes to yaw y + angle).
        g.light.position = [
            (centre[0] + dx * c + dz * s) as f32,
            p[1] as f32,
            (centre[2] - dx * s + dz * c) as f32,
        ];
    }
    g
}
