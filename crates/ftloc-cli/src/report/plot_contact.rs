//! `contact-NN.png`: one contact. Top: force and torque over the event and
//! a margin, onset and end marked, the baseline dashed. Middle: the lines
//! of action projected on the XOY, XOZ and YOZ planes around the estimate,
//! with the 1- and 3-sigma ellipses of the projected covariance (the
//! source work's pictures). Bottom: the torque residual over time. The
//! caption has the numbers of the table.

use std::path::Path;

use ftloc_core::LineOfAction;
use ftloc_io::contact_json::{ContactJson, LocateJson};
use nalgebra::{Matrix3, Vector3};
use plotters::prelude::*;

use super::plot_data::{ContactPlot, PlotData};
use super::plot_mesh::{MeshOutline, PLANES};
use super::plot_style::{
    AXIS_COLOURS, Area, BLUE, Chart, Colours, GREEN, GRID, INK, Mark, ORANGE, SHADE, SKY_BLUE, VERMILLION, columns,
    draw_envelope, legend_row, padded, render, sig, tick_label, union,
};
use super::plot_timeline::{EPOCH_SECS, wrap};

/// Size of a `contact-NN.png` (pixels): the four panels legible at 100 %
/// zoom, 44 % fewer pixels than the first version's 1600 × 1300 (the time
/// to draw and encode grows with them).
pub const CONTACT_SIZE: (u32, u32) = (1200, 980);
/// Font size of the picture's title.
const TITLE_PX: u32 = 21;
/// Font size of the panel titles.
const CAPTION_PX: u32 = 15;
/// Font size of the caption lines under the title.
const HEADER_PX: u32 = 14;
/// Font size of tick labels, axis names and legends.
const LABEL_PX: u32 = 13;
/// Heights (pixels) of the header, the wrench row and the planes row; the
/// residual row takes the rest.
const ROWS_PX: (u32, u32, u32) = (84, 250, 400);
/// Width (pixels) of a time axis' label area (left) and height of its
/// tick area (bottom).
const TIME_LABELS_PX: (u32, u32) = (66, 38);

/// Most lines of action drawn per plane (evenly spaced among the
/// collected ones): the crossing stays as clear, and halving the 150
/// collected saved a third of the drawing time.
const DRAWN_LINES: usize = 75;
/// The tool mesh's outline: a mid grey, apart from the near-black marks,
/// the light grid and the colours of the data.
const MESH: RGBColor = RGBColor(110, 110, 110);
/// The colours given their numbers first ([`render`]'s seeds): every
/// colour drawn with anti-aliased edges on the white background, and the
/// traces and marks on the shaded event.
const SEEDS: &[(RGBColor, &[RGBColor])] = &[
    (WHITE, &[ORANGE, SKY_BLUE, GREEN, BLUE, VERMILLION, INK, MESH, BLACK]),
    (SHADE, &[ORANGE, SKY_BLUE, GREEN, INK]),
];
/// Points on an ellipse outline.
const ELLIPSE_POINTS: usize = 96;
/// Half-width of a projection panel, in 3-sigma radii of the largest
/// projected ellipse (so that the ellipses are visible and the lines'
/// crossing around them too).
const PANEL_SIGMAS: f64 = 6.0;
/// Smallest half-width (mm) of a projection panel.
const PANEL_MIN_HALF_MM: f64 = 0.5;
/// Half-width (mm) of the projection panels of an unobservable contact.
const UNOBSERVABLE_HALF_MM: f64 = 25.0;

type Fallible = Result<(), Box<dyn std::error::Error>>;

