//! PNG plots of the sweeps (plotters, bitmap backend, with the embedded
//! DejaVu Sans font so that no system font is needed).

use std::path::Path;
use std::sync::Once;

use anyhow::{Context, anyhow};
use ftloc_sim::experiment::{ComparedMethod, Sweep};
use plotters::prelude::*;
use plotters::style::FontStyle;

/// DejaVu Sans (Bitstream Vera licence, `assets/fonts/DejaVuSans-LICENSE.txt`).
pub(super) static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Registers the embedded font as `sans-serif` (once per process).
///
/// # Errors
/// The embedded font cannot be read.
pub(super) fn register_font() -> anyhow::Result<()> {
    let mut result = Ok(());
    REGISTER.call_once(|| {
        result = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| anyhow!("the embedded font could not be read"));
    });
    result
}

/// How a method's points are marked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Marker {
    Circle,
    Triangle,
    Square,
    Cross,
}

/// How a method's line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stroke {
    Solid,
    Dashed,
}

/// The methods drawn: colour, marker and line, each pair distinct, so that
/// methods with nearly equal errors (ftloc lsq and robust) stay visible.
const SERIES: [(ComparedMethod, RGBColor, Marker, Stroke); 4] = [
    (
        ComparedMethod::Paper,
        RGBColor(214, 39, 40),
        Marker::Circle,
        Stroke::Solid,
    ),
    (
        ComparedMethod::PaperWide,
        RGBColor(255, 127, 14),
        Marker::Triangle,
        Stroke::Dashed,
    ),
    (
        ComparedMethod::Lsq,
        RGBColor(31, 119, 180),
        Marker::Square,
        Stroke::Solid,
    ),
    (
        ComparedMethod::Robust,
        RGBColor(44, 160, 44),
        Marker::Cross,
        Stroke::Dashed,
    ),
];

/// A method's name in the legend, in words.
fn plot_label(method: ComparedMethod) -> &'static str {
    match method {
        ComparedMethod::Traditional => "traditional (known probe length)",
        ComparedMethod::Paper => "source method (consecutive pairs)",
        ComparedMethod::PaperWide => "source method, pairs N/8 apart",
        ComparedMethod::Lsq => "ftloc least squares (--method lsq)",
        ComparedMethod::Robust => "ftloc robust, the default (--method robust)",
    }
}

/// Tick values at 1, 2 and 5 times every power of ten in `[lo, hi]`.
fn decade_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut ticks = Vec::new();
    let (first, last) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    for k in first..=last {
        for m in [1.0, 2.0, 5.0] {
            let v = m * 10f64.powi(k);
            if v >= lo && v <= hi {
                ticks.push(v);
            }
        }
    }
    ticks
}

