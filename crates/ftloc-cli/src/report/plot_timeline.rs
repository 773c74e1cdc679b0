//! `timeline.png`: force and torque over the whole log (min/max envelope
//! per pixel column), the events shaded and numbered, spikes marked,
//! flagged contacts in vermillion, the baselines drawn.

use std::path::Path;

use ftloc_core::events::Level;
use ftloc_io::contact_json::LocateJson;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::plot_data::{PlotData, channels};
use super::plot_style::{
    AXIS_COLOURS, Area, CAPTION_PX, Chart, Colours, GRID, INK, LABEL_PX, Mark, SHADE, TITLE_PX, VERMILLION, columns,
    draw_envelope, legend_row, padded, render, tick_label, union,
};

/// Size of `timeline.png` (pixels).
pub const TIMELINE_SIZE: (u32, u32) = (1600, 900);
/// Least distance (pixels) between two event numbers, per digit of the
/// largest number and in all.
const LABEL_GAP_PX_PER_DIGIT: f64 = 12.0;
/// Space (pixels) between two event numbers beyond their width.
const LABEL_SPACE_PX: f64 = 14.0;

/// Log times from this on (s) are shown after the first sample, as in the
/// table output.
pub use crate::locate::output::EPOCH_SECS;

/// The time axis: the log's span and the offset subtracted for the axis.
#[derive(Debug, Clone, Copy)]
struct TimeAxis {
    span: (f64, f64),
    offset: f64,
}

impl TimeAxis {
    fn label(&self) -> String {
        if self.offset != 0.0 {
            format!("time after the first sample, t0 = {:.3} s (s)", self.offset)
        } else {
            "time (s, the log's time base)".to_owned()
        }
    }
}

/// Draws `timeline.png` into `path`.
///
/// # Errors
/// A drawing error or a file that cannot be written.
pub fn draw_timeline(path: &Path, data: &PlotData, json: &LocateJson) -> anyhow::Result<()> {
    let log = json.log.as_ref();
    let bins = data.timeline.bins();
    let t_first = log
        .and_then(|l| l.t_first)
        .or(bins.first().map(|b| b.t_first_secs))
        .unwrap_or(0.0);
    let t_last = log
        .and_then(|l| l.t_last)
        .or(bins.last().map(|b| b.t_last_secs))
        .unwrap_or(1.0);
    let span = if t_last > t_first {
        (t_first, t_last)
    } else {
        (t_first, t_first + 1.0)
    };
    let axis = TimeAxis {
        span,
        offset: if t_first.abs() >= EPOCH_SECS { t_first } else { 0.0 },
    };
    let title = format!(
        "{}: force and torque over the whole log",
        log.map_or("log", |l| l.file.as_str())
    );
    let subtitle = format!(
        "{} samples over {:.3} s{}, method {}: {} contact{} (shaded, numbered; vermillion = flagged), {} spike{} removed (▲). \
         Sensor frame `{}`; the wrench as ftloc sees it (after payload compensation, spike removal, filtering){}",
        log.map_or(0, |l| l.samples),
        t_last - t_first,
        log.and_then(|l| l.rate_hz)
            .map_or(String::new(), |r| format!(" at {r} Hz")),
        json.method,
        json.contacts.len(),
        if json.contacts.len() == 1 { "" } else { "s" },
        data.spikes,
        if data.spikes == 1 { "" } else { "s" },
        json.frame,
        if data.timeline.per_bin() > 1 {
            format!("; min/max per {} samples", data.timeline.per_bin())
        } else {
            String::new()
        }
    );
    render(path, TIMELINE_SIZE, Colours::Exact, &[], |root| {
        let (header, body) = root.split_vertically(104);
        header.draw(&Text::new(
            title.clone(),
            (24, 10),
            ("sans-serif", TITLE_PX).into_font().color(&INK),
        ))?;
        let sub = wrap(&subtitle, 170);
        for (i, line) in sub.iter().enumerate() {
            header.draw(&Text::new(
                line.clone(),
                (24, 42 + 18 * i as i32),
                ("sans-serif", LABEL_PX).into_font().color(&INK),
            ))?;
        }
        legend_row(
            &header,
            (24, 42 + 18 * sub.len() as i32 + 14),
            LABEL_PX,
            &[
                (Mark::Line(INK, 2), "|f|, |m|".into()),
                (Mark::Line(AXIS_COLOURS[0], 1), "fx, mx".into()),
                (Mark::Line(AXIS_COLOURS[1], 1), "fy, my".into()),
                (Mark::Line(AXIS_COLOURS[2], 1), "fz, mz".into()),
                (Mark::Dashed(INK, 2), "baseline (quiet level; component colours)".into()),
                (Mark::Shade(SHADE, 1.0), "event, numbered (vermillion: flagged)".into()),
                (Mark::Triangle(VERMILLION), "spike removed".into()),
            ],
        )?;
        let (force_area, torque_area) = body.split_vertically(body.dim_in_pixel().1 / 2);
        panel(&force_area, data, json, axis, Quantity::Force)?;
        panel(&torque_area, data, json, axis, Quantity::Torque)?;
        Ok(())
    })
}

/// Force or torque.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Force,
    Torque,
}

impl Quantity {
    /// The first of its four [`channels`] (magnitude, x, y, z).
    fn first_channel(self) -> usize {
        match self {
            Self::Force => 0,
            Self::Torque => 4,
        }
    }

    fn axis_label(self, frame: &str) -> String {
        match self {
            Self::Force => format!("force (N), frame {frame}"),
            Self::Torque => format!("torque (N·m), frame {frame}"),
        }
    }
}