/// Draws the picture of contact `number` (1-based) into `path`.
///
/// # Errors
/// A drawing error or a file that cannot be written.
pub fn draw_contact(
    path: &Path,
    number: usize,
    plot: &ContactPlot,
    contact: &ContactJson,
    data: &PlotData,
    json: &LocateJson,
) -> anyhow::Result<()> {
    let offset = json
        .log
        .as_ref()
        .and_then(|l| l.t_first)
        .filter(|t| t.abs() >= EPOCH_SECS)
        .unwrap_or(0.0);
    let (header_lines, title) = caption(number, plot, contact, json, offset);
    render(path, CONTACT_SIZE, Colours::Snapped, SEEDS, |root| {
        let (header, body) = root.split_vertically(ROWS_PX.0);
        header.draw(&Text::new(
            title.clone(),
            (16, 8),
            ("sans-serif", TITLE_PX).into_font().color(&INK),
        ))?;
        for (i, line) in header_lines.iter().enumerate() {
            header.draw(&Text::new(
                line.clone(),
                (16, 36 + 16 * i as i32),
                ("sans-serif", HEADER_PX).into_font().color(&INK),
            ))?;
        }
        let (wrench_row, rest) = body.split_vertically(ROWS_PX.1);
        let (planes_row, residual_row) = rest.split_vertically(ROWS_PX.2);
        let (force, torque) = wrench_row.split_horizontally(CONTACT_SIZE.0 / 2);
        wrench_panel(&force, plot, &json.frame, offset, false)?;
        wrench_panel(&torque, plot, &json.frame, offset, true)?;
        let planes = planes_row.split_evenly((1, 3));
        for (k, area) in planes.iter().enumerate() {
            plane_panel(area, plot, contact, data.mesh_outline.as_ref(), &json.frame, k)?;
        }
        residual_panel(&residual_row, plot, data, &json.frame, offset)?;
        Ok(())
    })
}

/// The title and the caption lines: point, sigma, spread, samples, flags.
fn caption(
    number: usize,
    plot: &ContactPlot,
    c: &ContactJson,
    json: &LocateJson,
    offset: f64,
) -> (Vec<String>, String) {
    let title = format!(
        "Contact {number} of {}: t = {:.4} to {:.4} s{} ({:.3} s), method {}",
        json.contacts.len(),
        c.t_start - offset,
        c.t_end - offset,
        if offset != 0.0 { " after t0" } else { "" },
        c.t_end - c.t_start,
        json.method
    );
    let mm = |v: f64, d: usize| format!("{:.d$}", v * 1e3);
    let point = match (&c.point, &c.std) {
        (Some(p), Some(s)) => format!(
            "point (x, y, z) in frame {} = ({}, {}, {}) mm, σ = ({}, {}, {}) mm",
            json.frame,
            mm(p[0], 2),
            mm(p[1], 2),
            mm(p[2], 2),
            mm(s[0], 3),
            mm(s[1], 3),
            mm(s[2], 3)
        ),
        _ => format!(
            "no point ({}): the contact is on the line through ({}, {}, {}) mm along ({:.3}, {:.3}, {:.3})",
            if c.spread_deg < 3.0 {
                "not observable: the force directions hardly turned"
            } else {
                "not observable: see the flags"
            },
            mm(c.line.point[0], 2),
            mm(c.line.point[1], 2),
            mm(c.line.point[2], 2),
            c.line.direction[0],
            c.line.direction[1],
            c.line.direction[2]
        ),
    };
    let flags = if c.flags.is_empty() {
        "none".to_owned()
    } else {
        c.flags.join(", ")
    };
    let second = format!(
        "spread {:.1}°, {} samples, peak force {:.2} N, residual RMS {} N·mm, χ²/ν {:.2}, spikes {}, flags: {flags}; {}",
        c.spread_deg,
        c.samples,
        c.peak_force,
        sig(c.residual_rms * 1e3, 3),
        c.reduced_chi_square,
        c.spikes,
        if plot.differences {
            "estimated on the differences from the baseline"
        } else {
            "estimated on the wrenches themselves (no baseline subtracted)"
        }
    );
    let mut lines = vec![point];
    lines.extend(wrap(&second, 160));
    lines.truncate(3);
    (lines, title)
}

