//! `comb compare`: two EXR files in; RMSE, PSNR (peak 1.0) and max absolute error per part and channel out.

use super::CompareArgs;
use crate::groom::GroomError;
use std::path::Path;

/// `comb compare`: read both images, refuse different sizes, print one row per channel.
pub fn run(args: CompareArgs) -> anyhow::Result<()> {
    let CompareArgs { a, b, layer } = args;
    let read = |p: &Path| {
        crate::export::exr::read_parts(p).map_err(|e| GroomError::Invalid {
            file: p.display().to_string(),
            path: "exr".into(),
            message: e.to_string(),
        })
    };
    let ((wa, ha, pa), (wb, hb, pb)) = (read(&a)?, read(&b)?);
    if (wa, ha) != (wb, hb) {
        return Err(GroomError::Invalid {
            file: b.display().to_string(),
            path: "exr".into(),
            message: format!("size {wb}x{hb} differs from {wa}x{ha}"),
        }
        .into());
    }
    let rows = crate::export::exr::compare(&pa, &pb, layer.as_deref()).map_err(|message| GroomError::Invalid {
        file: format!("{} vs {}", a.display(), b.display()),
        path: if layer.is_some() {
            "--layer".into()
        } else {
            "parts".into()
        },
        message,
    })?;
    println!(
        "{:<12} {:<8} {:>12} {:>10} {:>12}",
        "part", "channel", "rmse", "psnr dB", "max abs"
    );
    for r in rows {
        println!(
            "{:<12} {:<8} {:>12.6e} {:>10.2} {:>12.6e}",
            r.part, r.channel, r.rmse, r.psnr_db, r.max_abs
        );
    }
    Ok(())
}
