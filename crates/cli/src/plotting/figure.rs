//! The drawings: training curves (the paper's Figs. 4-5) and episode traces (Figs. 7-9), as
//! PNG or SVG chosen by the file extension, written atomically (drawn into a temporary file or
//! string in the same folder, then renamed).

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::commands::fs::write_atomic;
use crate::commands::plot::plotting::curves::{Aggregate, Spread};
use crate::commands::plot::plotting::traces::{TorqueSignal, Trace};

/// Output format, from the file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Format {
    /// `.png`
    Png,
    /// `.svg`
    Svg,
}

impl Format {
    /// The format of `path` by its extension.
    pub(crate) fn of(path: &Path) -> anyhow::Result<Self> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Ok(Self::Png),
            Some("svg") => Ok(Self::Svg),
            _ => bail!(
                "{}: unknown figure format (use a .png or .svg file name)",
                path.display()
            ),
        }
    }
}

/// The result of a drawing on backend `DB`.
pub(crate) type DrawResult<DB> =
    Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Something that can draw itself on any plotters backend.
pub(crate) trait Figure {
    /// Draws onto `root` (already sized).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// Ten distinguishable colours (matplotlib's "tab10").
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

const FONT: &str = "sans-serif";

/// Writes `fig` to `path` (PNG or SVG by extension) at `size` pixels, atomically.
pub(crate) fn render(fig: &impl Figure, path: &Path, size: (u32, u32)) -> anyhow::Result<()> {
    let format = Format::of(path)?;
    if size.0 < 100 || size.1 < 100 {
        bail!("{}: figure size {size:?} too small", path.display());
    }
    let fail = |e: String| {
        anyhow!(
            "drawing {}: {e} (text needs a TrueType font found by fontconfig, e.g. DejaVu Sans)",
            path.display()
        )
    };
    match format {
        Format::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                fig.draw(&root).map_err(|e| fail(e.to_string()))?;
                root.present().map_err(|e| fail(e.to_string()))?;
            }
            write_atomic(path, svg.as_bytes())
        }
        Format::Png => {
            let tmp = temp_path(path)?;
            let drawn = (|| {
                let root = BitMapBackend::new(&tmp, size).into_drawing_area();
                fig.draw(&root).map_err(|e| fail(e.to_string()))?;
                root.present().map_err(|e| fail(e.to_string()))
            })();
            if let Err(e) = drawn {
                let _ = std::fs::remove_file(&tmp);
                return Err(e);
            }
            std::fs::rename(&tmp, path).with_context(|| format!("renaming into {}", path.display()))
        }
    }
}

/// A temporary file beside `path`, with the same extension (the bitmap encoder picks the format
/// by extension).
fn temp_path(path: &Path) -> anyhow::Result<PathBuf> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let stem = path
        .file_stem()
        .map_or("figure".into(), |s| s.to_string_lossy().into_owned());
    let ext = path
        .extension()
        .map_or("png".into(), |s| s.to_string_lossy().into_owned());
    Ok(dir.join(format!(".{stem}.tmp-{}.{ext}", std::process::id())))
}

/// Environment steps as axis text: 2.5M, 40k, 500.
pub(crate) fn format_steps(x: f64) -> String {
    let a = x.abs();
    if a >= 1e6 {
        format!("{}M", trim(x / 1e6))
    } else if a >= 1e3 {
        format!("{}k", trim(x / 1e3))
    } else {
        format!("{x:.0}")
    }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// A range containing all of `values` with 5 % room (1 unit if they are all equal).
fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    (lo - pad, hi + pad)
}

/// One group of runs in a training figure.
#[derive(Clone, Debug)]
pub(crate) struct CurveGroup {
    /// Legend text.
    pub(crate) label: String,
    /// Mean and spread over the group's seeds.
    pub(crate) aggregate: Aggregate,
}

/// A baseline drawn as a dotted horizontal line.
#[derive(Clone, Debug)]
pub(crate) struct BaselineLine {
    /// Legend text; a group with the same label shares its colour.
    pub(crate) label: String,
    /// Mean reward of the baseline evaluation.
    pub(crate) reward: f64,
}

