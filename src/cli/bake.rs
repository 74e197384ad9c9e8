//! `comb bake`: a groom in; its placed and styled guides (and, with --strands, every interpolated strand) out as baked guide files.

use super::{bake_scene, check_outputs, open, BakeArgs};
use crate::export::curves::strands_as_baked;
use crate::groom;
use crate::render::output::write_files;
use std::path::Path;

/// `comb bake`: bake the scene and write the guide file (and the strand file) together.
pub fn run(args: BakeArgs) -> anyhow::Result<()> {
    let BakeArgs { groom, output, strands } = args;
    let input = open(&groom)?;
    check_outputs(&[Some(&output), strands.as_ref()], &groom, input.groom())?;
    if strands.is_some() {
        crate::render::output::preflight_strands_of(&input)?;
    }
    let scene = bake_scene(input)?;
    let guides = groom::baked::encode(&groom::to_baked(&scene));
    let strand_bytes = strands
        .as_ref()
        .map(|_| groom::baked::encode(&strands_as_baked(&scene)));
    let mut files: Vec<(&Path, &[u8])> = vec![(&output, &guides)];
    if let (Some(path), Some(bytes)) = (&strands, &strand_bytes) {
        files.push((path, bytes));
    }
    write_files(&files)?;
    eprintln!(
        "baked {} guides x {} control points -> {}",
        scene.guides.count(),
        scene.guides.control_points,
        output.display()
    );
    Ok(())
}
