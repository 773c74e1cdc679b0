//! What the pictures of `ftloc locate --plot` share: the Okabe-Ito palette
//! (distinguishable with every common colour-vision deficiency), the font
//! sizes, the min/max envelope drawn per pixel column, the legend row
//! (the canvas and the PNG file: [`super::plot_canvas`]).

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::plot_canvas::Canvas;
pub use super::plot_canvas::{Area, Colours, render};
use super::plot_data::Bin;

/// A tick label as plotters writes it ([`RangedCoordf64`]'s formatter: 1
/// to 5 decimals), but never "-0.0": a tick a rounding error below zero
/// is labelled as zero.
pub fn tick_label(value: &f64) -> String {
    let text = <RangedCoordf64 as plotters::coord::ranged1d::ValueFormatter<f64>>::format(value);
    match text.strip_prefix('-') {
        Some(magnitude) if magnitude.bytes().all(|b| b == b'0' || b == b'.') => magnitude.to_owned(),
        _ => text,
    }
}

/// Okabe-Ito orange: x components.
pub const ORANGE: RGBColor = RGBColor(230, 159, 0);
/// Okabe-Ito sky blue: y components.
pub const SKY_BLUE: RGBColor = RGBColor(86, 180, 233);
/// Okabe-Ito bluish green: z components.
pub const GREEN: RGBColor = RGBColor(0, 158, 115);
/// Okabe-Ito blue: baselines, lines of action.
pub const BLUE: RGBColor = RGBColor(0, 114, 178);
/// Okabe-Ito vermillion: the estimate's ellipses, spikes, flags.
pub const VERMILLION: RGBColor = RGBColor(213, 94, 0);
/// The shading of events: Okabe-Ito reddish purple (204, 121, 167) at
/// 20 % on white, opaque (drawn
/// under the grid and the data; an opaque fill is a fast path of the
/// bitmap backend, a translucent one blends every pixel).
pub const SHADE: RGBColor = RGBColor(245, 229, 237);
/// Near-black for magnitudes and text.
pub const INK: RGBColor = RGBColor(20, 20, 20);
/// Grid lines.
pub const GRID: RGBColor = RGBColor(225, 225, 225);

/// The colours of the x, y and z components.
pub const AXIS_COLOURS: [RGBColor; 3] = [ORANGE, SKY_BLUE, GREEN];

/// Font size of picture titles.
pub const TITLE_PX: u32 = 26;
/// Font size of panel titles and captions.
pub const CAPTION_PX: u32 = 19;
/// Font size of tick labels and legends.
pub const LABEL_PX: u32 = 16;

/// A cartesian chart of f64 on both axes.
pub type Chart<'a, 'b> = ChartContext<'a, Canvas<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One pixel column of an envelope: its time (s) and the range of the
/// channel over the bins that fall in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Column {
    /// Mid time (s) of the column's bins.
    pub time_secs: f64,
    /// Smallest value.
    pub lo: f64,
    /// Largest value.
    pub hi: f64,
}

/// The envelope of channel `k` of `bins` merged into `width_px` columns
/// over `[t0, t1]` (shifted by `-offset_secs`), so that a drawing never has
/// more elements than the plot has pixels.
pub fn columns<const N: usize>(
    bins: &[Bin<N>],
    k: usize,
    (t0, t1): (f64, f64),
    width_px: u32,
    offset_secs: f64,
) -> Vec<Column> {
    let span = (t1 - t0).max(f64::MIN_POSITIVE);
    let width = f64::from(width_px.max(1));
    let mut out: Vec<Column> = Vec::new();
    let mut last_index = i64::MIN;
    for b in bins {
        let mid = 0.5 * (b.t_first_secs + b.t_last_secs);
        let index = ((mid - t0) / span * width).floor() as i64;
        match out.last_mut() {
            Some(c) if index == last_index => {
                c.lo = c.lo.min(b.min[k]);
                c.hi = c.hi.max(b.max[k]);
            }
            _ => {
                // Several bins to a pixel: the pixel's centre, so that the
                // columns are one pixel apart with no gaps.
                let time = if bins.len() as f64 > width {
                    t0 + (index as f64 + 0.5) * span / width
                } else {
                    mid
                };
                out.push(Column {
                    time_secs: time - offset_secs,
                    lo: b.min[k],
                    hi: b.max[k],
                });
                last_index = index;
            }
        }
    }
    out
}

/// Draws an envelope as a waveform: a vertical stroke per column from its
/// low to its high value, joined to the neighbours; one line where the
/// columns hold single samples. A line `width_px` wide is drawn as that
/// many one-pixel lines a pixel apart (plotters fills wider lines as
/// polygons, several times slower on long noisy traces).
pub fn draw_envelope(
    chart: &mut Chart<'_, '_>,
    cols: &[Column],
    colour: RGBColor,
    width_px: u32,
) -> Result<(), Box<dyn std::error::Error>> {
    let style = colour.stroke_width(1);
    let y_range = chart.y_range();
    let (_, height_px) = chart.plotting_area().dim_in_pixel();
    let pixel = (y_range.end - y_range.start) / f64::from(height_px.max(1));
    for k in 0..width_px.max(1) {
        let dy = pixel * f64::from(k);
        chart.draw_series(LineSeries::new(cols.iter().map(|c| (c.time_secs, c.hi + dy)), style))?;
        if cols.iter().any(|c| c.hi > c.lo) {
            chart.draw_series(LineSeries::new(cols.iter().map(|c| (c.time_secs, c.lo + dy)), style))?;
        }
    }
    chart.draw_series(
        cols.iter()
            .filter(|c| c.hi > c.lo)
            .map(|c| PathElement::new(vec![(c.time_secs, c.lo), (c.time_secs, c.hi)], style)),
    )?;
    Ok(())
}