/// Training curves (Figs. 4-5): per group the mean over seeds and a band, baselines dotted.
#[derive(Clone, Debug)]
pub(crate) struct TrainingFigure {
    /// Title.
    pub(crate) title: String,
    /// Y axis text.
    pub(crate) y_desc: String,
    /// Groups of runs.
    pub(crate) groups: Vec<CurveGroup>,
    /// Baselines.
    pub(crate) baselines: Vec<BaselineLine>,
    /// The band.
    pub(crate) spread: Spread,
}

impl TrainingFigure {
    /// The colour of group `i` and of baseline `j`.
    fn baseline_color(&self, j: usize) -> RGBColor {
        let label = &self.baselines[j].label;
        match self.groups.iter().position(|g| &g.label == label) {
            Some(i) => PALETTE[i % PALETTE.len()],
            None => {
                // Baselines without a group get the colours after the groups', in order.
                let unmatched = self.baselines[..j]
                    .iter()
                    .filter(|b| !self.groups.iter().any(|g| g.label == b.label))
                    .count();
                PALETTE[(self.groups.len() + unmatched) % PALETTE.len()]
            }
        }
    }
}

impl Figure for TrainingFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let (x0, x1) = {
            let lo = self
                .groups
                .iter()
                .filter_map(|g| g.aggregate.steps.first().copied())
                .fold(f64::MAX, f64::min);
            let hi = self
                .groups
                .iter()
                .filter_map(|g| g.aggregate.steps.last().copied())
                .fold(f64::MIN, f64::max);
            if lo < hi {
                (lo, hi)
            } else {
                (lo.min(0.0), lo.max(0.0) + 1.0)
            }
        };
        let bands: Vec<Option<(Vec<f64>, Vec<f64>)>> = self
            .groups
            .iter()
            .map(|g| {
                if g.aggregate.seeds > 1 {
                    g.aggregate.band(self.spread)
                } else {
                    None
                }
            })
            .collect();
        let (y0, y1) = padded_range(
            self.groups
                .iter()
                .flat_map(|g| g.aggregate.mean.iter().copied())
                .chain(
                    bands
                        .iter()
                        .flatten()
                        .flat_map(|(lo, hi)| lo.iter().chain(hi).copied()),
                )
                .chain(self.baselines.iter().map(|b| b.reward)),
        );
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("environment steps")
            .y_desc(&self.y_desc)
            .x_label_formatter(&|x| format_steps(*x))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for (i, (g, band)) in self.groups.iter().zip(&bands).enumerate() {
            let c = PALETTE[i % PALETTE.len()];
            let a = &g.aggregate;
            if let Some((lo, hi)) = band {
                let poly: Vec<(f64, f64)> = a
                    .steps
                    .iter()
                    .copied()
                    .zip(hi.iter().copied())
                    .chain(a.steps.iter().copied().zip(lo.iter().copied()).rev())
                    .collect();
                chart.draw_series(std::iter::once(Polygon::new(poly, c.mix(0.2).filled())))?;
            }
            let seeds = if a.seeds == 1 {
                "1 seed".to_owned()
            } else {
                format!("{} seeds", a.seeds)
            };
            chart
                .draw_series(LineSeries::new(
                    a.steps.iter().copied().zip(a.mean.iter().copied()),
                    c.stroke_width(2),
                ))?
                .label(format!("{} ({seeds})", g.label))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        for (j, b) in self.baselines.iter().enumerate() {
            let c = self.baseline_color(j);
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(x0, b.reward), (x1, b.reward)],
                    3,
                    5,
                    c.stroke_width(2),
                ))?
                .label(format!("{} baseline: {:.1}", b.label, b.reward))
                .legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 20, y)], 3, 4, c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()?;
        Ok(())
    }
}

/// Which panels a trace figure has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Panels {
    /// Thigh and calf voltage demand and torque, and the total power (five panels).
    All,
    /// Thigh and calf voltage demand and torque (the paper's Fig. 7).
    Motors,
    /// The total power (the paper's Figs. 8-9).
    Power,
}

