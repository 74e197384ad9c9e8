//! Animation keys, the data only: `(path, frame, value, interp)` as the groom file writes them in `animation.keys`.
//! Below both schema.rs (whose `animation` section holds them) and animation.rs (which samples them by frame).

use serde::{Deserialize, Serialize};

/// How a keyed value moves from one key to the next.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Interp {
    /// Straight line between the two keys.
    #[default]
    Linear,
    /// Smoothstep (3t² - 2t³): eases out of this key and into the next, never past either value.
    Smooth,
}

/// A key's value: one number, or a tuple for vector fields (`(0, 5, 5)`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum KeyValue {
    /// A scalar field's value.
    Scalar(f64),
    /// A vector field's components.
    Vector(Vec<f64>),
}

impl KeyValue {
    /// The components.
    pub fn components(&self) -> Vec<f64> {
        match self {
            KeyValue::Scalar(v) => vec![*v],
            KeyValue::Vector(v) => v.clone(),
        }
    }
}

/// One key: `(path: "light.intensity", frame: 1, value: 1.0, interp: smooth)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Key {
    /// A numeric field's schema path (`comb schema`), as `--set` takes it.
    pub path: String,
    /// The frame the field has this value at.
    pub frame: u32,
    /// The value (a number, or a tuple for vector fields).
    pub value: KeyValue,
    /// How the value moves from this key to the next key of the same path.
    #[serde(default)]
    pub interp: Interp,
}
