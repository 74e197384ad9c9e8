//! Test modules and shared helpers: groom text, temp dirs, the comb binary.

pub mod alembic;
pub mod architecture;
pub mod baked;
pub mod bench;
pub mod blender;
pub mod cache;
pub mod cli;
pub mod compute_raster;
pub mod deep;
pub mod dynamics;
pub mod extremes;
pub mod farm;
pub mod gpu;
pub mod ground_truth;
pub mod head_animation;
pub mod hostile;
pub mod import;
pub mod interpolate;
pub mod lod;
pub mod look;
pub mod occlusion;
pub mod placement;
pub mod reload;
pub mod schema;
pub mod shadows;
pub mod style;
pub mod transparency;
pub mod usd;
pub mod validation;
#[cfg(feature = "view")]
pub mod view;

use std::path::{Path, PathBuf};

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A groom file under the repo.
pub fn groom_path(name: &str) -> PathBuf {
    repo().join("grooms").join(name)
}

/// Write `text` as `name` in `dir`, returning its path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A groom text whose assets point at the repo's bundled ones (absolute paths), with `body` spliced in.
pub fn groom_text(body: &str) -> String {
    let assets = repo().join("assets");
    format!(
        "(\n    version: 1,\n    scalp: (mesh: \"{}\", hair_map: \"{}\"),\n{body}\n)\n",
        assets.join("sphere.glb").display(),
        assets.join("hairmap.png").display()
    )
}

/// Run the comb binary.
pub fn comb(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_comb"))
        .args(args)
        .output()
        .expect("comb runs")
}

/// The stderr of a run, as text.
pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
