//! PNG plots for the report (plotters, bitmap backend). No text is drawn, so no font (and no
//! fontconfig) is needed: the legends and axes are described in the Markdown next to each plot.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};

/// Colour of the nominal model.
pub const NOMINAL: RGBColor = RGBColor(214, 39, 40);
/// Colour of the corrected model.
pub const CORRECTED: RGBColor = RGBColor(31, 119, 180);
/// Colour of the measurement.
pub const MEASURED: RGBColor = RGBColor(0, 0, 0);

fn plot_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Grouped bars: for each group, one bar per series (`series[s][g]`), with colours `colors[s]`.
///
/// # Errors
/// [`Error::Plot`].
pub fn grouped_bars(path: &Path, series: &[Vec<f64>], colors: &[RGBColor]) -> Result<()> {
    let groups = series.first().map_or(0, Vec::len);
    let ymax = series
        .iter()
        .flatten()
        .fold(0.0_f64, |m, &v| m.max(v))
        .max(1e-12)
        * 1.05;
    let root = BitMapBackend::new(path, (900, 360)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .margin(12)
        .build_cartesian_2d(0.0..groups as f64, 0.0..ymax)
        .map_err(|e| plot_err(path, e))?;
    let ns = series.len().max(1) as f64;
    for (si, s) in series.iter().enumerate() {
        let c = colors.get(si).copied().unwrap_or(BLACK);
        chart
            .draw_series(s.iter().enumerate().map(|(g, &v)| {
                let x0 = g as f64 + 0.1 + 0.8 * si as f64 / ns;
                let x1 = x0 + 0.8 / ns * 0.9;
                Rectangle::new([(x0, 0.0), (x1, v)], c.filled())
            }))
            .map_err(|e| plot_err(path, e))?;
    }
    // Frame and group separators.
    chart
        .draw_series(
            (0..=groups)
                .map(|g| PathElement::new(vec![(g as f64, 0.0), (g as f64, ymax * 0.02)], BLACK)),
        )
        .map_err(|e| plot_err(path, e))?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(0.0, 0.0), (groups as f64, ymax)],
            BLACK.stroke_width(1),
        )))
        .map_err(|e| plot_err(path, e))?;
    root.present().map_err(|e| plot_err(path, e))?;
    Ok(())
}

/// One series of [`lines`]: polylines of (x, y) points and their colour.
pub type LineSeriesData = (Vec<Vec<(f64, f64)>>, RGBColor);

/// Lines: each series is a list of segments (polylines) of (x, y) points.
///
/// # Errors
/// [`Error::Plot`].
pub fn lines(path: &Path, series: &[LineSeriesData]) -> Result<()> {
    let pts = series.iter().flat_map(|(segs, _)| segs.iter().flatten());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 >= x1 {
        x1 = x0 + 1.0;
    }
    if y0 >= y1 {
        y1 = y0 + 1.0;
    }
    let pad = 0.05 * (y1 - y0);
    let root = BitMapBackend::new(path, (900, 360)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .margin(12)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(|e| plot_err(path, e))?;
    for (segs, c) in series {
        for seg in segs {
            chart
                .draw_series(LineSeries::new(seg.iter().copied(), c.stroke_width(2)))
                .map_err(|e| plot_err(path, e))?;
        }
    }
    if y0 < 0.0 && y1 > 0.0 {
        chart
            .draw_series(LineSeries::new(
                [(x0, 0.0), (x1, 0.0)],
                RGBColor(180, 180, 180),
            ))
            .map_err(|e| plot_err(path, e))?;
    }
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(x0, y0 - pad), (x1, y1 + pad)],
            BLACK.stroke_width(1),
        )))
        .map_err(|e| plot_err(path, e))?;
    root.present().map_err(|e| plot_err(path, e))?;
    Ok(())
}
