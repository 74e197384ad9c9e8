//! `comb export-abc`: a groom in; its guides (or, with --strands, every interpolated strand) out as one Alembic ICurves object (.abc, Ogawa).

use super::{bake_scene, check_outputs, open, ExportAbcArgs};
use crate::export::abc;
use crate::export::curves::{guide_curves, strand_curves};
use crate::render::output::write_file as write;

/// `comb export-abc`: bake the scene and write its curves as one .abc archive.
pub fn run(args: ExportAbcArgs) -> anyhow::Result<()> {
    let ExportAbcArgs { groom, output, strands } = args;
    let input = open(&groom)?;
    check_outputs(&[Some(&output)], &groom, input.groom())?;
    if strands {
        crate::render::output::preflight_strands_of(&input)?;
    }
    let scene = bake_scene(input)?;
    let (curves, info) = if strands {
        (strand_curves(&scene), ("strands", abc::CurveKind::Linear))
    } else {
        (guide_curves(&scene), ("guides", abc::CurveKind::CatmullRom))
    };
    let info = abc::ArchiveInfo {
        object_name: info.0.into(),
        kind: info.1,
        description: format!("comb export of {}", scene.loaded.origin.display_name()),
    };
    write(&output, &abc::to_abc(&curves, &info))?;
    eprintln!("wrote {} curves -> {}", curves.vertex_counts.len(), output.display());
    Ok(())
}
