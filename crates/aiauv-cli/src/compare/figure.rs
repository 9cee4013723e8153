//! `clearances.png` of `aiauv compare`: the closest approach of every run, by method.

use crate::figures::register_font;
use crate::output::temp_path;
use aiauv_sim::outcome::UnsafeCause;
use aiauv_study::compare::{AvoidMethod, CompareRun};
use anyhow::{Context, Result, anyhow};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor;
use std::path::Path;

/// Where a run's point goes, and its colour class: safe, margin lost or saturated (no contact),
/// contact, or another failure.
fn class(r: &CompareRun) -> usize {
    match r.failure {
        None => 0,
        Some(UnsafeCause::MarginLost | UnsafeCause::Saturated) => 1,
        Some(c) if c.is_contact() => 2,
        Some(_) => 3,
    }
}

const CLASSES: [(&str, RGBColor); 4] = [
    ("safe", RGBColor(30, 90, 200)),
    (
        "no contact, margin lost or saturated",
        RGBColor(230, 140, 20),
    ),
    ("contact", RGBColor(200, 40, 40)),
    (
        "other failure (joint limit, stopped)",
        RGBColor(120, 120, 120),
    ),
];

/// The closest approach of every run, one column of points per method that ran, coloured by
/// outcome, with lines at contact (0) and at the clearance `d_safe` used; points above the top
/// of the plot are drawn on it as triangles.
pub(super) fn figure(runs: &[CompareRun], d_safe: f64, scenes: &str, path: &Path) -> Result<()> {
    register_font();
    let methods: Vec<AvoidMethod> = AvoidMethod::ALL
        .into_iter()
        .filter(|m| runs.iter().any(|r| r.method == *m))
        .collect();
    let err = |e: &dyn std::fmt::Display| anyhow!("{e}");
    let tmp = temp_path(path);
    {
        let root = BitMapBackend::new(&tmp, (1200, 720)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let low = runs
            .iter()
            .filter_map(|r| r.min_clearance)
            .fold(-0.005_f64, f64::min)
            .max(-0.05);
        let top = (6.0 * d_safe).max(0.06);
        let x_hi = methods.len() as f64 - 0.5;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Closest approach per run (m), by method; {scenes}; d_safe = {d_safe} m"),
                ("sans-serif", 26),
            )
            .margin(20)
            .x_label_area_size(64)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.5f64..x_hi, low * 1.1..top)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc("closest approach [m]")
            .label_style(("sans-serif", 18))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series(LineSeries::new(
                [(-0.5, 0.0), (x_hi, 0.0)],
                BLACK.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label("contact (0 m)")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        let grey = RGBColor(90, 90, 90);
        chart
            .draw_series(DashedLineSeries::new(
                [(-0.5, d_safe), (x_hi, d_safe)],
                8,
                5,
                grey.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(format!("d_safe = {d_safe} m"))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(2)));
        draw_runs(&mut chart, runs, &methods, top)?;
        draw_method_names(&root, &chart, &methods, low * 1.1)?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} into place", path.display()))
}

/// The chart of the figure: closest approach (m) against the method's column.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Every run's point in its method's column, coloured by class (jittered by scene), those above
/// `top` as triangles on it, and each class in the legend with its count.
fn draw_runs(
    chart: &mut Chart<'_, '_>,
    runs: &[CompareRun],
    methods: &[AvoidMethod],
    top: f64,
) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| anyhow!("{e}");
    for (c, (label, color)) in CLASSES.iter().enumerate() {
        let pts: Vec<(f64, f64, bool)> = methods
            .iter()
            .enumerate()
            .flat_map(|(k, m)| {
                runs.iter()
                    .filter(move |r| r.method == *m && class(r) == c)
                    .filter_map(move |r| {
                        let v = r.min_clearance?;
                        let jitter = ((r.scene * 2_654_435_761) % 1000) as f64 / 1000.0 - 0.5;
                        Some((k as f64 + 0.6 * jitter, v.min(top), v > top))
                    })
            })
            .collect();
        let color = *color;
        chart
            .draw_series(
                pts.iter()
                    .filter(|p| !p.2)
                    .map(|&(x, y, _)| Circle::new((x, y), 3, color.filled())),
            )
            .map_err(|e| err(&e))?
            .label(format!(
                "{label} ({})",
                runs.iter().filter(|r| class(r) == c).count()
            ))
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
        chart
            .draw_series(
                pts.iter()
                    .filter(|p| p.2)
                    .map(|&(x, y, _)| TriangleMarker::new((x, y), 5, color.filled())),
            )
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

/// The method names under their columns at the plot's `bottom`, every other one a line lower (the
/// long names of neighbours would overlap on one line).
fn draw_method_names(
    root: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    chart: &Chart<'_, '_>,
    methods: &[AvoidMethod],
    bottom: f64,
) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| anyhow!("{e}");
    let style = TextStyle::from(("sans-serif", 18).into_font()).pos(text_anchor::Pos::new(
        text_anchor::HPos::Center,
        text_anchor::VPos::Top,
    ));
    for (k, m) in methods.iter().enumerate() {
        let (x, y) = chart.backend_coord(&(k as f64, bottom));
        let y = y + 8 + if k % 2 == 1 { 24 } else { 0 };
        root.draw(&Text::new(m.name(), (x, y), style.clone()))
            .map_err(|e| err(&e))?;
    }
    Ok(())
}
