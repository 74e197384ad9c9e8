//! The bench's suites: sizes (full or quick) in; the cases of the seed's experiments (with the thesis's numbers), the accuracy ladder of every knob and the scaling sweeps out.

use crate::groom::schema::Preset;
use crate::groom::Set;
use crate::render::Layer;

/// How big a run is.
#[derive(Clone, Debug)]
pub struct Sizes {
    /// Image size of the seed experiments and the ladder (the thesis: 1920x1080).
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// Guide counts are the thesis's divided by this (1 for the full run).
    pub guide_divisor: u32,
    /// Timed frames per case after the warm-up (seed experiments).
    pub runs: usize,
    /// Image size of the accuracy ladder (its reference frame is the costliest of the run).
    pub ladder_size: (u32, u32),
    /// Timed frames per ladder case after the warm-up.
    pub ladder_runs: usize,
    /// Timed frames per scaling case after the warm-up (a million strands take about a minute a frame on lavapipe).
    pub scaling_runs: usize,
    /// Guides (64 strands each) of the strand-count sweep.
    pub scaling_guides: Vec<u32>,
    /// Image sizes of the resolution sweep.
    pub resolutions: Vec<(u32, u32)>,
    /// Shadow map sizes are the full run's divided by this (at least 16).
    pub map_divisor: u32,
}

impl Sizes {
    /// A full-run shadow map size at these sizes.
    pub fn map(&self, full: u32) -> u32 {
        (full / self.map_divisor).max(16)
    }
}

impl Sizes {
    /// The full run: the thesis's sizes at 1920x1080 (about 15-25 minutes on lavapipe, 2 cores).
    pub fn full() -> Sizes {
        Sizes {
            width: 1920,
            height: 1080,
            guide_divisor: 1,
            runs: 3,
            // Full size: at 960x540 the exact reference's fragment lists (8.4M nodes on lavapipe) overflow into 40-odd peel passes.
            ladder_size: (1920, 1080),
            ladder_runs: 2,
            scaling_runs: 1,
            // 2,560 .. 1,000,000 strands (64 per guide).
            scaling_guides: vec![40, 160, 400, 1600, 4000, 15625],
            resolutions: vec![(480, 270), (960, 540), (1440, 810), (1920, 1080), (2560, 1440)],
            map_divisor: 1,
        }
    }

    /// `--quick`: every suite at tiny sizes, for CI (timings meaningless, every number and file checked).
    pub fn quick() -> Sizes {
        Sizes {
            width: 64,
            height: 36,
            guide_divisor: 100,
            runs: 2,
            ladder_size: (64, 36),
            ladder_runs: 2,
            scaling_runs: 2,
            scaling_guides: vec![1, 2, 4, 8],
            resolutions: vec![(32, 18), (64, 36), (96, 54)],
            map_divisor: 8,
        }
    }
}

/// A thesis measurement: the seed system's frame time for one experiment row.
#[derive(Clone, Copy, Debug)]
pub struct ThesisRow {
    /// Guides.
    pub guides: u32,
    /// Strands per guide.
    pub per_guide: u32,
    /// Hair type preset, for the hair-type experiment.
    pub hair_type: Option<&'static str>,
    /// Frame time the thesis reports (ms).
    pub ms: f64,
    /// Where the number comes from.
    pub table: &'static str,
    /// Further overrides that make the experiment's scene.
    pub extra: &'static [(&'static str, &'static str)],
    /// Shadow map size of the experiment (full run), when it sets one; quick runs shrink it like every other map.
    pub map_size: Option<u32>,
}

/// Hardware and settings of the thesis's numbers.
pub const THESIS_HARDWARE: &str = "GTX 1650, 1920x1080, shadows on, C++/OpenGL (thesis Tables 5.7, 5.8, 5.12, 5.17; 60 s averages); the ancestor's rows: SPEC.md's first measurement of the ancestor (OpenGL, llvmpipe, this kind of machine, another day), not a time to divide by: the ancestor's dated times on its own shot are under the rows";

/// The ancestor's scene (SPEC.md "Numbers to beat"): 20 vertices, radius 0.003, opacity 0.25, 4096^2 deep opacity maps, 2-layer depth peeling.
/// Its 4096^2 maps are the row's `map_size`; the same scene also runs with comb's default 1024^2 maps (at 4096^2 four
/// opacity layers exceed lavapipe's 128 MiB storage binding, so the light's maps take the hardware passes).
pub const ANCESTOR: &[(&str, &str)] = &[
    ("strands.vertices", "20"),
    ("strands.radius", "0.003"),
    ("strands.opacity", "0.25"),
    ("transparency.method", "depth_peel"),
    ("transparency.layers", "2"),
];