/// Force (or torque) components over the window: the event shaded, onset
/// and end dashed, the baseline dashed in each component's colour.
fn wrench_panel(area: &Area<'_>, plot: &ContactPlot, frame: &str, offset: f64, torque: bool) -> Fallible {
    let first = if torque { 3 } else { 0 };
    let r = &plot.result;
    let (w0, w1) = plot.window_secs;
    let baseline_points: Vec<(f64, [f64; 6])> = (0..=64)
        .map(|i| {
            let t = w0 + (w1 - w0) * f64::from(i) / 64.0;
            let v = r.baseline.at(t).to_vector();
            (t, [v[0], v[1], v[2], v[3], v[4], v[5]])
        })
        .collect();
    let has_baseline = r.baseline.is_some();
    let y = union(
        (first..first + 3).filter_map(|k| plot.wrench.range(k)).chain(
            baseline_points
                .iter()
                .filter(|_| has_baseline)
                .flat_map(|(_, v)| (first..first + 3).map(|k| (v[k], v[k]))),
        ),
    )
    .unwrap_or((-1.0, 1.0));
    let (y0, y1) = padded(y, 0.08);
    // Room on top for the legend.
    let y1 = y1 + 0.16 * (y1 - y0);
    let x = (w0 - offset, w1 - offset);
    let (title, unit, names) = if torque {
        ("Torque", "N·m", ["mx", "my", "mz"])
    } else {
        ("Force", "N", ["fx", "fy", "fz"])
    };
    let area = area.titled(
        &format!("{title} over the event (shaded) and a margin"),
        ("sans-serif", CAPTION_PX).into_font().color(&INK),
    )?;
    let mut chart: Chart<'_, '_> = ChartBuilder::on(&area)
        .margin_left(8)
        .margin_right(16)
        .margin_bottom(2)
        .x_label_area_size(TIME_LABELS_PX.1)
        .y_label_area_size(TIME_LABELS_PX.0)
        .build_cartesian_2d(x.0..x.1, y0..y1)?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(r.t_start - offset, y0), (r.t_end - offset, y1)],
        SHADE.filled(),
    )))?;
    chart
        .configure_mesh()
        .x_desc(if offset != 0.0 { "time after t0 (s)" } else { "time (s)" })
        .y_desc(format!("{} ({unit}), frame {frame}", title.to_lowercase()))
        .label_style(("sans-serif", LABEL_PX))
        .axis_desc_style(("sans-serif", LABEL_PX))
        .max_light_lines(0)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .bold_line_style(GRID)
        .x_labels(7)
        .y_labels(6)
        .draw()?;
    let (width_px, _) = chart.plotting_area().dim_in_pixel();
    for (i, colour) in AXIS_COLOURS.into_iter().enumerate() {
        let k = first + i;
        if has_baseline {
            chart.draw_series(DashedLineSeries::new(
                baseline_points.iter().map(|(t, v)| (t - offset, v[k])),
                8,
                5,
                colour.stroke_width(2),
            ))?;
        }
        let cols = columns(plot.wrench.bins(), k, plot.window_secs, width_px, offset);
        draw_envelope(&mut chart, &cols, colour, 2)?;
    }
    for t in [r.t_start, r.t_end] {
        chart.draw_series(DashedLineSeries::new(
            [(t - offset, y0), (t - offset, y1)],
            6,
            4,
            INK.stroke_width(2),
        ))?;
    }
    let mut entries: Vec<(Mark, String)> = (0..3)
        .map(|i| (Mark::Line(AXIS_COLOURS[i], 2), names[i].to_owned()))
        .collect();
    if has_baseline {
        entries.push((Mark::Dashed(INK, 2), "baseline (colours of x, y, z)".into()));
    }
    entries.push((Mark::Dashed(INK, 2), "onset, end".into()));
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let (bx, by) = area.get_base_pixel();
    legend_row(&area, (xs.start - bx + 12, ys.start - by + 13), LABEL_PX, &entries)?;
    Ok(())
}