impl Panels {
    /// Default figure size (pixels).
    pub(crate) fn default_size(self) -> (u32, u32) {
        match self {
            Panels::All => (900, 1250),
            Panels::Motors => (900, 1000),
            Panels::Power => (900, 400),
        }
    }
}

#[derive(Clone, Copy)]
enum Signal {
    ThighV,
    ThighNm,
    CalfV,
    CalfNm,
    PowerW,
}

impl Signal {
    fn of(self, t: &Trace) -> &[f64] {
        match self {
            Signal::ThighV => &t.thigh_v,
            Signal::ThighNm => &t.thigh_nm,
            Signal::CalfV => &t.calf_v,
            Signal::CalfNm => &t.calf_nm,
            Signal::PowerW => &t.power_w,
        }
    }

    /// The dotted limit lines of this signal in a trace's sidecar.
    fn limits(self, t: &Trace) -> Vec<f64> {
        let l = &t.meta.limits;
        match self {
            Signal::ThighV | Signal::CalfV => vec![l.battery_voltage_v, -l.battery_voltage_v],
            Signal::ThighNm | Signal::CalfNm => vec![l.torque_limit_nm, -l.torque_limit_nm],
            Signal::PowerW => vec![l.battery_power_w],
        }
    }
}

/// Episode traces (Figs. 7-9): one leg's thigh and calf voltage demand and torque, the total
/// power, limits dotted, phase starts as vertical lines, several traces overlaid.
#[derive(Clone, Debug)]
pub(crate) struct TraceFigure {
    /// Title over the figure (empty: none).
    pub(crate) title: String,
    /// (legend text, trace).
    pub(crate) traces: Vec<(String, Trace)>,
    /// Leg prefix (`RR` ...).
    pub(crate) leg: String,
    /// The panels.
    pub(crate) panels: Panels,
    /// Which torque the torque panels show.
    pub(crate) torque: TorqueSignal,
    /// Only up to this time (s).
    pub(crate) t_max_s: Option<f64>,
}

impl TraceFigure {
    fn panel_list(&self) -> Vec<(Signal, String, &'static str)> {
        let tau = match self.torque {
            TorqueSignal::Requested => "requested torque",
            TorqueSignal::Commanded => "commanded torque",
            TorqueSignal::Applied => "applied torque",
        };
        let power = match self.torque {
            TorqueSignal::Applied => "total power of the applied torques",
            _ => "total power demand",
        };
        let leg = &self.leg;
        let motors = vec![
            (Signal::ThighV, format!("{leg} thigh: voltage demand"), "V"),
            (Signal::ThighNm, format!("{leg} thigh: {tau}"), "N m"),
            (Signal::CalfV, format!("{leg} calf: voltage demand"), "V"),
            (Signal::CalfNm, format!("{leg} calf: {tau}"), "N m"),
        ];
        let p = (Signal::PowerW, power.to_owned(), "W");
        match self.panels {
            Panels::All => motors.into_iter().chain([p]).collect(),
            Panels::Motors => motors,
            Panels::Power => vec![p],
        }
    }

    fn visible(&self, t: &Trace, s: Signal) -> Vec<(f64, f64)> {
        let t_max = self.t_max_s.unwrap_or(f64::INFINITY);
        t.t_s
            .iter()
            .copied()
            .zip(s.of(t).iter().copied())
            .filter(|(x, _)| *x <= t_max)
            .collect()
    }
}

