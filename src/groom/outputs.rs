//! Output layers: the names `outputs.layers` and `--layers` take in; `Layer` values, checked against what the groom's transparency and shadow settings can produce, out.

use super::schema::{Groom, ShadowMethod, TransparencyMethod};

/// An image layer a frame can produce.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Layer {
    /// Composited premultiplied RGBA.
    Beauty,
    /// Coverage of the beauty (its A channel).
    Alpha,
    /// Linear view depth of the nearest surface (camera.far where empty).
    Depth,
    /// One depth-peeling layer's premultiplied RGBA.
    Peel(u32),
    /// One deep opacity map layer (cumulative opacity, light space, shadows.map_size square).
    Opacity(u32),
    /// Transmittance from the light at the nearest surface, seen from the camera (1 where empty).
    Shadow,
    /// The exact transparency composite (fragment lists, or peeling until empty), whatever the groom's method.
    Exact,
    /// Cryptomatte IDs ranked by coverage, from the exact fragments (a flat part of their own).
    Matte(Matte),
    /// The deep image (a separate deep EXR file; `outputs.deep_source` says from which fragments).
    Deep,
}

/// What a Cryptomatte layer names each fragment by.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Matte {
    /// The guide a strand follows (its first in blend mode).
    Guide,
    /// The guide's group (an imported file's groups, or a parting's sides).
    Group,
    /// The strand itself.
    Strand,
}

impl Layer {
    /// Parse a layer name as written in `--layers` and `outputs.layers`.
    pub fn parse(name: &str) -> Result<Layer, String> {
        match name {
            "beauty" => Ok(Layer::Beauty),
            "alpha" => Ok(Layer::Alpha),
            "depth" => Ok(Layer::Depth),
            "shadow" => Ok(Layer::Shadow),
            "exact" => Ok(Layer::Exact),
            "reference" => {
                super::schema::note_renamed("outputs.layers", "reference", "exact");
                Ok(Layer::Exact)
            }
            "crypto_guide" => Ok(Layer::Matte(Matte::Guide)),
            "crypto_group" => Ok(Layer::Matte(Matte::Group)),
            "crypto_strand" => Ok(Layer::Matte(Matte::Strand)),
            "deep" => Ok(Layer::Deep),
            _ => {
                let indexed = |prefix: &str| name.strip_prefix(prefix).and_then(|n| n.parse::<u32>().ok());
                if let Some(i) = indexed("peel.") {
                    Ok(Layer::Peel(i))
                } else if let Some(i) = indexed("opacity.") {
                    Ok(Layer::Opacity(i))
                } else {
                    Err(format!("unknown layer `{name}` (known: beauty, alpha, depth, peel.N, opacity.N, shadow, exact, crypto_guide, crypto_group, crypto_strand, deep)"))
                }
            }
        }
    }

    /// The EXR part name.
    pub fn name(&self) -> String {
        match self {
            Layer::Beauty => "beauty".into(),
            Layer::Alpha => "alpha".into(),
            Layer::Depth => "depth".into(),
            Layer::Peel(i) => format!("peel.{i}"),
            Layer::Opacity(i) => format!("opacity.{i}"),
            Layer::Shadow => "shadow".into(),
            Layer::Exact => "exact".into(),
            Layer::Matte(Matte::Guide) => "crypto_guide".into(),
            Layer::Matte(Matte::Group) => "crypto_group".into(),
            Layer::Matte(Matte::Strand) => "crypto_strand".into(),
            Layer::Deep => "deep".into(),
        }
    }

    /// Channels per pixel of this layer's flat image (4: RGBA, 1: single channel, 0: not a flat image).
    pub fn channels(&self) -> usize {
        match self {
            Layer::Beauty | Layer::Peel(_) | Layer::Exact => 4,
            Layer::Alpha | Layer::Depth | Layer::Opacity(_) | Layer::Shadow => 1,
            Layer::Matte(_) | Layer::Deep => 0,
        }
    }
}

/// The layers a groom asks for, each checked against what its methods produce (duplicates dropped); the error says
/// Whether the groom's layers ask for the deep EXR (written beside the flat one).
pub fn wants_deep(g: &Groom) -> bool {
    g.outputs.layers.iter().any(|l| l.trim() == "deep")
}

/// which name and why.
pub fn requested(g: &Groom) -> Result<Vec<Layer>, String> {
    let mut layers = Vec::new();
    for name in &g.outputs.layers {
        let layer = Layer::parse(name.trim())?;
        if let Layer::Peel(i) = layer {
            match g.transparency.method {
                TransparencyMethod::DepthPeel if i >= g.transparency.layers => {
                    return Err(format!(
                        "`{name}` needs transparency.layers >= {} (it is {})",
                        i + 1,
                        g.transparency.layers
                    ));
                }
                TransparencyMethod::DepthPeel | TransparencyMethod::Exact => {}
                other => {
                    return Err(format!(
                        "`{name}`: transparency.method {other:?} produces no peel layers (use depth_peel or exact)"
                    ))
                }
            }
        }
        if let Layer::Opacity(i) = layer {
            let available = match g.shadows.method {
                ShadowMethod::DeepOpacity => g.shadows.layers,
                ShadowMethod::ManyLayers => super::schema::MANY_LAYERS_SHADOW_LAYERS,
            };
            if i >= available {
                return Err(format!(
                    "`{name}` needs {} deep opacity layers (shadows.layers is {available})",
                    i + 1
                ));
            }
        }
        if layer == Layer::Deep
            && g.outputs.deep_source == super::schema::DeepSource::Peel
            && g.transparency.method != TransparencyMethod::DepthPeel
        {
            return Err(format!("`{name}` from outputs.deep_source = peel needs transparency.method = depth_peel (it is {:?}); deep_source = exact works with every method", g.transparency.method));
        }
        if !layers.contains(&layer) {
            layers.push(layer);
        }
    }
    Ok(layers)
}