/// The 2×2 covariance of axes `(a, b)` (mm²) and its ellipse outline at
/// `k` sigma around `centre` (mm).
fn ellipse(cov: &Matrix3<f64>, (a, b): (usize, usize), centre: (f64, f64), k: f64) -> Vec<(f64, f64)> {
    let (saa, sbb, sab) = (cov[(a, a)] * 1e6, cov[(b, b)] * 1e6, cov[(a, b)] * 1e6);
    let (l1, l2, angle) = eigen2(saa, sbb, sab);
    let (r1, r2) = (k * l1.max(0.0).sqrt(), k * l2.max(0.0).sqrt());
    let (c, s) = (angle.cos(), angle.sin());
    (0..=ELLIPSE_POINTS)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / ELLIPSE_POINTS as f64;
            let (u, v) = (r1 * t.cos(), r2 * t.sin());
            (centre.0 + u * c - v * s, centre.1 + u * s + v * c)
        })
        .collect()
}

/// Eigenvalues (larger first) and the angle of the first eigenvector of
/// the symmetric matrix `[[a, c], [c, b]]`.
fn eigen2(a: f64, b: f64, c: f64) -> (f64, f64, f64) {
    let mean = 0.5 * (a + b);
    let radius = (0.25 * (a - b) * (a - b) + c * c).sqrt();
    (mean + radius, mean - radius, 0.5 * (2.0 * c).atan2(a - b))
}

/// The part of the line `p + s d` inside the box `[x0, x1] × [y0, y1]`
/// (Liang–Barsky), if any.
fn clip(p: (f64, f64), d: (f64, f64), xr: (f64, f64), yr: (f64, f64)) -> Option<[(f64, f64); 2]> {
    clip_range(p, d, xr, yr, (f64::NEG_INFINITY, f64::INFINITY))
}

/// The part of the segment `[p, q]` inside the box.
fn clip_segment(p: (f64, f64), q: (f64, f64), xr: (f64, f64), yr: (f64, f64)) -> Option<[(f64, f64); 2]> {
    clip_range(p, (q.0 - p.0, q.1 - p.1), xr, yr, (0.0, 1.0))
}

/// [`clip`] for `s` in `[lo, hi]`.
fn clip_range(
    p: (f64, f64),
    d: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (mut lo, mut hi): (f64, f64),
) -> Option<[(f64, f64); 2]> {
    for (pk, dk, a, b) in [(p.0, d.0, x0, x1), (p.1, d.1, y0, y1)] {
        if dk.abs() < 1e-12 {
            if pk < a || pk > b {
                return None;
            }
        } else {
            let (s0, s1) = ((a - pk) / dk, (b - pk) / dk);
            lo = lo.max(s0.min(s1));
            hi = hi.min(s0.max(s1));
        }
    }
    (lo < hi && lo.is_finite() && hi.is_finite())
        .then_some([(p.0 + lo * d.0, p.1 + lo * d.1), (p.0 + hi * d.0, p.1 + hi * d.1)])
}