impl Figure for TraceFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let area = if self.title.is_empty() {
            root.clone()
        } else {
            root.titled(&self.title, (FONT, 22))?
        };
        let panels = self.panel_list();
        let areas = area.split_evenly((panels.len(), 1));
        let t_max = self.t_max_s.unwrap_or(f64::INFINITY);
        let (x0, x1) = {
            let lo = self
                .traces
                .iter()
                .filter_map(|(_, t)| t.t_s.first().copied())
                .fold(f64::MAX, f64::min);
            let hi = self
                .traces
                .iter()
                .filter_map(|(_, t)| t.t_s.last().copied())
                .fold(f64::MIN, f64::max)
                .min(t_max);
            if lo < hi { (lo, hi) } else { (lo, lo + 1.0) }
        };
        let single = self.traces.len() == 1;
        for (p, ((signal, caption, unit), a)) in panels.iter().zip(&areas).enumerate() {
            let mut limits: Vec<f64> = self
                .traces
                .iter()
                .flat_map(|(_, t)| signal.limits(t))
                .collect();
            limits.sort_by(f64::total_cmp);
            limits.dedup();
            let (y0, y1) = padded_range(
                self.traces
                    .iter()
                    .flat_map(|(_, t)| self.visible(t, *signal).into_iter().map(|(_, y)| y))
                    .chain(limits.iter().copied())
                    .chain(std::iter::once(0.0)),
            );
            let last = p + 1 == panels.len();
            let mut chart = ChartBuilder::on(a)
                .caption(caption, (FONT, 17))
                .margin(8)
                .x_label_area_size(if last { 40 } else { 25 })
                .y_label_area_size(65)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(*unit).light_line_style(WHITE.mix(0.0));
            if last {
                mesh.x_desc("time (s)");
            }
            mesh.draw()?;
            for (i, (_, t)) in self.traces.iter().enumerate() {
                let c = if single {
                    BLACK.mix(0.6)
                } else {
                    PALETTE[i % PALETTE.len()].mix(0.7)
                };
                for ph in &t.phases {
                    if ph.t_s < x0 || ph.t_s > x1 {
                        continue;
                    }
                    chart.draw_series(DashedLineSeries::new(
                        vec![(ph.t_s, y0), (ph.t_s, y1)],
                        6,
                        4,
                        c.stroke_width(1),
                    ))?;
                    if p == 0 && i == 0 {
                        chart.draw_series(std::iter::once(Text::new(
                            ph.name.to_owned(),
                            (ph.t_s, y1),
                            (FONT, 12).into_font().color(&BLACK),
                        )))?;
                    }
                }
            }
            for (k, &lim) in limits.iter().enumerate() {
                let s = chart.draw_series(DashedLineSeries::new(
                    vec![(x0, lim), (x1, lim)],
                    2,
                    4,
                    BLACK.stroke_width(2),
                ))?;
                if p == 0 && k == 0 {
                    s.label("limit (sidecar)").legend(|(x, y)| {
                        DashedPathElement::new(
                            vec![(x, y), (x + 20, y)],
                            2,
                            3,
                            BLACK.stroke_width(2),
                        )
                    });
                }
            }
            let n = self.traces.len();
            for (i, (label, t)) in self.traces.iter().enumerate() {
                let c = PALETTE[i % PALETTE.len()];
                // Earlier traces are drawn wider, so that coinciding curves stay visible.
                let width = 2 + (n - 1 - i).min(3) as u32;
                // Two-point segments: plotters joins wide polylines with miters, which spike far
                // out of the panel where a noisy signal turns sharply.
                let pts = self.visible(t, *signal);
                let style = c.stroke_width(width);
                let s = chart.draw_series(
                    pts.windows(2)
                        .map(move |w| PathElement::new(vec![w[0], w[1]], style)),
                )?;
                if p == 0 {
                    s.label(label.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(width))
                    });
                }
            }
            if p == 0 {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::LowerLeft)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font((FONT, 13))
                    .draw()?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_short() {
        assert_eq!(format_steps(2_500_000.0), "2.5M");
        assert_eq!(format_steps(40_000.0), "40k");
        assert_eq!(format_steps(1_250.0), "1.25k");
        assert_eq!(format_steps(500.0), "500");
    }

    #[test]
    fn format_by_extension() {
        assert_eq!(Format::of(Path::new("a/b.PNG")).unwrap(), Format::Png);
        assert_eq!(Format::of(Path::new("b.svg")).unwrap(), Format::Svg);
        assert!(Format::of(Path::new("b.pdf")).is_err());
        assert!(Format::of(Path::new("b")).is_err());
    }
}
