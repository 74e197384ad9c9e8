//! Benchmark statistics: samples in; median/min/max summaries, image errors against a reference, the Pareto front and least-squares fits out (pure CPU, unit-tested).

use crate::export::exr::{self, Part};

/// Median, minimum and maximum of a set of samples (milliseconds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Median (the upper median for an even count).
    pub median: f64,
    /// Smallest sample.
    pub min: f64,
    /// Largest sample.
    pub max: f64,
    /// How many samples.
    pub runs: usize,
}

/// Summarise samples; `None` when there are none.
pub fn summarize(samples: &[f64]) -> Option<Summary> {
    if samples.is_empty() {
        return None;
    }
    let mut v = samples.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    Some(Summary {
        median: v[v.len() / 2],
        min: v[0],
        max: v[v.len() - 1],
        runs: v.len(),
    })
}

/// The error of one image layer against the reference's.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerError {
    /// EXR part name (`beauty`, `alpha`, `depth`, `shadow`).
    pub layer: String,
    /// Root mean square error over every channel and pixel.
    pub rmse: f64,
    /// PSNR in dB with peak 1.0 (infinite when identical).
    pub psnr_db: f64,
    /// Largest absolute difference.
    pub max_abs: f64,
}

/// Per-part error of `parts` against `reference` (parts both share), channels pooled: the numbers `comb compare` prints, per part.
pub fn layer_errors(parts: &[Part], reference: &[Part]) -> Result<Vec<LayerError>, String> {
    let rows = exr::compare(parts, reference, None)?;
    let mut out: Vec<LayerError> = Vec::new();
    for part in parts {
        let mine: Vec<_> = rows.iter().filter(|r| r.part == part.name).collect();
        if mine.is_empty() {
            continue;
        }
        let mse = mine.iter().map(|r| r.rmse * r.rmse).sum::<f64>() / mine.len() as f64;
        out.push(LayerError {
            layer: part.name.clone(),
            rmse: mse.sqrt(),
            psnr_db: if mse > 0.0 { -10.0 * mse.log10() } else { f64::INFINITY },
            max_abs: mine.iter().map(|r| r.max_abs).fold(0.0, f64::max),
        });
    }
    Ok(out)
}

/// Mean Rec. 709 luminance and mean alpha of a premultiplied RGBA image, every pixel (over black, so empty pixels count 0).
pub fn mean_luminance_alpha(rgba: &[f32]) -> (f64, f64) {
    let n = (rgba.len() / 4).max(1) as f64;
    let (l, a) = rgba.chunks_exact(4).fold((0.0, 0.0), |(l, a), p| {
        (
            l + 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64,
            a + p[3] as f64,
        )
    });
    (l / n, a / n)
}

/// `a / b`, NaN when `b` is not positive (a ratio of means of images that hold nothing is no number).
pub fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 {
        a / b
    } else {
        f64::NAN
    }
}

/// Indices of the points on the Pareto front of (time, error), both minimised, sorted by time.
/// A point is on the front when no other point is at least as fast and at least as accurate and better in one.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let dominated = |i: usize| {
        let (ti, ei) = points[i];
        points
            .iter()
            .enumerate()
            .any(|(j, &(tj, ej))| j != i && tj <= ti && ej <= ei && (tj < ti || ej < ei))
    };
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].0.is_finite() && points[i].1.is_finite() && !dominated(i))
        .collect();
    front.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    front
}

/// A straight line `y = intercept + slope x` fitted by least squares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// Value at x = 0.
    pub intercept: f64,
    /// Change of y per unit of x.
    pub slope: f64,
    /// Coefficient of determination (1: every point on the line).
    pub r2: f64,
}

/// Least-squares line through the points; `None` with fewer than two distinct x.
pub fn fit_line(points: &[(f64, f64)]) -> Option<Fit> {
    let n = points.len() as f64;
    let mean_x = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    if points.len() < 2 || sxx <= 0.0 || !sxx.is_finite() {
        return None;
    }
    let slope = sxy / sxx;
    let intercept = mean_y - slope * mean_x;
    let ss_res: f64 = points.iter().map(|p| (p.1 - intercept - slope * p.0).powi(2)).sum();
    let ss_tot: f64 = points.iter().map(|p| (p.1 - mean_y).powi(2)).sum();
    Some(Fit {
        intercept,
        slope,
        r2: if ss_tot > 0.0 { 1.0 - ss_res / ss_tot } else { 1.0 },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_is_median_min_max() {
        let s = summarize(&[5.0, 1.0, 3.0, 9.0]).unwrap();
        assert_eq!((s.median, s.min, s.max, s.runs), (5.0, 1.0, 9.0, 4));
        assert_eq!(summarize(&[2.0]).unwrap().median, 2.0);
        assert!(summarize(&[]).is_none());
    }

    #[test]
    fn pareto_front_drops_dominated_points() {
        // (time, error): 1 is dominated by 0 (slower and worse); 3 ties 2 in time but is worse.
        let pts = [
            (1.0, 0.5),
            (2.0, 0.6),
            (3.0, 0.1),
            (3.0, 0.2),
            (10.0, 0.0),
            (0.5, f64::NAN),
        ];
        assert_eq!(pareto_front(&pts), vec![0, 2, 4]);
    }

    #[test]
    fn fit_recovers_a_line() {
        let pts: Vec<(f64, f64)> = (0..6)
            .map(|i| (i as f64 * 1000.0, 3.0 + 0.002 * i as f64 * 1000.0))
            .collect();
        let f = fit_line(&pts).unwrap();
        assert!(
            (f.slope - 0.002).abs() < 1e-12 && (f.intercept - 3.0).abs() < 1e-9 && (f.r2 - 1.0).abs() < 1e-12,
            "{f:?}"
        );
        let noisy = [(0.0, 1.0), (1.0, 2.0), (2.0, 2.0), (3.0, 5.0)];
        let f = fit_line(&noisy).unwrap();
        assert!(f.r2 > 0.7 && f.r2 < 1.0, "{f:?}");
        assert!(fit_line(&[(1.0, 1.0), (1.0, 2.0)]).is_none());
    }

    #[test]
    fn mean_luminance_and_alpha_weigh_every_pixel() {
        let img = [
            1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.5, 0.0, 0.0, 1.0, 0.5,
        ];
        let (l, a) = mean_luminance_alpha(&img);
        assert!((l - (1.0 + 0.5 * 0.2126 + 0.0722) / 4.0).abs() < 1e-9, "{l}");
        assert!((a - 0.5).abs() < 1e-12, "{a}");
        assert_eq!(mean_luminance_alpha(&[]), (0.0, 0.0));
        assert!(ratio(1.0, 0.0).is_nan() && ratio(3.0, 2.0) == 1.5);
    }

    #[test]
    fn layer_errors_pool_channels_per_part() {
        let a = vec![
            Part::rgba("beauty", 1, 2, &[0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0], true),
            Part::single("depth", 1, 2, "Z", vec![1.0, 1.0], false),
        ];
        let b = vec![
            Part::rgba("beauty", 1, 2, &[0.0; 8], true),
            Part::single("depth", 1, 2, "Z", vec![1.0, 1.0], false),
        ];
        let e = layer_errors(&a, &b).unwrap();
        assert_eq!(e.len(), 2);
        assert!(
            (e[0].rmse - 0.5f64.sqrt()).abs() < 1e-12 && e[0].max_abs == 1.0,
            "{e:?}"
        );
        assert!((e[0].psnr_db - 10.0 * 2.0f64.log10()).abs() < 1e-9);
        assert_eq!((e[1].rmse, e[1].psnr_db), (0.0, f64::INFINITY));
    }
}