/// Draws RMS error against the swept value, log-log, one line per method
/// (distinct colour, marker and dash) with error bars of ± one standard
/// error from the trials, the Cramér–Rao bound dashed black and the 1 mm /
/// 0.5 mm levels dotted grey; tick labels at 1, 2 and 5 of every decade.
pub fn plot_sweep(
    path: &Path,
    sweep: &Sweep,
    title: &str,
    x_desc: &str,
    legend: SeriesLabelPosition,
) -> anyhow::Result<()> {
    register_font()?;
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(path, (1100, 720)).into_drawing_area();
        root.fill(&WHITE)?;
        let xs: Vec<f64> = sweep.points.iter().map(|p| p.x).collect();
        let mut ys: Vec<f64> = SERIES
            .iter()
            .flat_map(|(m, ..)| sweep.series_with_errors(*m))
            .flat_map(|(_, y, se)| [y, y + se])
            .collect();
        ys.extend(sweep.bound_series().iter().map(|(_, y)| *y));
        ys.extend([0.5, 1.0]);
        let positive = |v: &f64| v.is_finite() && *v > 0.0;
        let (x0, x1) = min_max(xs.iter().copied().filter(positive)).unwrap_or((1.0, 10.0));
        let (y0, y1) = min_max(ys.iter().copied().filter(positive)).unwrap_or((0.01, 10.0));
        let x_range = (x0 / 1.15)..(x1 * 1.15);
        let y_range = (y0 / 1.6)..(y1 * 1.6);
        let y_ticks = decade_ticks(y_range.start, y_range.end);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 28))
            .margin(20)
            .x_label_area_size(65)
            .y_label_area_size(90)
            .build_cartesian_2d(
                x_range.clone().log_scale().with_key_points(xs.clone()),
                y_range.clone().log_scale().with_key_points(y_ticks),
            )?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("RMS error of the contact point (mm), bars ± 1 standard error")
            .label_style(("sans-serif", 19))
            .axis_desc_style(("sans-serif", 21))
            .y_label_formatter(&|y| format_tick(*y))
            .x_label_formatter(&|x| format_value(*x))
            .x_labels(30)
            .y_labels(30)
            .max_light_lines(1)
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()?;
        for (level, label) in [(1.0, "1 mm"), (0.5, "0.5 mm")] {
            let grey = RGBColor(120, 120, 120);
            chart.draw_series(DashedLineSeries::new(
                [(x_range.start, level), (x_range.end, level)],
                3,
                5,
                grey.stroke_width(1),
            ))?;
            chart.draw_series(std::iter::once(Text::new(
                label.to_string(),
                (x_range.start * 1.03, level * 1.12),
                ("sans-serif", 17).into_font().color(&grey),
            )))?;
        }
        for (method, colour, kind, stroke) in SERIES {
            let data = sweep.series_with_errors(method);
            let line: Vec<(f64, f64)> = data.iter().map(|&(x, y, _)| (x, y)).collect();
            let style = colour.stroke_width(3);
            let series = match stroke {
                Stroke::Solid => chart.draw_series(LineSeries::new(line.clone(), style))?,
                Stroke::Dashed => chart.draw_series(DashedLineSeries::new(line.clone(), 12, 7, style))?,
            };
            // The legend's sample: the line (with a gap when dashed) and the marker.
            let (left, right) = match stroke {
                Stroke::Solid => ((-15, 15), (0, 0)),
                Stroke::Dashed => ((-15, -6), (6, 15)),
            };
            let label = series.label(plot_label(method));
            macro_rules! marked {
                ($shape:expr) => {{
                    label.legend(move |(x, y)| {
                        EmptyElement::at((x + 14, y))
                            + PathElement::new(vec![(left.0, 0), (left.1, 0)], style)
                            + PathElement::new(vec![(right.0, 0), (right.1, 0)], style)
                            + $shape
                    });
                    chart.draw_series(line.iter().map(|&p| EmptyElement::at(p) + $shape))?;
                }};
            }
            match kind {
                Marker::Circle => marked!(Circle::new((0, 0), 6, colour.filled())),
                Marker::Triangle => marked!(TriangleMarker::new((0, 0), 9, colour.filled())),
                // Hollow and larger, so that a point right under it still shows.
                Marker::Square => marked!(Rectangle::new([(-8, -8), (8, 8)], colour.stroke_width(3))),
                Marker::Cross => marked!(Cross::new((0, 0), 7, colour.stroke_width(3))),
            }
            // Error bars: ± one standard error of the RMS, with caps.
            let lowest = y_range.start;
            let bars: Vec<(f64, f64, f64)> = data
                .iter()
                .filter(|(_, _, se)| *se > 0.0)
                .map(|&(x, y, se)| (x, (y - se).max(lowest), y + se))
                .collect();
            chart.draw_series(
                bars.iter()
                    .map(|&(x, lo, hi)| PathElement::new(vec![(x, lo), (x, hi)], colour.stroke_width(2))),
            )?;
            chart.draw_series(bars.iter().flat_map(|&(x, lo, hi)| {
                [lo, hi]
                    .map(|v| EmptyElement::at((x, v)) + PathElement::new(vec![(-6, 0), (6, 0)], colour.stroke_width(2)))
            }))?;
        }
        chart
            .draw_series(DashedLineSeries::new(
                sweep.bound_series(),
                10,
                6,
                BLACK.stroke_width(3),
            ))?
            .label("Cramér–Rao bound (the best any estimator can do)")
            .legend(|(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (11, 0)], BLACK.stroke_width(3))
                    + PathElement::new(vec![(18, 0), (29, 0)], BLACK.stroke_width(3))
            });
        chart
            .configure_series_labels()
            .position(legend)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 19))
            .margin(12)
            .draw()?;
        root.present()?;
        Ok(())
    };
    draw()
        .map_err(|e| anyhow!("{e}"))
        .with_context(|| format!("drawing {}", path.display()))
}

/// A tested value with three significant digits: 0.0156, 7.5, 102.
fn format_value(v: f64) -> String {
    if v.is_nan() || v <= 0.0 {
        return String::new();
    }
    let decimals = (2.0 - v.log10().floor()).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((a, b)) => Some((a.min(v), b.max(v))),
    })
}

/// Tick labels at 1, 2 and 5 times a power of ten only (blank otherwise, so
/// log axes stay readable), without trailing zeros: 0.05, 0.1, 1, 20, 1000.
fn format_tick(v: f64) -> String {
    if v.is_nan() || v <= 0.0 {
        return String::new();
    }
    let mantissa = v / 10f64.powf(v.log10().floor());
    if ![1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6) {
        return String::new();
    }
    if v >= 100.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}
