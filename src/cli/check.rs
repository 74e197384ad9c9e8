//! `comb check`: a groom or baked file in; its counts and estimated GPU memory out, exit 2 where `render` would refuse it.

use super::{bake_scene, open, GroomArgs};
use crate::groom::{self, Input};
use crate::render::output::gpu_memory_estimate;

/// `comb check`: validate, print the report, refuse what `render` would refuse.
pub fn run(groom: GroomArgs) -> anyhow::Result<()> {
    let input = open(&groom)?;
    let loaded = input.groom();
    // The scalp is measured (every check, nothing copied) before it is loaded: a scene too large is refused first.
    let scalp = groom::scalp_size(loaded)?;
    if let Input::Groom(_) = input {
        groom::load_hair_map(loaded)?;
    }
    // What `render` would refuse, `check` refuses too; with the guides' own count once they are read.
    let name = loaded.origin.display_name();
    crate::render::output::preflight(&loaded.groom, input.guide_count(), false, scalp, &name, None)?;
    let mesh = groom::load_mesh(loaded)?;
    // Imported guides are counted by reading (and binding) the file: a bad curves file fails `check` too.
    let (guides, looks_along) = match &input {
        Input::Groom(g) if g.groom.guides.source.is_some() => {
            let scene = bake_scene(Input::Groom(g.clone()))?;
            (scene.guides.count(), scene.guides.looks_along())
        }
        Input::Baked(_, set) => (set.count(), set.looks_along()),
        _ => (input.guide_count(), false),
    };
    print!("{}", check_report(&input, guides, looks_along, scalp));
    if let Some(a) = &mesh.animation {
        let fps = loaded.groom.dynamics.fps as f64;
        println!(
            "scalp animation: `{}` ({}), keys {:.3} - {:.3} s: frames {:.1} - {:.1} at dynamics.fps {fps}",
            a.name,
            a.index,
            a.span_s.0,
            a.span_s.1,
            a.span_s.0 * fps,
            a.span_s.1 * fps
        );
    }
    crate::render::output::preflight(&loaded.groom, guides, looks_along, scalp, &name, None)?;
    if let Some(peak) = crate::render::output::peak_memory() {
        println!(
            "peak memory of this check (read, bake, bind): {:.1} MiB",
            peak as f64 / (1 << 20) as f64
        );
    }
    Ok(())
}

/// `comb check`: counts and estimated memory.
pub fn check_report(input: &Input, guides: usize, looks_along: bool, scalp: crate::groom::mesh::MeshSize) -> String {
    let loaded = input.groom();
    let g = &loaded.groom;
    let kind = if matches!(input, Input::Baked(..)) {
        "baked guides"
    } else {
        "groom"
    };
    let strands = guides as u64 * g.strands.drawn_per_guide() as u64;
    let mut out = format!("ok: {} ({kind})\n", loaded.origin.display_name());
    out += &format!("guides:    {guides} x {} control points\n", g.guides.control_points);
    out += &format!("strands:   {strands} ({} per guide)\n", g.strands.per_guide);
    out += &format!(
        "vertices:  {} ({} per strand)\n",
        strands * g.strands.vertices as u64,
        g.strands.vertices
    );
    let memory = gpu_memory_estimate(g, guides, looks_along, scalp, None);
    let total: u64 = memory.iter().map(|(_, b)| b).sum();
    out += &format!("estimated GPU memory: {:.1} MiB", total as f64 / (1 << 20) as f64);
    if let Some(available) = crate::render::output::available_memory() {
        out += &format!(
            " (this machine has {:.1} MiB available)",
            available as f64 / (1 << 20) as f64
        );
    }
    out += "\n";
    for (name, bytes) in memory {
        out += &format!("  {name:<58} {:>10.1} MiB\n", bytes as f64 / (1 << 20) as f64);
    }
    out
}