/// The lines of action projected on plane `k` of [`PLANES`] around the
/// estimate, with its 1- and 3-sigma ellipses; with a mesh, its outline
/// and the estimate on it (`contact`'s point when its source is the mesh).
fn plane_panel(
    area: &Area<'_>,
    plot: &ContactPlot,
    contact: &ContactJson,
    outline: Option<&MeshOutline>,
    frame: &str,
    k: usize,
) -> Fallible {
    const NAMES: [&str; 3] = ["x", "y", "z"];
    let (a, b) = PLANES[k];
    let est = &plot.result.estimate;
    let on_mesh: Option<Vector3<f64>> = contact
        .point
        .filter(|_| matches!(contact.source.as_deref(), Some("mesh" | "fused")))
        .map(|p| Vector3::new(p[0], p[1], p[2]) * 1e3);
    let centre3: Vector3<f64> = est
        .point()
        .map(|p| p.coords * 1e3)
        .or(on_mesh)
        .unwrap_or(est.line.point.coords * 1e3);
    let centre = (centre3[a], centre3[b]);
    let half = match est.covariance() {
        Some(cov) => {
            let (l1, _, _) = eigen2(cov[(a, a)] * 1e6, cov[(b, b)] * 1e6, cov[(a, b)] * 1e6);
            (PANEL_SIGMAS * 3.0 * l1.max(0.0).sqrt()).max(PANEL_MIN_HALF_MM)
        }
        _ => UNOBSERVABLE_HALF_MM,
    };
    let plane = format!("{}O{}", NAMES[a].to_uppercase(), NAMES[b].to_uppercase());
    let area = area.titled(
        &format!("{plane}: lines of action projected, ±{} mm", sig(half, 2)),
        ("sans-serif", CAPTION_PX).into_font().color(&INK),
    )?;
    let (w, h) = area.dim_in_pixel();
    let (label_x, label_y, margin) = (38u32, 62u32, 8u32);
    let plot_w = f64::from(w.saturating_sub(label_y + 2 * margin).max(1));
    let plot_h = f64::from(h.saturating_sub(label_x + 2 * margin).max(1));
    // Equal scales on both axes.
    let (hx, hy) = if plot_w >= plot_h {
        (half * plot_w / plot_h, half)
    } else {
        (half, half * plot_h / plot_w)
    };
    let xr = (centre.0 - hx, centre.0 + hx);
    let yr = (centre.1 - hy, centre.1 + hy);
    let mut chart: Chart<'_, '_> = ChartBuilder::on(&area)
        .margin(margin)
        .x_label_area_size(label_x)
        .y_label_area_size(label_y)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    chart
        .configure_mesh()
        .x_desc(format!("{} (mm), frame {frame}", NAMES[a]))
        .y_desc(format!("{} (mm), frame {frame}", NAMES[b]))
        .label_style(("sans-serif", LABEL_PX))
        .axis_desc_style(("sans-serif", LABEL_PX))
        .max_light_lines(0)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .bold_line_style(GRID)
        .x_labels(5)
        .y_labels(5)
        .draw()?;
    let line_style = BLUE.mix(0.35).stroke_width(1);
    let project = |l: &LineOfAction| {
        let p = l.point * 1e3;
        ((p[a], p[b]), (l.direction[a], l.direction[b]))
    };
    let step = plot.lines.len().div_ceil(DRAWN_LINES).max(1);
    let drawn = plot.lines.len().div_ceil(step);
    chart.draw_series(plot.lines.iter().step_by(step).filter_map(|l| {
        let (p, d) = project(l);
        if d.0.hypot(d.1) < 1e-6 {
            // Perpendicular to the plane: a point.
            return None;
        }
        clip(p, d, xr, yr).map(|seg| PathElement::new(seg.to_vec(), line_style))
    }))?;
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
        .label(if drawn == plot.lines.len() {
            format!("lines of action ({drawn})")
        } else {
            format!("lines of action ({drawn} of {})", plot.lines.len())
        })
        .legend(move |(px, py)| PathElement::new(vec![(px, py), (px + 22, py)], BLUE.stroke_width(2)));
    if let Some(outline) = outline {
        let segments: Vec<[(f64, f64); 2]> = outline.planes[k]
            .iter()
            .filter_map(|[p, q]| clip_segment((p.0 * 1e3, p.1 * 1e3), (q.0 * 1e3, q.1 * 1e3), xr, yr))
            .collect();
        let label = if segments.is_empty() {
            "tool mesh outline (out of view)".to_owned()
        } else {
            "tool mesh outline".to_owned()
        };
        chart
            .draw_series(
                segments
                    .into_iter()
                    .map(|seg| PathElement::new(seg.to_vec(), MESH.stroke_width(2))),
            )?
            .label(label)
            .legend(|(px, py)| PathElement::new(vec![(px, py), (px + 22, py)], MESH.stroke_width(2)));
    }
    if let Some(p) = on_mesh {
        chart
            .draw_series(std::iter::once(Circle::new((p[a], p[b]), 7, INK.stroke_width(2))))?
            .label(format!(
                "estimate on the mesh ({})",
                contact.source.as_deref().unwrap_or("mesh")
            ))
            .legend(|(px, py)| Circle::new((px + 11, py), 6, INK.stroke_width(2)));
    }
    if let Some(cov) = &est.covariance() {
        chart
            .draw_series(std::iter::once(PathElement::new(
                ellipse(cov, (a, b), centre, 1.0),
                VERMILLION.stroke_width(3),
            )))?
            .label("1σ ellipse")
            .legend(|(px, py)| PathElement::new(vec![(px, py), (px + 22, py)], VERMILLION.stroke_width(3)));
        chart
            .draw_series(DashedLineSeries::new(
                ellipse(cov, (a, b), centre, 3.0),
                7,
                5,
                VERMILLION.stroke_width(2),
            ))?
            .label("3σ ellipse")
            .legend(|(px, py)| {
                EmptyElement::at((px, py))
                    + PathElement::new(vec![(0, 0), (8, 0)], VERMILLION.stroke_width(2))
                    + PathElement::new(vec![(14, 0), (22, 0)], VERMILLION.stroke_width(2))
            });
        chart
            .draw_series(std::iter::once(Cross::new(centre, 7, INK.stroke_width(2))))?
            .label(if on_mesh.is_some() {
                "estimate from the wrench"
            } else {
                "estimate"
            })
            .legend(|(px, py)| Cross::new((px + 11, py), 6, INK.stroke_width(2)));
    } else {
        // The line the contact lies on.
        let (p, d) = project(&est.line);
        if let Some(seg) = clip(p, d, xr, yr) {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    seg.to_vec(),
                    VERMILLION.stroke_width(3),
                )))?
                .label("the contact's line (no point)")
                .legend(|(px, py)| PathElement::new(vec![(px, py), (px + 22, py)], VERMILLION.stroke_width(3)));
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE)
        .border_style(INK)
        .label_font(("sans-serif", LABEL_PX - 1))
        .margin(4)
        .draw()?;
    Ok(())
}

