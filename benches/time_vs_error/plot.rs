//! The log-log plot of run time against error.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::FontStyle;

/// One series of points (seconds, relative RMSE) with a label.
pub struct Series<'a> {
    pub label: &'a str,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    /// Draw lines between the points (in the given order) or markers only.
    pub line: bool,
}

impl<'a> Series<'a> {
    /// A series drawn as a line through its points.
    pub fn line(label: &'a str, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Self {
            label,
            points,
            color,
            line: true,
        }
    }

    /// A series drawn as markers only.
    pub fn markers(label: &'a str, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Self {
            label,
            points,
            color,
            line: false,
        }
    }
}

/// Writes a log-log plot of every series to `path` (PNG).
pub fn time_vs_error(path: &Path, title: &str, series: &[Series]) -> Result<(), String> {
    // A font from the `dejavu` crate: no system fonts needed.
    let _ =
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .collect();
    let finite = |v: f64| v.is_finite() && v > 0.0;
    let (mut t0, mut t1, mut e0, mut e1) =
        (f64::MAX, f64::MIN_POSITIVE, f64::MAX, f64::MIN_POSITIVE);
    for &(t, e) in all.iter().filter(|(t, e)| finite(*t) && finite(*e)) {
        t0 = t0.min(t);
        t1 = t1.max(t);
        e0 = e0.min(e);
        e1 = e1.max(e);
    }
    if t0 > t1 || e0 > e1 {
        return Err("nothing to plot".into());
    }
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(
            (t0 / 1.5..t1 * 1.5).log_scale(),
            (e0 / 1.5..e1 * 1.5).log_scale(),
        )
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("wall-clock time (s)")
        .y_desc("relative RMSE")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    for s in series {
        let color = s.color;
        let points: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(t, e)| finite(*t) && finite(*e))
            .collect();
        if s.line {
            chart
                .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        } else {
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 5, color.filled())))
                .map_err(|e| e.to_string())?
                .label(s.label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, color.filled()));
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}