/// The baseline levels of the contacts: time span and [`channels`].
fn levels(data: &PlotData) -> Vec<(f64, f64, [f64; 8])> {
    let mut out: Vec<(f64, f64, [f64; 8])> = Vec::new();
    let mut add = |l: &Level| {
        let entry = (l.start_secs, l.end_secs, channels(&l.wrench));
        if !out.iter().any(|o| o.0 == entry.0 && o.1 == entry.1) {
            out.push(entry);
        }
    };
    for c in &data.contacts {
        if let Some(l) = &c.result.baseline.before {
            add(l);
        }
        if let Some(l) = &c.result.baseline.after {
            add(l);
        }
    }
    out
}

fn panel(
    area: &Area<'_>,
    data: &PlotData,
    json: &LocateJson,
    axis: TimeAxis,
    quantity: Quantity,
) -> Result<(), Box<dyn std::error::Error>> {
    let first = quantity.first_channel();
    let baseline_levels = levels(data);
    let y = union(
        (first..first + 4).filter_map(|k| data.timeline.range(k)).chain(
            baseline_levels
                .iter()
                .flat_map(|l| (first..first + 4).map(|k| (l.2[k], l.2[k]))),
        ),
    )
    .unwrap_or((-1.0, 1.0));
    let (y0, y1) = padded(y, 0.08);
    // Room on top for the event numbers.
    let y1 = y1 + 0.08 * (y1 - y0);
    let x = (axis.span.0 - axis.offset, axis.span.1 - axis.offset);
    let mut chart: Chart<'_, '_> = ChartBuilder::on(area)
        .margin_left(16)
        .margin_right(28)
        .margin_top(6)
        .margin_bottom(6)
        .x_label_area_size(48)
        .y_label_area_size(86)
        .build_cartesian_2d(x.0..x.1, y0..y1)?;
    let (width_px, _) = chart.plotting_area().dim_in_pixel();
    let px_secs = (x.1 - x.0) / f64::from(width_px.max(1));
    // Events: shading at least one pixel wide, under the grid.
    chart.draw_series(json.contacts.iter().map(|c| {
        let a = c.t_start - axis.offset;
        let b = (c.t_end - axis.offset).max(a + px_secs);
        Rectangle::new([(a, y0), (b, y1)], SHADE.filled())
    }))?;
    chart
        .configure_mesh()
        .x_desc(axis.label())
        .y_desc(quantity.axis_label(&json.frame))
        .label_style(("sans-serif", LABEL_PX))
        .axis_desc_style(("sans-serif", CAPTION_PX))
        .max_light_lines(0)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .bold_line_style(GRID)
        .x_labels(12)
        .y_labels(8)
        .draw()?;
    // Baselines dashed under the data, so that the data stays readable.
    for (k, colour) in (first..first + 4).zip([INK, AXIS_COLOURS[0], AXIS_COLOURS[1], AXIS_COLOURS[2]]) {
        let style = colour.stroke_width(2);
        for l in &baseline_levels {
            let a = l.0 - axis.offset;
            let b = (l.1 - axis.offset).max(a + px_secs);
            chart.draw_series(DashedLineSeries::new([(a, l.2[k]), (b, l.2[k])], 9, 5, style))?;
        }
    }
    for i in (1..4).chain([0]) {
        let k = first + i;
        let (colour, width) = if i == 0 { (INK, 2) } else { (AXIS_COLOURS[i - 1], 1) };
        let cols = columns(data.timeline.bins(), k, axis.span, width_px, axis.offset);
        draw_envelope(&mut chart, &cols, colour, width)?;
    }
    if data.timeline.bins().is_empty() {
        chart.draw_series(std::iter::once(Text::new(
            "no sample reached the event layer: the log is too short, or its noise could not be estimated (see the warnings)",
            (x.0 + 0.02 * (x.1 - x.0), 0.5 * (y0 + y1)),
            ("sans-serif", CAPTION_PX).into_font().color(&INK),
        )))?;
    }
    if quantity == Quantity::Force {
        // Event numbers, skipping those that would overlap.
        let digits = json.contacts.len().max(1).to_string().len() as f64;
        let gap_px = digits * LABEL_GAP_PX_PER_DIGIT + LABEL_SPACE_PX;
        let mut last_px = f64::NEG_INFINITY;
        let mut labels = Vec::new();
        for (i, c) in json.contacts.iter().enumerate() {
            let mid = 0.5 * (c.t_start + c.t_end) - axis.offset;
            let at_px = (mid - x.0) / px_secs;
            if at_px - last_px >= gap_px {
                last_px = at_px;
                let colour = if c.flags.is_empty() { INK } else { VERMILLION };
                labels.push(Text::new(
                    (i + 1).to_string(),
                    (mid, y1),
                    ("sans-serif", CAPTION_PX)
                        .into_font()
                        .color(&colour)
                        .pos(Pos::new(HPos::Center, VPos::Top)),
                ));
            }
        }
        chart.draw_series(labels)?;
        // Spikes: one mark per pixel column.
        let mut marks: Vec<f64> = Vec::new();
        for t in &data.spikes_secs {
            let t = t - axis.offset;
            if marks.last().is_none_or(|last| t - last >= 3.0 * px_secs) {
                marks.push(t);
            }
        }
        let base = y0 + 0.04 * (y1 - y0);
        chart.draw_series(
            marks
                .iter()
                .map(|t| TriangleMarker::new((*t, base), 7, VERMILLION.filled())),
        )?;
    }
    Ok(())
}

/// `text` broken at spaces into lines of at most `width` characters.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let last = lines.last_mut().expect("never empty");
        if !last.is_empty() && last.chars().count() + 1 + word.chars().count() > width {
            lines.push(word.to_owned());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    lines
}