/// The sample drawn before a legend entry's text.
#[derive(Debug, Clone, Copy)]
pub enum Mark {
    /// A solid line of this colour and width.
    Line(RGBColor, u32),
    /// A dashed line.
    Dashed(RGBColor, u32),
    /// A filled box (the shading of events).
    Shade(RGBColor, f64),
    /// A filled triangle (spikes).
    Triangle(RGBColor),
}

/// A legend in one row, drawn on `area` from pixel `(x, y)` (the row's
/// vertical middle): each entry's mark, then its text.
///
/// # Errors
/// A drawing error.
pub fn legend_row(
    area: &Area<'_>,
    (x, y): (i32, i32),
    font_px: u32,
    entries: &[(Mark, String)],
) -> Result<(), Box<dyn std::error::Error>> {
    let font = ("sans-serif", font_px).into_font().color(&INK);
    let mut width = 0;
    for (_, text) in entries {
        width += 30 + area.estimate_text_size(text, &font)?.0 as i32 + 22;
    }
    area.draw(&Rectangle::new(
        [(x - 8, y - 12), (x + width - 14, y + 12)],
        WHITE.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(x - 8, y - 12), (x + width - 14, y + 12)],
        INK.stroke_width(1),
    ))?;
    let mut at = x;
    for (mark, text) in entries {
        match *mark {
            Mark::Line(c, w) => area.draw(&PathElement::new(vec![(at, y), (at + 24, y)], c.stroke_width(w + 1)))?,
            Mark::Dashed(c, w) => {
                area.draw(&PathElement::new(vec![(at, y), (at + 9, y)], c.stroke_width(w)))?;
                area.draw(&PathElement::new(vec![(at + 15, y), (at + 24, y)], c.stroke_width(w)))?;
            }
            Mark::Shade(c, alpha) => {
                area.draw(&Rectangle::new([(at, y - 7), (at + 24, y + 7)], c.mix(alpha).filled()))?
            }
            Mark::Triangle(c) => area.draw(&TriangleMarker::new((at + 12, y), 7, c.filled()))?,
        }
        let (w, h) = area.estimate_text_size(text, &font)?;
        area.draw(&Text::new(text.clone(), (at + 30, y - h as i32 / 2), font.clone()))?;
        at += 30 + w as i32 + 22;
    }
    Ok(())
}

/// `[lo, hi]` widened by `pad` of its span on each side (a unit span when
/// it is empty), for an axis.
pub fn padded((lo, hi): (f64, f64), pad: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-12) {
        let half = (0.5 * lo.abs()).max(1e-3);
        return (lo - half, hi + half);
    }
    (lo - pad * span, hi + pad * span)
}

/// The union of ranges.
pub fn union(ranges: impl IntoIterator<Item = (f64, f64)>) -> Option<(f64, f64)> {
    ranges
        .into_iter()
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .fold(None, |acc, (a, b)| match acc {
            None => Some((a, b)),
            Some((lo, hi)) => Some((lo.min(a), hi.max(b))),
        })
}

/// A number with `sig` significant digits for labels (no exponent for
/// everyday magnitudes).
pub fn sig(v: f64, sig: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    let decimals = (sig as i32 - 1 - magnitude).max(0) as usize;
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_plotters_own_without_a_negative_zero() {
        assert_eq!(tick_label(&-1.3e-17), "0.0");
        assert_eq!(tick_label(&-0.0), "0.0");
        assert_eq!(tick_label(&0.0), "0.0");
        assert_eq!(tick_label(&-0.2), "-0.2");
        assert_eq!(tick_label(&-0.05), "-0.05");
        assert_eq!(tick_label(&1798.5), "1798.5");
        assert_eq!(tick_label(&-4.0), "-4.0");
        assert_eq!(tick_label(&90.0), "90.0");
    }

    #[test]
    fn columns_merge_bins_per_pixel_and_keep_extremes() {
        let bins: Vec<Bin<1>> = (0..1000)
            .map(|i| Bin {
                t_first_secs: i as f64,
                t_last_secs: i as f64 + 0.5,
                min: [-(i as f64)],
                max: [i as f64],
                count: 1,
            })
            .collect();
        let cols = columns(&bins, 0, (0.0, 1000.0), 100, 0.0);
        assert_eq!(cols.len(), 100);
        assert_eq!(cols.last().unwrap().hi, 999.0);
        assert_eq!(cols[0].lo, -9.0);
    }

    #[test]
    fn padding_handles_flat_ranges() {
        assert_eq!(padded((0.0, 10.0), 0.1), (-1.0, 11.0));
        let (lo, hi) = padded((2.0, 2.0), 0.1);
        assert!(lo < 2.0 && hi > 2.0);
        assert_eq!(sig(0.012345, 3), "0.0123");
        assert_eq!(sig(152.3, 3), "152");
    }
}
