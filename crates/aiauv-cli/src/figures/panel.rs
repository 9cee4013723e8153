//! One panel of a figure: its heading, its axes, its curves with their reference lines and
//! marks, and its legend strip.

use super::frame::Frame;
use super::{CONTACT, LEGEND_W, PALETTE, TITLE_FONT, err, symlog_tick, tick, wrap};
use crate::layout::{Rect, clip_to_band, label_spot};
use crate::panels::Panel;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// The panel's chart: time along x, the (possibly symlog) value along y.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Each piece of each curve: its colour, whether dashed, its points.
type Piece = (RGBColor, bool, Vec<(f64, f64)>);

/// Pixels of the plot area, relative to its corner, at chart coordinates.
struct Pixels {
    base: (i32, i32),
    coord: Cartesian2d<RangedCoordf64, RangedCoordf64>,
}

impl Pixels {
    fn at(&self, x: f64, y: f64) -> (f64, f64) {
        let (a, b) = self.coord.translate(&(x, y));
        ((a - self.base.0) as f64, (b - self.base.1) as f64)
    }
}

/// Where labels go: clear of the curves' pixels (`ink`) and of the labels `placed` before, within
/// the plot's horizontal extent `left..right`.
struct Labels {
    ink: Vec<(f64, f64)>,
    placed: Vec<Rect>,
    left: f64,
    right: f64,
}

/// Draws panel `p` (the samples at times `t`) into `area`, with the contact line at `contact`.
pub(super) fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    t: &[f64],
    p: &Panel,
    contact: Option<&(f64, String)>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    let rest = draw_heading(area, p, w)?;
    let (plot, legend) = rest.split_horizontally(w.saturating_sub(LEGEND_W));
    let f = Frame::of(t, p);
    let mut chart = axes(&plot, p, &f)?;
    let lines = curve_pieces(t, p, &f);
    let px = Pixels {
        base: plot.get_base_pixel(),
        coord: chart.as_coord_spec().clone(),
    };
    let mut ink: Vec<(f64, f64)> = Vec::new();
    for (_, _, pts) in &lines {
        let step = pts.len().div_ceil(3000).max(1);
        ink.extend(pts.iter().step_by(step).map(|(x, y)| px.at(*x, *y)));
    }
    let mut labels = Labels {
        ink,
        placed: Vec::new(),
        left: px.at(f.t0, 0.0).0,
        right: px.at(f.t1, 0.0).0,
    };
    draw_refs(&mut chart, &plot, p, &f, &px, &mut labels)?;
    for (colour, dashed, pts) in lines {
        if dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 9, 6, colour.stroke_width(2)))
                .map_err(err)?;
        } else {
            chart
                .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
                .map_err(err)?;
        }
    }
    draw_marker(&mut chart, &plot, p, &f, &px, &labels)?;
    // A run that stopped on a contact ends at its last sample, at or just before it.
    let t_end = t.last().copied().unwrap_or(f.t1);
    let contact = contact.map(|(tc, l)| (tc.min(t_end), l));
    if let Some((tc, _)) = contact.filter(|(tc, _)| *tc >= f.t0 && *tc <= f.t1) {
        draw_contact(&mut chart, &f, tc)?;
    }
    draw_legend(&legend, p)
}

/// The panel's title (wrapped) and note over it; returns the area below.
fn draw_heading<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    w: u32,
) -> Result<DrawingArea<DB, Shift>>
where
    DB::ErrorType: 'static,
{
    let chars = ((w as f64 - 20.0) / (0.56 * TITLE_FONT as f64)) as usize;
    let mut lines = wrap(&p.title, chars.max(20));
    let note_lines = p
        .note
        .as_deref()
        .map(|n| wrap(n, (chars as f64 * 1.3) as usize))
        .unwrap_or_default();
    let head = 8 + (TITLE_FONT + 4) * lines.len() as u32 + 17 * note_lines.len() as u32;
    let (top, rest) = area.split_vertically(head);
    for (k, l) in lines.drain(..).enumerate() {
        top.draw(&Text::new(
            l,
            (10, 4 + (TITLE_FONT as i32 + 4) * k as i32),
            ("sans-serif", TITLE_FONT).into_font(),
        ))
        .map_err(err)?;
    }
    let y0 = head as i32 - 17 * note_lines.len() as i32 - 2;
    for (k, l) in note_lines.iter().enumerate() {
        top.draw(&Text::new(
            l.clone(),
            (10, y0 + 17 * k as i32),
            ("sans-serif", 14).into_font().color(&RGBColor(80, 80, 80)),
        ))
        .map_err(err)?;
    }
    Ok(rest)
}