/// The torque residual `|m - p × f|` over the event, with the level the
/// noise model expects.
fn residual_panel(area: &Area<'_>, plot: &ContactPlot, data: &PlotData, frame: &str, offset: f64) -> Fallible {
    let r = &plot.result;
    let area = area.titled(
        "Torque residual at the estimate, |m − p × f| per sample",
        ("sans-serif", CAPTION_PX).into_font().color(&INK),
    )?;
    let expected_nmm = match (r.estimate.point(), data.noise) {
        (Some(p), Some(noise)) => Some(noise.residual_covariance(&p).trace().sqrt() * 1e3),
        _ => None,
    };
    let x = (r.t_start - offset, r.t_end.max(r.t_start + 1e-9) - offset);
    let y_hi = union(
        plot.residual_n_m
            .range(0)
            .map(|(lo, hi)| (lo * 1e3, hi * 1e3))
            .into_iter()
            .chain(expected_nmm.map(|e| (e, e))),
    )
    .map_or(1.0, |(_, hi)| hi * 1.3)
    .max(1e-9);
    let mut chart: Chart<'_, '_> = ChartBuilder::on(&area)
        .margin_left(8)
        .margin_right(16)
        .margin_bottom(4)
        .x_label_area_size(TIME_LABELS_PX.1)
        .y_label_area_size(TIME_LABELS_PX.0)
        .build_cartesian_2d(x.0..x.1, 0.0..y_hi)?;
    chart
        .configure_mesh()
        .x_desc(if offset != 0.0 { "time after t0 (s)" } else { "time (s)" })
        .y_desc(format!("residual (N·mm), frame {frame}"))
        .label_style(("sans-serif", LABEL_PX))
        .axis_desc_style(("sans-serif", LABEL_PX))
        .max_light_lines(0)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .bold_line_style(GRID)
        .x_labels(10)
        .y_labels(6)
        .draw()?;
    if plot.residual_n_m.bins().is_empty() {
        chart.draw_series(std::iter::once(Text::new(
            "no point estimated: no residual",
            (x.0 + 0.05 * (x.1 - x.0), 0.5 * y_hi),
            ("sans-serif", CAPTION_PX).into_font().color(&INK),
        )))?;
        return Ok(());
    }
    let (width_px, _) = chart.plotting_area().dim_in_pixel();
    let mut cols = columns(plot.residual_n_m.bins(), 0, (r.t_start, r.t_end), width_px, offset);
    for c in &mut cols {
        c.lo *= 1e3;
        c.hi *= 1e3;
    }
    draw_envelope(&mut chart, &cols, BLUE, 1)?;
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
        .label("|m − p × f| of each sample")
        .legend(|(px, py)| PathElement::new(vec![(px, py), (px + 22, py)], BLUE.stroke_width(3)));
    if let Some(e) = expected_nmm {
        chart
            .draw_series(DashedLineSeries::new(
                [(x.0, e), (x.1, e)],
                8,
                5,
                VERMILLION.stroke_width(2),
            ))?
            .label(format!("RMS the noise model expects, √tr Σr(p) = {} N·mm", sig(e, 3)))
            .legend(|(px, py)| {
                EmptyElement::at((px, py))
                    + PathElement::new(vec![(0, 0), (8, 0)], VERMILLION.stroke_width(2))
                    + PathElement::new(vec![(14, 0), (22, 0)], VERMILLION.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE)
        .border_style(INK)
        .label_font(("sans-serif", LABEL_PX))
        .margin(5)
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_the_part_inside_the_box() {
        let seg = clip((0.0, 0.0), (1.0, 1.0), (-1.0, 1.0), (-2.0, 2.0)).unwrap();
        assert_eq!(seg, [(-1.0, -1.0), (1.0, 1.0)]);
        assert!(clip((5.0, 0.0), (0.0, 1.0), (-1.0, 1.0), (-1.0, 1.0)).is_none());
        let seg = clip((0.5, 0.0), (0.0, 1.0), (-1.0, 1.0), (-1.0, 1.0)).unwrap();
        assert_eq!(seg, [(0.5, -1.0), (0.5, 1.0)]);
    }

    #[test]
    fn the_ellipse_has_the_covariance_axes() {
        let (l1, l2, angle) = eigen2(4.0, 1.0, 0.0);
        assert_eq!((l1, l2, angle), (4.0, 1.0, 0.0));
        let (l1, l2, angle) = eigen2(2.0, 2.0, 1.0);
        assert!((l1 - 3.0).abs() < 1e-12 && (l2 - 1.0).abs() < 1e-12);
        assert!((angle - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        // 1 mm² along x, 0.25 mm² along y: the 1-sigma outline reaches 1 and 0.5 mm.
        let mut cov = Matrix3::zeros();
        cov[(0, 0)] = 1e-6;
        cov[(1, 1)] = 0.25e-6;
        let pts = ellipse(&cov, (0, 1), (0.0, 0.0), 1.0);
        let max_x = pts.iter().map(|p| p.0).fold(0.0, f64::max);
        let max_y = pts.iter().map(|p| p.1).fold(0.0, f64::max);
        assert!(
            (max_x - 1.0).abs() < 1e-9 && (max_y - 0.5).abs() < 1e-3,
            "{max_x} {max_y}"
        );
    }
}
