//! Figures like the paper's Figs. 2–4, as PNG and SVG, with a bundled font (no system fonts).

use crate::output::temp_path;
use aiauv_sim::Trajectory;
use anyhow::{Context, Result, anyhow};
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

/// One panel: a set of named series against time.
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// Y-axis label.
    pub ylabel: String,
    /// `(legend label, values)`.
    pub series: Vec<(String, Vec<f64>)>,
    /// Plot `sign(v) log10(1 + |v| / 1e-6)` instead of `v` (values spanning many decades of both
    /// signs, where small excursions below zero matter).
    pub symlog: bool,
}

fn symlog(v: f64) -> f64 {
    v.signum() * (1.0 + v.abs() / SYMLOG_SCALE).log10()
}

/// Linear scale of the symmetric log axis.
const SYMLOG_SCALE: f64 = 1e-6;

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, t: &[f64], p: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let tr = |v: f64| if p.symlog { symlog(v) } else { v };
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, s) in &p.series {
        for v in s.iter().map(|v| tr(*v)).filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-9);
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(1.0).max(1e-9),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 22))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
        .map_err(|e| anyhow!("{e:?}"))?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(p.ylabel.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(|e| anyhow!("{e:?}"))?;
    for (k, (label, s)) in p.series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(
                t.iter()
                    .zip(s)
                    .filter(|(_, v)| v.is_finite())
                    .map(|(a, b)| (*a, tr(*b))),
                color.stroke_width(2),
            ))
            .map_err(|e| anyhow!("{e:?}"))?
            .label(label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| anyhow!("{e:?}"))?;
    Ok(())
}

fn draw_all<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    t: &[f64],
    panels: &[Panel],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow!("{e:?}"))?;
    let root = root
        .titled(title, ("sans-serif", 26))
        .map_err(|e| anyhow!("{e:?}"))?;
    let rows = panels.len().div_ceil(2);
    let areas = root.split_evenly((rows, 2));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, t, p)?;
    }
    root.present().map_err(|e| anyhow!("{e:?}"))?;
    Ok(())
}

/// Renders the panels to `stem.png` and `stem.svg` in `dir`.
pub fn render(dir: &Path, stem: &str, title: &str, t: &[f64], panels: &[Panel]) -> Result<()> {
    register_font();
    let rows = panels.len().div_ceil(2) as u32;
    let size = (1600, 520 * rows);
    for ext in ["png", "svg"] {
        let path = dir.join(format!("{stem}.{ext}"));
        let tmp = temp_path(&path);
        if ext == "png" {
            draw_all(
                BitMapBackend::new(&tmp, size).into_drawing_area(),
                title,
                t,
                panels,
            )?;
        } else {
            draw_all(
                SVGBackend::new(&tmp, size).into_drawing_area(),
                title,
                t,
                panels,
            )?;
        }
        std::fs::rename(&tmp, &path)
            .with_context(|| format!("cannot move {} into place", path.display()))?;
    }
    Ok(())
}

/// The case figure: joint errors (against `q_d(t)` when tracking), virtual inputs, clearances and
/// the inequalities (10).
pub fn case_figure(dir: &Path, title: &str, tr: &Trajectory, q_d: &[f64]) -> Result<()> {
    let c = &tr.layout;
    let t = tr.series(0);
    let n = c.n;
    let col = |s: &str| tr.column(s).unwrap_or_default();
    let errors = (0..n)
        .map(|i| {
            let q = tr.series(c.q + i);
            let e = match c.q_desired {
                Some(j) => q.iter().zip(tr.series(j + i)).map(|(a, b)| a - b).collect(),
                None => q.iter().map(|v| v - q_d[i]).collect(),
            };
            (format!("Δq{}", i + 1), e)
        })
        .collect();
    let inputs = (0..n)
        .map(|i| (format!("u{}", i + 1), tr.series(c.u + i)))
        .collect();
    let names = tr.columns();
    let mut clear: Vec<(String, Vec<f64>)> = (0..c.n_pairs)
        .map(|k| {
            let name = names[c.pairs + k]
                .trim_start_matches("clearance_")
                .replace('_', "–");
            (name, tr.series(c.pairs + k))
        })
        .collect();
    // Obstacles: the closest link at each sample (`obstacle_<name>`, not its `_link` column).
    for o in 0..c.n_obstacles {
        let j = c.obstacles + 2 * o;
        clear.push((names[j].replacen("obstacle_", "obstacle ", 1), tr.series(j)));
    }
    let has_obstacles = c.n_obstacles > 0;
    let hji = vec![
        ("HJI1 (≥ 0)".to_string(), col("hji1")),
        ("HJI2 (≤ 0)".to_string(), col("hji2")),
        ("HJI1 printed".to_string(), col("hji1_printed")),
        ("HJI2 printed".to_string(), col("hji2_printed")),
    ];
    let mut panels = vec![
        Panel {
            title: if c.q_desired.is_some() {
                "(a) Tracking errors".into()
            } else {
                "(a) Joint errors".into()
            },
            ylabel: if c.q_desired.is_some() {
                "q − q_d(t) [rad]".into()
            } else {
                "q − q_d [rad]".into()
            },
            series: errors,
            symlog: false,
        },
        Panel {
            title: "(b) Virtual inputs u*".into(),
            ylabel: "u [rad/s²]".into(),
            series: inputs,
            symlog: false,
        },
    ];
    if let Some(j) = c.tau {
        let taus = (0..n)
            .map(|i| (format!("τ{}", i + 1), tr.series(j + i)))
            .collect();
        panels.push(Panel {
            title: "(c) Joint torques".into(),
            ylabel: "τ [N·m]".into(),
            series: taus,
            symlog: false,
        });
        let att = ["roll", "pitch", "yaw"]
            .iter()
            .map(|a| (a.to_string(), col(a)))
            .collect();
        panels.push(Panel {
            title: "(d) Base attitude".into(),
            ylabel: "angle [rad]".into(),
            series: att,
            symlog: false,
        });
    }
    let k = panels.len();
    let letter = |i: usize| (b'a' + (k + i) as u8) as char;
    panels.push(Panel {
        title: if !has_obstacles {
            format!("({}) Link clearances", letter(0))
        } else {
            format!("({}) Link and obstacle clearances", letter(0))
        },
        ylabel: "clearance [m]".into(),
        series: clear,
        symlog: false,
    });
    panels.push(Panel {
        title: format!("({}) Inequalities (10)", letter(1)),
        ylabel: "sign·log10(1 + |HJI|/1e-6)".into(),
        series: hji,
        symlog: true,
    });
    render(dir, "case", title, &t, &panels)
}
