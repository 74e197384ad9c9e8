//! PNG plots (plotters, bitmap backend): labelled points and lines in, PNG bytes out. Text uses the bundled DejaVu Sans (assets/fonts) through ab_glyph, so no system font lookup is needed.

use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::OnceLock;

/// The bundled font (Bitstream Vera licence: assets/fonts/DejaVuSans-LICENSE.txt).
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
/// The family name plots ask for.
const FAMILY: &str = "sans-serif";
/// Plot size in pixels.
pub const SIZE: (u32, u32) = (1280, 800);

fn register_font() -> Result<(), String> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err("the bundled font does not parse".into())
    }
}

/// One labelled point.
#[derive(Clone, Debug)]
pub struct Point {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// Its label, drawn beside it.
    pub label: String,
    /// Drawn highlighted (e.g. on the Pareto front).
    pub highlight: bool,
}

/// A named polyline.
#[derive(Clone, Debug)]
pub struct Line {
    /// Legend text.
    pub name: String,
    /// Its points, in order.
    pub points: Vec<(f64, f64)>,
    /// Dashed-looking thin line (a fit) instead of a thick one.
    pub thin: bool,
}

/// What a chart shows.
#[derive(Clone, Debug)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Scattered labelled points.
    pub points: Vec<Point>,
    /// Lines (fronts, fits, series).
    pub lines: Vec<Line>,
}

fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if lo > hi {
        (lo, hi) = (1.0, 10.0);
    }
    if log {
        (lo / 1.5, hi * 1.5)
    } else {
        let pad = ((hi - lo) * 0.08).max(hi.abs() * 0.05).max(1e-9);
        ((lo - pad).min(0.0f64.max(lo - pad)), hi + pad)
    }
}

const COLORS: [RGBColor; 5] = [
    RGBColor(200, 40, 40),
    RGBColor(30, 90, 200),
    RGBColor(20, 140, 60),
    RGBColor(160, 90, 10),
    RGBColor(120, 40, 160),
];

/// Draw a chart to PNG bytes.
pub fn png(chart: &Chart) -> Result<Vec<u8>, String> {
    register_font()?;
    let (w, h) = SIZE;
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let xs = chart
            .points
            .iter()
            .map(|p| p.x)
            .chain(chart.lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)));
        let ys = chart
            .points
            .iter()
            .map(|p| p.y)
            .chain(chart.lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)));
        let (x0, x1) = range(xs, chart.log_x);
        let (y0, y1) = range(ys, chart.log_y);
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(&chart.title, (FAMILY, 26))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(80);
        macro_rules! draw {
            ($c:expr) => {{
                let mut c = $c.map_err(|e| e.to_string())?;
                c.configure_mesh()
                    .x_desc(chart.x_label.as_str())
                    .y_desc(chart.y_label.as_str())
                    .label_style((FAMILY, 15))
                    .draw()
                    .map_err(|e| e.to_string())?;
                for (i, line) in chart.lines.iter().enumerate() {
                    let color = COLORS[i % COLORS.len()];
                    let style = if line.thin {
                        color.stroke_width(1)
                    } else {
                        color.stroke_width(3)
                    };
                    c.draw_series(LineSeries::new(
                        line.points
                            .iter()
                            .copied()
                            .filter(|p| p.0.is_finite() && p.1.is_finite()),
                        style,
                    ))
                    .map_err(|e| e.to_string())?
                    .label(line.name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
                    if !line.thin {
                        c.draw_series(
                            line.points
                                .iter()
                                .filter(|p| p.0.is_finite() && p.1.is_finite())
                                .map(|&p| Circle::new(p, 4, color.filled())),
                        )
                        .map_err(|e| e.to_string())?;
                    }
                }
                let visible = chart.points.iter().filter(|p| {
                    p.x.is_finite() && p.y.is_finite() && (!chart.log_x || p.x > 0.0) && (!chart.log_y || p.y > 0.0)
                });
                for p in visible {
                    let color = if p.highlight {
                        COLORS[0]
                    } else {
                        RGBColor(60, 60, 60)
                    };
                    let marker = EmptyElement::at((p.x, p.y))
                        + Circle::new((0, 0), if p.highlight { 6 } else { 4 }, color.filled())
                        + Text::new(p.label.clone(), (8, -7), (FAMILY, 13).into_font().color(&color));
                    c.draw_series(std::iter::once(marker))
                        .map_err(|e| e.to_string())?;
                }
                if !chart.lines.is_empty() {
                    c.configure_series_labels()
                        .background_style(WHITE.mix(0.85))
                        .border_style(BLACK)
                        .label_font((FAMILY, 15))
                        .position(SeriesLabelPosition::UpperLeft)
                        .draw()
                        .map_err(|e| e.to_string())?;
                }
            }};
        }
        match (chart.log_x, chart.log_y) {
            (false, false) => draw!(builder.build_cartesian_2d(x0..x1, y0..y1)),
            (true, false) => draw!(builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1)),
            (false, true) => draw!(builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale())),
            (true, true) => draw!(builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())),
        }
        root.present().map_err(|e| e.to_string())?;
    }
    let mut out = std::io::Cursor::new(Vec::new());
    image::RgbImage::from_raw(w, h, rgb)
        .ok_or("plot size mismatch")?
        .write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    Ok(out.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dark_pixels(png: &[u8], region: (u32, u32, u32, u32)) -> usize {
        let img = image::load_from_memory(png).unwrap().to_rgb8();
        let (x0, y0, x1, y1) = region;
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 128))
            .count()
    }

    #[test]
    fn text_renders_with_the_bundled_font() {
        let chart = |title: &str| Chart {
            title: title.into(),
            x_label: "ms".into(),
            y_label: "RMSE".into(),
            log_x: true,
            log_y: true,
            points: vec![
                Point {
                    x: 10.0,
                    y: 0.1,
                    label: "a".into(),
                    highlight: true,
                },
                Point {
                    x: 100.0,
                    y: 0.01,
                    label: "b".into(),
                    highlight: false,
                },
            ],
            lines: vec![Line {
                name: "front".into(),
                points: vec![(10.0, 0.1), (100.0, 0.01)],
                thin: false,
            }],
        };
        let with = png(&chart("A TITLE WITH MANY LETTERS")).unwrap();
        let without = png(&chart("")).unwrap();
        assert_eq!(&with[1..4], b"PNG");
        // The caption band at the top holds dark glyph pixels only when there is a title.
        let band = (0, 0, SIZE.0, 45);
        assert!(
            dark_pixels(&with, band) > 200,
            "title glyphs drawn: {}",
            dark_pixels(&with, band)
        );
        assert_eq!(dark_pixels(&without, band), 0);
    }

    #[test]
    fn empty_and_non_finite_inputs_still_plot() {
        let c = Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            log_x: false,
            log_y: true,
            points: vec![Point {
                x: f64::NAN,
                y: 0.0,
                label: "nan".into(),
                highlight: false,
            }],
            lines: vec![],
        };
        assert!(png(&c).is_ok());
    }
}