/// The seed's experiments (SPEC.md): 25,600 strands from 400..25,600 guides; hair types at 400 x 64; 400..800 guides x 64; and the ancestor's scene with its time measured on this machine.
pub const THESIS: [(&str, ThesisRow); 15] = [
    (
        "guides",
        ThesisRow {
            guides: 400,
            per_guide: 64,
            hair_type: None,
            ms: 17.85,
            table: "thesis Table 5.7",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "guides",
        ThesisRow {
            guides: 800,
            per_guide: 32,
            hair_type: None,
            ms: 33.00,
            table: "thesis Table 5.7",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "guides",
        ThesisRow {
            guides: 1600,
            per_guide: 16,
            hair_type: None,
            ms: 63.69,
            table: "thesis Table 5.7",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "guides",
        ThesisRow {
            guides: 3200,
            per_guide: 8,
            hair_type: None,
            ms: 123.46,
            table: "thesis Table 5.7",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "guides",
        ThesisRow {
            guides: 25600,
            per_guide: 1,
            hair_type: None,
            ms: 1244.93,
            table: "thesis Table 5.8",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "hair_type",
        ThesisRow {
            guides: 400,
            per_guide: 64,
            hair_type: Some("normal"),
            ms: 17.85,
            table: "thesis Table 5.12",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "hair_type",
        ThesisRow {
            guides: 400,
            per_guide: 64,
            hair_type: Some("curly"),
            ms: 20.35,
            table: "thesis Table 5.12",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "hair_type",
        ThesisRow {
            guides: 400,
            per_guide: 64,
            hair_type: Some("long"),
            ms: 18.63,
            table: "thesis Table 5.12",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "hair_type",
        ThesisRow {
            guides: 400,
            per_guide: 64,
            hair_type: Some("long_curly"),
            ms: 22.43,
            table: "thesis Table 5.12",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "strands",
        ThesisRow {
            guides: 500,
            per_guide: 64,
            hair_type: None,
            ms: 21.20,
            table: "thesis Table 5.17",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "strands",
        ThesisRow {
            guides: 600,
            per_guide: 64,
            hair_type: None,
            ms: 25.32,
            table: "thesis Table 5.17",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "strands",
        ThesisRow {
            guides: 700,
            per_guide: 64,
            hair_type: None,
            ms: 28.87,
            table: "thesis Table 5.17",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "strands",
        ThesisRow {
            guides: 800,
            per_guide: 64,
            hair_type: None,
            ms: 31.53,
            table: "thesis Table 5.17",
            extra: &[],
            map_size: None,
        },
    ),
    (
        "ancestor",
        ThesisRow {
            guides: 400,
            per_guide: 64,
            hair_type: None,
            ms: 5276.0,
            table: "SPEC.md: the ancestor's first measurement, another day",
            extra: ANCESTOR,
            map_size: Some(4096),
        },
    ),
    (
        "ancestor",
        ThesisRow {
            guides: 400,
            per_guide: 64,
            hair_type: None,
            ms: 5276.0,
            table: "SPEC.md: the ancestor's first measurement, another day",
            extra: ANCESTOR,
            map_size: None,
        },
    ),
];

/// One seed-experiment case: (group, label, overrides, thesis row).
pub fn seed_cases(sizes: &Sizes) -> Vec<(String, String, Vec<Set>, ThesisRow)> {
    THESIS
        .iter()
        .map(|(group, row)| {
            let guides = (row.guides / sizes.guide_divisor).max(1);
            let mut o = vec![
                Set::new("guides.count", guides),
                Set::new("strands.per_guide", row.per_guide),
            ];
            let map = row.map_size.unwrap_or(1024);
            if sizes.map_divisor > 1 || row.map_size.is_some() {
                o.push(Set::new("shadows.map_size", sizes.map(map)));
            }
            o.extend(row.extra.iter().map(|&(path, value)| Set::new(path, value)));
            let label = match row.hair_type {
                Some(t) => {
                    o.push(Set::new("hair_type", t));
                    format!("{t} ({guides} x {})", row.per_guide)
                }
                None if !row.extra.is_empty() => {
                    format!(
                        "ancestor's scene ({guides} x {}, depth_peel 2, DOM {}^2)",
                        row.per_guide,
                        sizes.map(map)
                    )
                }
                None => format!(
                    "{guides} guides x {} = {} strands",
                    row.per_guide,
                    guides * row.per_guide
                ),
            };
            (group.to_string(), label, o, *row)
        })
        .collect()
}

/// The deep suite, on the groom's own settings at the seed size: (label, overrides, layers). The frame without the deep
/// image, with it from the exact fragment lists and from the depth peel, and the hardware depth peel (whose second layer,
/// `peel.1`, is the "one peel pass" the deep image's cost is measured against).
pub fn deep_cases() -> Vec<(String, Vec<Set>, Vec<Layer>)> {
    let beauty = vec![Layer::Beauty];
    let deep = vec![Layer::Beauty, Layer::Deep];
    vec![
        ("the groom's frame, no deep image".into(), vec![], beauty.clone()),
        (
            "+ deep image, exact (fragment lists)".into(),
            vec![Set::new("outputs.deep_source", "exact")],
            deep.clone(),
        ),
        (
            "+ deep image, from the depth peel".into(),
            vec![
                Set::new("transparency.method", "depth_peel"),
                Set::new("outputs.deep_source", "peel"),
            ],
            deep,
        ),
        (
            "depth_peel 3, hardware raster (one peel pass: peel.1)".into(),
            vec![
                Set::new("transparency.method", "depth_peel"),
                Set::new("transparency.layers", "3"),
                Set::new("transparency.raster", "hardware"),
            ],
            beauty,
        ),
    ]
}

/// The reference configuration every ladder point is scored against: exact transparency, many_layers shadows (64 layers) at 512^2 (full run; larger maps cost the run minutes), the physical fibre model per fragment, 32 vertices, 64 strands per guide.
pub fn reference(sizes: &Sizes) -> Vec<Set> {
    let mut o: Vec<Set> = [
        ("transparency.method", "exact"),
        ("shadows.enabled", "true"),
        ("shadows.method", "many_layers"),
        ("shading.model", "physical"),
        ("shading.rate", "fragment"),
        ("strands.vertices", "32"),
        ("strands.per_guide", "64"),
    ]
    .iter()
    .map(|&(path, value)| Set::new(path, value))
    .collect();
    o.insert(3, Set::new("shadows.map_size", sizes.map(512)));
    if sizes.guide_divisor > 1 {
        o.push(Set::new("guides.count", (400 / sizes.guide_divisor).max(1)));
    }
    o
}

/// The accuracy ladder: (knob, label, overrides on top of [`reference`]); `radius` is the groom's strand radius (for equal hair volume).
pub fn ladder_cases(sizes: &Sizes, radius: f32) -> Vec<(String, String, Vec<Set>)> {
    let mut out: Vec<(String, String, Vec<Set>)> = Vec::new();
    let mut add = |knob: &str, label: String, o: Vec<Set>| out.push((knob.to_string(), label, o));
    add("reference", "reference".into(), vec![]);
    for m in ["opaque", "alpha_blend", "weighted_blended"] {
        add("transparency", m.into(), vec![Set::new("transparency.method", m)]);
    }
    for k in [1, 2, 3, 4, 8] {
        add(
            "transparency",
            format!("depth_peel {k}"),
            vec![
                Set::new("transparency.method", "depth_peel"),
                Set::new("transparency.layers", k),
            ],
        );
    }
    add(
        "shadows",
        "shadows off".into(),
        vec![Set::new("shadows.enabled", "false")],
    );
    for k in [1, 2, 4, 8] {
        add(
            "shadow layers",
            format!("DOM {k} layers"),
            vec![
                Set::new("shadows.method", "deep_opacity"),
                Set::new("shadows.layers", k),
            ],
        );
    }
    // Who rasterizes peeling and the light's maps (auto is compute on a device with 64-bit atomics).
    for raster in ["hardware", "compute"] {
        add(
            "rasterizer",
            format!("depth_peel 3, {raster} raster"),
            vec![
                Set::new("transparency.method", "depth_peel"),
                Set::new("transparency.layers", "3"),
                Set::new("shadows.method", "deep_opacity"),
                Set::new("transparency.raster", raster),
                Set::new("shadows.raster", raster),
            ],
        );
    }
    for step in [1, 4] {
        add(
            "shadow vertex step",
            format!("DOM 4 layers, vertex step {step}"),
            vec![
                Set::new("shadows.method", "deep_opacity"),
                Set::new("shadows.vertex_step", step),
            ],
        );
    }
    for s in [128, 256] {
        add(
            "shadow map size",
            format!("shadow map {}", sizes.map(s)),
            vec![Set::new("shadows.map_size", sizes.map(s))],
        );
    }
    for m in ["kajiya_kay", "seed_marschner"] {
        add("shading model", m.into(), vec![Set::new("shading.model", m)]);
    }
    add(
        "shading rate",
        "rate vertex".into(),
        vec![Set::new("shading.rate", "vertex")],
    );
    for v in [4, 8, 12, 20] {
        add(
            "vertices",
            format!("{v} vertices"),
            vec![Set::new("strands.vertices", v)],
        );
    }
    // Equal hair volume: strands x radius^2 stays that of 64 strands per guide.
    for n in [32u32, 16, 8] {
        let r = radius * (64.0 / n as f32).sqrt();
        add(
            "strands per guide",
            format!("{n} per guide, r x{:.2}", (64.0 / n as f32).sqrt()),
            vec![Set::new("strands.per_guide", n), Set::new("strands.radius", r)],
        );
    }
    for p in Preset::ALL {
        let mut o = vec![Set::new("preset", p.name())];
        // Presets that set a shadow map size get it shrunk in quick runs like every other map (the size read from the
        // groom the preset makes, not from its settings' text).
        if p.settings().iter().any(|(k, _)| *k == "shadows.map_size") {
            if let Ok(g) = crate::groom::load::load_default(&[format!("preset={}", p.name())]) {
                o.push(Set::new(
                    "shadows.map_size",
                    sizes.map(g.groom.shadows.map_size.largest()),
                ));
            }
        }
        add("preset", format!("preset {}", p.name()), o);
    }
    out
}

/// What both scaling sweeps render: unsorted blending without shadows, so a million strands fit the run
/// (and because the renderer's per-vertex shadow pass dispatches more than 65,535 workgroups above about 200,000 strands).
pub fn scaling_base(sizes: &Sizes) -> Vec<Set> {
    vec![
        Set::new("transparency.method", "alpha_blend"),
        Set::new("shadows.enabled", "false"),
        Set::new("shadows.map_size", sizes.map(1024)),
    ]
}

/// The strand-count sweep: (label, overrides) at 64 strands per guide.
pub fn strand_cases(sizes: &Sizes) -> Vec<(String, Vec<Set>)> {
    sizes
        .scaling_guides
        .iter()
        .map(|&g| {
            (
                format!("{} strands", g as u64 * 64),
                vec![Set::new("guides.count", g), Set::new("strands.per_guide", "64")],
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::groom::load;

    #[test]
    fn every_case_is_a_valid_groom() {
        let sizes = Sizes::full();
        let mut all: Vec<Vec<Set>> = seed_cases(&sizes).into_iter().map(|c| c.2).collect();
        all.extend(
            ladder_cases(&sizes, 0.001)
                .into_iter()
                .map(|(_, _, o)| reference(&sizes).into_iter().chain(o).collect()),
        );
        all.extend(strand_cases(&sizes).into_iter().map(|c| c.1));
        for o in all {
            load::load_default(&Set::args(&o)).unwrap_or_else(|e| panic!("{o:?}: {e}"));
        }
        for sizes in [Sizes::full(), Sizes::quick()] {
            let labels: std::collections::HashSet<String> =
                ladder_cases(&sizes, 0.001).into_iter().map(|c| c.1).collect();
            assert_eq!(
                labels.len(),
                ladder_cases(&sizes, 0.001).len(),
                "ladder labels are distinct"
            );
        }
    }

    #[test]
    fn seed_experiments_keep_the_thesis_strand_counts() {
        let cases = seed_cases(&Sizes::full());
        let strands = |i: usize| THESIS[i].1.guides * THESIS[i].1.per_guide;
        assert!(
            (0..5).all(|i| strands(i) == 25_600),
            "the guide experiment holds 25,600 strands"
        );
        assert_eq!(cases.iter().filter(|c| c.0 == "hair_type").count(), 4);
        assert_eq!(strands(12), 51_200);
        assert_eq!(Sizes::full().scaling_guides.last().map(|g| g * 64), Some(1_000_000));
    }
}
