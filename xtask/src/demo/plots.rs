//! PNG figures in the style of the paper's Figures 11–14, drawn with plotters.

use std::path::Path;

use plotters::prelude::*;

use super::DemoError;

/// How a series is drawn.
#[derive(Clone, Copy)]
pub enum Style {
    /// A continuous line.
    Line,
    /// Small dots (sparse or noisy samples).
    Dots,
    /// A band edge such as ±3σ (drawn as a light line).
    Band,
}

/// One named series of (x, y) points.
pub struct Series {
    /// Legend label.
    pub name: String,
    /// Colour.
    pub color: RGBColor,
    /// Points; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
}

impl Series {
    /// A series from points.
    pub fn new(name: &str, color: RGBColor, style: Style, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.to_string(),
            color,
            points: points
                .into_iter()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect(),
            style,
        }
    }
}

/// One chart of a figure.
pub struct Panel {
    /// Chart caption.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// Series drawn.
    pub series: Vec<Series>,
}

/// Palette used across the figures.
pub const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(127, 127, 127),
];

fn bounds(series: &[Series], equal: bool) -> ((f64, f64), (f64, f64)) {
    let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
    let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(x, y) in &s.points {
            xr = (xr.0.min(x), xr.1.max(x));
            yr = (yr.0.min(y), yr.1.max(y));
        }
    }
    let pad = |(lo, hi): (f64, f64)| {
        if !lo.is_finite() {
            return (-1.0, 1.0);
        }
        let span = (hi - lo).max(1e-9);
        (lo - 0.05 * span, hi + 0.05 * span)
    };
    let (mut xr, mut yr) = (pad(xr), pad(yr));
    if equal {
        let half = 0.5 * (xr.1 - xr.0).max(yr.1 - yr.0);
        let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
        xr = (cx - half, cx + half);
        yr = (cy - half, cy + half);
    }
    (xr, yr)
}

/// Draws panels in a grid of `cols` columns into a PNG at `path`.
pub fn figure(path: &Path, title: &str, panels: &[Panel], cols: usize) -> Result<(), DemoError> {
    figure_with(path, title, panels, cols, false)
}

/// Like [`figure`], with equal axis scales when `equal` (map views).
pub fn figure_with(
    path: &Path,
    title: &str,
    panels: &[Panel],
    cols: usize,
    equal: bool,
) -> Result<(), DemoError> {
    let cols = cols.max(1);
    let rows = panels.len().div_ceil(cols);
    let (w, h) = (600 * cols as u32, 420 * rows as u32 + 50);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    let err = |e: &dyn std::fmt::Display| DemoError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 26))
        .map_err(|e| err(&e))?;
    let areas = root.split_evenly((rows, cols));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let ((x0, x1), (y0, y1)) = bounds(&panel.series, equal);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(&panel.x_label)
            .y_desc(&panel.y_label)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| err(&e))?;
        for s in &panel.series {
            let color = s.color;
            let anno = match s.style {
                Style::Line => chart
                    .draw_series(LineSeries::new(
                        s.points.iter().copied(),
                        color.stroke_width(2),
                    ))
                    .map_err(|e| err(&e))?,
                Style::Band => chart
                    .draw_series(LineSeries::new(
                        s.points.iter().copied(),
                        color.mix(0.5).stroke_width(1),
                    ))
                    .map_err(|e| err(&e))?,
                Style::Dots => chart
                    .draw_series(
                        s.points
                            .iter()
                            .map(|&p| Circle::new(p, 1, color.mix(0.6).filled())),
                    )
                    .map_err(|e| err(&e))?,
            };
            anno.label(s.name.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(3))
            });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
