//! `comb export-usd`: a groom in; its guides (or, with --strands, every interpolated strand) out as USD BasisCurves (.usda), with --scene the scalp mesh, camera and light too.

use super::{bake_scene, check_outputs, open, ExportUsdArgs};
use crate::export::curves::{guide_curves, strand_curves};
use crate::export::usd;
use crate::render::output::write_file as write;

/// `comb export-usd`: bake the scene and write its curves (and shot) as one .usda stage.
pub fn run(args: ExportUsdArgs) -> anyhow::Result<()> {
    let ExportUsdArgs {
        groom,
        output,
        strands,
        scene: scene_too,
    } = args;
    let input = open(&groom)?;
    check_outputs(&[Some(&output)], &groom, input.groom())?;
    if strands {
        crate::render::output::preflight_strands_of(&input)?;
    }
    let scene = bake_scene(input)?;
    let curves = if strands {
        strand_curves(&scene)
    } else {
        guide_curves(&scene)
    };
    let info = usd::StageInfo {
        prim_name: if strands { "strands".into() } else { "guides".into() },
        meters_per_unit: 1.0,
        doc: format!(
            "comb {} export of {}",
            env!("CARGO_PKG_VERSION"),
            scene.loaded.origin.display_name()
        ),
    };
    let g = &scene.loaded.groom;
    let shot = usd::Shot {
        mesh: &scene.mesh,
        camera: &g.camera,
        light: &g.light,
        aspect: g.outputs.width as f32 / g.outputs.height as f32,
    };
    write(
        &output,
        usd::to_usda(&curves, &info, scene_too.then_some(&shot)).as_bytes(),
    )?;
    eprintln!("wrote {} curves -> {}", curves.vertex_counts.len(), output.display());
    Ok(())
}
