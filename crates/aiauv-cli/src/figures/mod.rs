//! Figures like the paper's Figs. 2–4, as PNG and SVG, with a bundled font (no system fonts).
//!
//! Each panel keeps its legend in a strip beside the plot (never over the data), draws reference
//! lines (zero, the configured clearance, joint and torque limits) and marks the contact of a run
//! that stopped on one. The inputs and torques, whose t ≈ 0 spike would flatten the rest, get a
//! second panel zoomed on what follows the transient.

mod frame;
mod panel;

use crate::output::temp_path;
pub use crate::panels::Marks;
use crate::panels::{Panel, SYMLOG_SCALE, catalogue, clearance_zoom, transient_zoom};
use aiauv_sim::Trajectory;
use anyhow::{Context, Result, anyhow};
use panel::draw_panel;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

pub fn register_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// Line colours: distinguishable on white (no yellow or pale cyan).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(77, 77, 77),
    RGBColor(57, 59, 121),
];

const CONTACT: RGBColor = RGBColor(198, 40, 40);

fn symlog_inv(y: f64) -> f64 {
    y.signum() * SYMLOG_SCALE * (10f64.powf(y.abs()) - 1.0)
}

/// A tick label with as many decimals as the axis span needs, never "-0".
fn tick(v: f64, span: f64) -> String {
    let span = span.abs().max(1e-300);
    if !(1e-3..1e5).contains(&span) {
        let s = format!("{v:.1e}");
        return if v.abs() < span * 1e-9 { "0".into() } else { s };
    }
    let d = (1.0 - span.log10().floor()).clamp(0.0, 6.0) as usize;
    let s = format!("{v:.d$}");
    if s.parse::<f64>().is_ok_and(|x| x == 0.0) {
        "0".into()
    } else {
        s
    }
}

/// A tick label of the symlog axis: the value it stands for, rounded to a power of ten.
fn symlog_tick(y: f64) -> String {
    let v = symlog_inv(y);
    if v.abs() < 0.5 * SYMLOG_SCALE {
        return "0".into();
    }
    let e = v.abs().log10().round() as i32;
    format!("{}1e{e}", if v < 0.0 { "−" } else { "" })
}

/// Splits `text` into lines of at most `width` characters at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("{e:?}")
}

const TITLE_FONT: u32 = 20;
const LEGEND_W: u32 = 190;

fn draw_all<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &[String],
    t: &[f64],
    panels: &[Panel],
    contact: Option<&(f64, String)>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let head = 12 + 30 * title.len() as u32;
    let (top, body) = root.split_vertically(head);
    let (w, _) = top.dim_in_pixel();
    for (k, l) in title.iter().enumerate() {
        let style = ("sans-serif", 24).into_font().color(&BLACK).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ),
        );
        top.draw(&Text::new(
            l.clone(),
            ((w / 2) as i32, 8 + 30 * k as i32),
            style,
        ))
        .map_err(err)?;
    }
    let rows = panels.len().div_ceil(2);
    let areas = body.split_evenly((rows, 2));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, t, p, contact)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

const WIDTH: u32 = 1700;

/// Renders the panels to `stem.png` and `stem.svg` in `dir`, under `title` (wrapped).
pub fn render(
    dir: &Path,
    stem: &str,
    title: &str,
    t: &[f64],
    panels: &[Panel],
    contact: Option<&(f64, String)>,
) -> Result<()> {
    register_font();
    let rows = panels.len().div_ceil(2) as u32;
    let lines: Vec<String> = title
        .lines()
        .flat_map(|l| wrap(l, (WIDTH as f64 / 15.0) as usize))
        .collect();
    let size = (WIDTH, 12 + 30 * lines.len() as u32 + 500 * rows);
    for ext in ["png", "svg"] {
        let path = dir.join(format!("{stem}.{ext}"));
        let tmp = temp_path(&path);
        if ext == "png" {
            draw_all(
                BitMapBackend::new(&tmp, size).into_drawing_area(),
                &lines,
                t,
                panels,
                contact,
            )?;
        } else {
            draw_all(
                SVGBackend::new(&tmp, size).into_drawing_area(),
                &lines,
                t,
                panels,
                contact,
            )?;
        }
        std::fs::rename(&tmp, &path)
            .with_context(|| format!("cannot move {} into place", path.display()))?;
    }
    Ok(())
}

/// The title of a run's figure: the scenario, then what ξ(0) actually was (a description may
/// promise a search that the run did not need).
pub fn title(s: &aiauv_sim::Scenario, summary: &aiauv_sim::Summary) -> String {
    let xi = match &summary.xi_search {
        None => "ξ(0) as given".to_string(),
        Some(x) if x.evaluations == 0 && x.predictions == 0 => {
            "ξ(0) = ξ_0: admissible as given, no search run".to_string()
        }
        Some(x) if x.predictions > 0 => format!(
            "ξ(0) searched on the predicted run: {} predicted runs, ‖ξ(0) − ξ_0‖ = {:.3}",
            x.predictions, x.distance
        ),
        Some(x) => format!(
            "ξ(0) searched at t = 0: {} evaluations, ‖ξ(0) − ξ_0‖ = {:.3}",
            x.evaluations, x.distance
        ),
    };
    format!("{} — {}\n{xi}; {}", s.name, s.description, summary.status)
}

/// The case figure: every panel of [`crate::panels::catalogue`], the inputs and torques
/// followed by a copy zoomed after their initial transient and the clearances by a copy zoomed
/// on the closest approach, lettered (a), (b), … in order.
pub fn case_figure(
    dir: &Path,
    title: &str,
    tr: &Trajectory,
    q_d: &[f64],
    marks: &Marks,
) -> Result<()> {
    let t = tr.series(0);
    let mut panels = Vec::new();
    for p in catalogue(tr, q_d, marks) {
        let zoom = if p.zoom_after_transient {
            transient_zoom(&t, &p)
        } else if p.id == "clearance" {
            clearance_zoom(&t, &p, marks.clearance.as_ref().map(|c| c.0))
        } else {
            None
        };
        panels.push(p);
        panels.extend(zoom);
    }
    for (k, p) in panels.iter_mut().enumerate() {
        p.title = format!("({}) {}", (b'a' + k as u8) as char, p.title);
    }
    render(dir, "case", title, &t, &panels, marks.contact.as_ref())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::panels::symlog;

    #[test]
    fn ticks_have_no_negative_zero() {
        assert_eq!(tick(-0.0, 1.0), "0");
        assert_eq!(tick(-1e-17, 0.5), "0");
        assert_eq!(tick(-0.2, 1.2), "-0.2");
        assert_eq!(tick(0.25, 0.4), "0.25");
        assert_eq!(tick(30.0, 30.0), "30");
        assert_eq!(symlog_tick(symlog(-1e-3)), "−1e-3");
        assert_eq!(symlog_tick(0.0), "0");
    }

    #[test]
    fn wraps_long_titles() {
        let l = wrap(
            "obstacle-pipe — Case 2 with a static pipe across link 7's sweep",
            30,
        );
        assert!(l.len() >= 2 && l.iter().all(|s| s.chars().count() <= 30));
    }
}