/// The chart over the frame, with its mesh, ticks and axis labels drawn.
fn axes<'a, DB: DrawingBackend>(
    plot: &'a DrawingArea<DB, Shift>,
    p: &Panel,
    f: &Frame,
) -> Result<Chart<'a, DB>>
where
    DB::ErrorType: 'static,
{
    let symlog_axis = f.symlog;
    let yspan = f.yhi - f.ylo;
    let xspan = f.t1 - f.t0;
    let mut chart = ChartBuilder::on(plot)
        .margin_top(6)
        .margin_left(6)
        .margin_right(28)
        .margin_bottom(4)
        .x_label_area_size(44)
        .y_label_area_size(78)
        .build_cartesian_2d(f.t0..f.t1, f.ylo..f.yhi)
        .map_err(err)?;
    let xfmt = move |x: &f64| tick(*x, xspan);
    let yfmt = move |y: &f64| {
        if symlog_axis {
            symlog_tick(*y)
        } else {
            tick(*y, yspan)
        }
    };
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(p.ylabel.as_str())
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// The curves' pieces within the frame (cut where they leave a panel's fixed limits).
fn curve_pieces(t: &[f64], p: &Panel, f: &Frame) -> Vec<Piece> {
    let mut lines: Vec<Piece> = Vec::new();
    for c in &p.series {
        let colour = PALETTE[c.colour % PALETTE.len()];
        let pts: Vec<(f64, f64)> = t
            .iter()
            .zip(&c.values)
            .enumerate()
            .filter(|(k, (_, v))| v.is_finite() && f.shows(t[*k]))
            .map(|(_, (a, b))| (*a, f.tr(*b)))
            .collect();
        match p.ylim {
            Some((lo, hi)) => lines.extend(
                clip_to_band(&pts, lo, hi)
                    .into_iter()
                    .map(|piece| (colour, c.dashed, piece)),
            ),
            None => lines.push((colour, c.dashed, pts)),
        }
    }
    lines
}

/// The reference lines in view (zero solid, the others dashed red) and their labels.
fn draw_refs<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    plot: &DrawingArea<DB, Shift>,
    p: &Panel,
    f: &Frame,
    px: &Pixels,
    labels: &mut Labels,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let label_font = TextStyle::from(("sans-serif", 13).into_font());
    for r in &p.refs {
        let v = f.tr(r.value);
        if !(v >= f.ylo && v <= f.yhi) {
            continue;
        }
        let zero = r.value == 0.0;
        let colour = if zero {
            RGBColor(60, 60, 60)
        } else {
            RGBColor(190, 30, 45)
        };
        let ends = [(f.t0, v), (f.t1, v)];
        if zero {
            chart
                .draw_series(LineSeries::new(ends, colour.stroke_width(1)))
                .map_err(err)?;
        } else {
            chart
                .draw_series(DashedLineSeries::new(ends, 8, 6, colour.stroke_width(1)))
                .map_err(err)?;
        }
        let (w, h) = plot
            .estimate_text_size(&r.label, &label_font)
            .map_err(err)?;
        let spot = label_spot(
            &labels.ink,
            px.at(f.t0, v).1,
            (w as f64 + 4.0, h as f64 + 2.0),
            (labels.left, labels.right - labels.left),
            &labels.placed,
        );
        labels.placed.push(spot);
        plot.draw(&Text::new(
            r.label.clone(),
            (spot.0 as i32 + 2, spot.1 as i32 + 1),
            label_font.clone().color(&colour),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// The panel's marked point, with its label beside it.
fn draw_marker<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    plot: &DrawingArea<DB, Shift>,
    p: &Panel,
    f: &Frame,
    px: &Pixels,
    labels: &Labels,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let Some((mt, mv, label)) = &p.marker else {
        return Ok(());
    };
    let v = f.tr(*mv);
    if !(v >= f.ylo && v <= f.yhi && *mt >= f.t0 && *mt <= f.t1) {
        return Ok(());
    }
    chart
        .draw_series(std::iter::once(Circle::new(
            (*mt, v),
            5,
            BLACK.stroke_width(2),
        )))
        .map_err(err)?;
    let font = TextStyle::from(("sans-serif", 14).into_font());
    let (w, h) = plot.estimate_text_size(label, &font).map_err(err)?;
    let (mx, my) = px.at(*mt, v);
    // Beside the mark, on the side with room, clear of the curves and the other labels.
    let from = (mx - w as f64 - 40.0).max(labels.left);
    let spot = label_spot(
        &labels.ink,
        my,
        (w as f64 + 4.0, h as f64 + 2.0),
        (from, (mx + w as f64 + 40.0).min(labels.right) - from),
        &labels.placed,
    );
    plot.draw(&Text::new(
        label.clone(),
        (spot.0 as i32 + 2, spot.1 as i32 + 1),
        font.color(&BLACK),
    ))
    .map_err(err)?;
    Ok(())
}

/// The dashed line of a contact at `tc`, labelled.
fn draw_contact<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, f: &Frame, tc: f64) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (xspan, yspan) = (f.t1 - f.t0, f.yhi - f.ylo);
    chart
        .draw_series(DashedLineSeries::new(
            [(tc, f.ylo), (tc, f.yhi)],
            6,
            4,
            CONTACT.stroke_width(2),
        ))
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Text::new(
            "contact",
            (tc - 0.09 * xspan, f.yhi - 0.05 * yspan),
            ("sans-serif", 14).into_font().color(&CONTACT),
        )))
        .map_err(err)?;
    Ok(())
}

/// The legend strip beside the plot: each curve's line (dashed or solid) and label.
fn draw_legend<DB: DrawingBackend>(legend: &DrawingArea<DB, Shift>, p: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let mut y = 12;
    for c in &p.series {
        let colour = PALETTE[c.colour % PALETTE.len()];
        let style = colour.stroke_width(2);
        if c.dashed {
            for k in 0..3 {
                legend
                    .draw(&PathElement::new(
                        vec![(4 + 10 * k, y), (10 + 10 * k, y)],
                        style,
                    ))
                    .map_err(err)?;
            }
        } else {
            legend
                .draw(&PathElement::new(vec![(4, y), (30, y)], style))
                .map_err(err)?;
        }
        for (k, l) in wrap(&c.label, 20).into_iter().enumerate() {
            legend
                .draw(&Text::new(
                    l,
                    (36, y - 8 + 16 * k as i32),
                    ("sans-serif", 14).into_font(),
                ))
                .map_err(err)?;
            if k > 0 {
                y += 16;
            }
        }
        y += 20;
    }
    Ok(())
}
