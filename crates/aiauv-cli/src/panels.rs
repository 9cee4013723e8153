//! The one catalogue of a run's panels: what each panel of `figures/case.png` and of the HTML
//! report shows (curves, reference lines, notes), built once from the trajectory's layout.
//! [`crate::figures`] renders it to PNG and SVG (adding the zoomed copies), and
//! [`crate::report`] decimates it into the page's data.

use aiauv_sim::Trajectory;

/// One curve of a panel.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// One value per sample.
    pub values: Vec<f64>,
    /// Dashed (drawn over a solid curve it may coincide with).
    pub dashed: bool,
    /// Colour index into the palette.
    pub colour: usize,
}

/// A horizontal reference line.
#[derive(Debug, Clone)]
pub struct RefLine {
    /// Value on the panel's axis (before any transform).
    pub value: f64,
    /// Label drawn on the line.
    pub label: String,
}

/// One panel: a set of curves against time.
#[derive(Debug, Clone)]
pub struct Panel {
    /// What the panel is (`errors`, `clearance`, …): the report's element id and sort key.
    pub id: &'static str,
    /// Panel title (wrapped when long).
    pub title: String,
    /// Y-axis label, with its unit.
    pub ylabel: String,
    /// The curves.
    pub series: Vec<Curve>,
    /// Symmetric log axis `sign(v) log10(1 + |v| / SYMLOG_SCALE)` (values spanning many decades
    /// of both signs, where small excursions across zero matter); ticks are labelled with the
    /// values.
    pub symlog: bool,
    /// Reference lines.
    pub refs: Vec<RefLine>,
    /// Time window (the whole run when `None`).
    pub window: Option<(f64, f64)>,
    /// A line under the title (what is dashed, what coincides).
    pub note: Option<String>,
    /// A fixed y range (a zoomed band: curves are cut at its edges).
    pub ylim: Option<(f64, f64)>,
    /// A point to mark, with its label (the closest approach).
    pub marker: Option<(f64, f64, String)>,
    /// Whether a static figure adds a copy zoomed on what follows an initial spike (inputs and
    /// torques, whose t ≈ 0 spike would flatten the rest).
    pub zoom_after_transient: bool,
}

impl Panel {
    /// A panel of `series` with no reference line, note or zoom.
    pub fn new(
        id: &'static str,
        title: impl Into<String>,
        ylabel: impl Into<String>,
        series: Vec<Curve>,
    ) -> Self {
        Self {
            id,
            title: title.into(),
            ylabel: ylabel.into(),
            series,
            symlog: false,
            refs: Vec::new(),
            window: None,
            note: None,
            ylim: None,
            marker: None,
            zoom_after_transient: false,
        }
    }
}

/// What the panels mark beside the curves.
#[derive(Debug, Clone, Default)]
pub struct Marks {
    /// The clearance the run must keep (m), and what asks for it.
    pub clearance: Option<(f64, String)>,
    /// Physical joint limits (rad).
    pub physical_limit: Vec<f64>,
    /// Joint torque limits (N·m).
    pub torque_limit: Option<Vec<f64>>,
    /// Each thruster's largest force (N).
    pub max_force: Vec<f64>,
    /// When and what the run hit.
    pub contact: Option<(f64, String)>,
    /// The tip task's tolerance (m), with a tip task.
    pub tip_tolerance: Option<f64>,
}

/// Linear scale of the symmetric log axis.
pub const SYMLOG_SCALE: f64 = 1e-6;

/// The symmetric log transform of the HJI panel.
pub fn symlog(v: f64) -> f64 {
    v.signum() * (1.0 + v.abs() / SYMLOG_SCALE).log10()
}

fn curve(label: String, values: Vec<f64>, colour: usize) -> Curve {
    Curve {
        label,
        values,
        dashed: false,
        colour,
    }
}

fn dashed(c: Curve) -> Curve {
    Curve { dashed: true, ..c }
}

/// The value every limit has, if they are all the same.
fn same_value(limits: &[f64]) -> Option<f64> {
    let first = *limits.first()?;
    limits
        .iter()
        .all(|l| (l - first).abs() < 1e-12)
        .then_some(first)
}

fn plus_minus(v: f64, what: &str) -> Vec<RefLine> {
    vec![
        RefLine {
            value: v,
            label: format!("+{what}"),
        },
        RefLine {
            value: -v,
            label: format!("−{what}"),
        },
    ]
}

fn zero() -> RefLine {
    RefLine {
        value: 0.0,
        label: String::new(),
    }
}

/// Largest distance between `a` and `b` on the symmetric log axis (decades; NaN-free samples).
fn relative_gap_symlog(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (symlog(*x) - symlog(*y)).abs())
        .fold(0.0, f64::max)
}

/// Every panel of a run, in the order of the case figure: joint errors (against `q_d(t)` when
/// tracking, else against `q_d`), joint angles with their limits, inputs, torques, base
/// attitude, clearances with the configured clearance, the inequalities (10), the thrusters,
/// the safety filter's change and active rows, station-keeping's drift and the tip's error —
/// each where the run has it (a run recording the state alone, `columns = "state"`, has no
/// inputs, clearances or inequalities).
pub fn catalogue(tr: &Trajectory, q_d: &[f64], marks: &Marks) -> Vec<Panel> {
    let mut panels = vec![errors(tr, q_d), angles(tr, marks)];
    panels.extend(inputs(tr, marks));
    panels.extend(attitude(tr));
    panels.extend(clearances(tr, marks));
    panels.extend(inequalities(tr));
    panels.extend(thrusters(tr, marks));
    panels.extend(filter(tr));
    panels.extend(intervention(tr, marks));
    panels
}

fn errors(tr: &Trajectory, q_d: &[f64]) -> Panel {
    let c = &tr.layout;
    let series = (0..c.n)
        .map(|i| {
            let q = tr.series(c.q + i);
            let e = match c.q_desired {
                Some(j) => q.iter().zip(tr.series(j + i)).map(|(a, b)| a - b).collect(),
                None => q.iter().map(|v| v - q_d[i]).collect(),
            };
            curve(format!("Δq{}", i + 1), e, i)
        })
        .collect();
    let (title, ylabel) = if c.q_desired.is_some() {
        ("Tracking errors", "q − q_d(t) [rad]")
    } else {
        ("Joint errors", "q − q_d [rad]")
    };
    let mut p = Panel::new("errors", title, ylabel, series);
    p.refs.push(zero());
    p
}

fn angles(tr: &Trajectory, marks: &Marks) -> Panel {
    let c = &tr.layout;
    let series = (0..c.n)
        .map(|i| curve(format!("q{}", i + 1), tr.series(c.q + i), i))
        .collect();
    let mut p = Panel::new("angles", "Joint angles", "q [rad]", series);
    match same_value(&marks.physical_limit) {
        Some(l) => p.refs.extend(plus_minus(l, "physical limit")),
        None if !marks.physical_limit.is_empty() => {
            p.note = Some(format!("physical limits ±{:?} rad", marks.physical_limit))
        }
        None => {}
    }
    p
}

/// The virtual inputs (and the filter's applied input, dashed) and the joint torques.
fn inputs(tr: &Trajectory, marks: &Marks) -> Vec<Panel> {
    let (c, n) = (&tr.layout, tr.layout.n);
    let Some(d) = c.derived else {
        return Vec::new();
    };
    let mut series: Vec<Curve> = (0..n)
        .map(|i| curve(format!("u*{}", i + 1), tr.series(d.u + i), i))
        .collect();
    if let Some(j) = c.filter {
        series.extend(
            (0..n).map(|i| dashed(curve(format!("applied {}", i + 1), tr.series(j + i), i))),
        );
    }
    let mut u = Panel::new("u", "Virtual inputs u*", "u [rad/s²]", series);
    u.refs.push(zero());
    u.zoom_after_transient = true;
    if c.filter.is_some() {
        u.note = Some("dashed: the input after the safety filter".into());
    }
    let mut out = vec![u];
    if let Some(j) = c.tau {
        let series = (0..n)
            .map(|i| curve(format!("τ{}", i + 1), tr.series(j + i), i))
            .collect();
        let mut p = Panel::new("tau", "Joint torques", "τ [N·m]", series);
        p.refs.push(zero());
        if let Some(l) = marks.torque_limit.as_deref() {
            match same_value(l) {
                Some(v) => p.refs.extend(plus_minus(v, "torque limit")),
                None => p.note = Some(format!("torque limits {l:?} N·m")),
            }
        }
        p.zoom_after_transient = true;
        out.push(p);
    }
    out
}

fn attitude(tr: &Trajectory) -> Option<Panel> {
    tr.layout.base?;
    let series = ["roll", "pitch", "yaw"]
        .iter()
        .enumerate()
        .map(|(k, a)| curve(a.to_string(), tr.column(a).unwrap_or_default(), k))
        .collect();
    Some(Panel::new(
        "attitude",
        "Base attitude",
        "angle [rad]",
        series,
    ))
}

fn clearances(tr: &Trajectory, marks: &Marks) -> Option<Panel> {
    let c = tr.layout.derived?;
    let names = tr.columns();
    let mut series: Vec<Curve> = (0..c.n_pairs)
        .map(|k| {
            let name = names[c.pair(k)]
                .trim_start_matches("clearance_")
                .replace('_', "–");
            curve(format!("links {name}"), tr.series(c.pair(k)), k)
        })
        .collect();
    // Obstacles: the closest link at each sample (`obstacle_<name>`, not its `_link` column).
    for o in 0..c.n_obstacles {
        let j = c.obstacle(o);
        let label = names[j].replacen("obstacle_", "obstacle ", 1);
        series.push(dashed(curve(label, tr.series(j), c.n_pairs + o)));
    }
    let title = if c.n_obstacles == 0 {
        "Link clearances"
    } else {
        "Link and obstacle clearances"
    };
    let mut p = Panel::new("clearance", title, "clearance [m]", series);
    p.refs.push(RefLine {
        value: 0.0,
        label: "contact".into(),
    });
    if let Some((v, what)) = &marks.clearance {
        p.refs.push(RefLine {
            value: *v,
            label: what.clone(),
        });
    }
    if c.n_obstacles > 0 {
        p.note = Some("dashed: obstacle to its nearest link".into());
    }
    Some(p)
}

fn inequalities(tr: &Trajectory) -> Option<Panel> {
    tr.layout.derived?;
    let col = |s: &str| tr.column(s).unwrap_or_default();
    let (h1, h2, h1p, h2p) = (
        col("hji1"),
        col("hji2"),
        col("hji1_printed"),
        col("hji2_printed"),
    );
    // How far apart the printed and derived forms are on this axis (decades): on paper-case1
    // at most 0.18, so the dashed curves run over the solid ones and the note says so.
    let gap = relative_gap_symlog(&h1, &h1p).max(relative_gap_symlog(&h2, &h2p));
    let series = vec![
        curve("HJI1 (≥ 0)".into(), h1, 1),
        curve("HJI2 (≤ 0)".into(), h2, 0),
        dashed(curve("HJI1 printed".into(), h1p, 4)),
        dashed(curve("HJI2 printed".into(), h2p, 7)),
    ];
    let mut p = Panel::new(
        "hji",
        "Inequalities (10)",
        "HJI (symmetric log axis)",
        series,
    );
    p.symlog = true;
    p.refs.push(zero());
    p.note = Some(if gap < 0.3 {
        format!(
            "dashed: the printed form, within {gap:.2} decades of the derived one (it runs over \
             it); axis logarithmic beyond ±1e-6, linear within"
        )
    } else {
        "dashed: the printed form; axis logarithmic beyond ±1e-6, linear within".into()
    });
    Some(p)
}

fn thrusters(tr: &Trajectory, marks: &Marks) -> Option<Panel> {
    let c = &tr.layout;
    let j = c.thrust?;
    let series = (0..c.n_thrust)
        .map(|k| curve(format!("thruster {}", k + 1), tr.series(j + k), k))
        .collect();
    let title = if c.station.is_some() {
        "Thruster forces (station-keeping's allocation)"
    } else {
        "Thruster forces (the filter's)"
    };
    let mut p = Panel::new("thrust", title, "force [N]", series);
    p.refs.push(zero());
    if let Some(l) = same_value(&marks.max_force) {
        p.refs.extend(plus_minus(l, "max_force"));
    }
    Some(p)
}

/// The safety filter's change of the input and its active rows.
fn filter(tr: &Trajectory) -> Vec<Panel> {
    let (c, n) = (&tr.layout, tr.layout.n);
    let Some(j) = c.filter else {
        return Vec::new();
    };
    vec![
        Panel::new(
            "filter",
            "Safety filter: change of the input",
            "‖u applied − u*‖ [rad/s²]",
            vec![curve("‖u applied − u*‖".into(), tr.series(j + n), 0)],
        ),
        Panel::new(
            "filter_rows",
            "Safety filter: active constraints",
            "rows",
            vec![curve("active rows".into(), tr.series(j + n + 1), 0)],
        ),
    ]
}

/// Station-keeping's base drift and the tip task's error, when the run has them.
fn intervention(tr: &Trajectory, marks: &Marks) -> Vec<Panel> {
    let c = &tr.layout;
    let mut out = Vec::new();
    if let Some(j) = c.station {
        let mut p = Panel::new(
            "base_drift",
            "Base drift from the hold pose",
            "‖p − p_h‖ [m]",
            vec![curve("position".into(), tr.series(j), 0)],
        );
        p.refs.push(zero());
        out.push(p);
        let deg: Vec<f64> = tr.series(j + 1).iter().map(|v| v.to_degrees()).collect();
        let mut p = Panel::new(
            "base_attitude_error",
            "Base attitude error from the hold pose",
            "angle of Q_h⁻¹Q [°]",
            vec![curve("attitude".into(), deg, 1)],
        );
        p.refs.push(zero());
        out.push(p);
    }
    if let Some(j) = c.tip {
        let mut p = Panel::new(
            "tip_error",
            "Tip error",
            "distance [m]",
            vec![
                curve("to the target".into(), tr.series(j + 3), 0),
                dashed(curve("to the goal".into(), tr.series(j + 4), 3)),
            ],
        );
        p.refs.push(zero());
        if let Some(tol) = marks.tip_tolerance {
            p.refs.push(RefLine {
                value: tol,
                label: format!("tolerance {tol} m"),
            });
        }
        p.note = Some("dashed: distance to the goal (the last waypoint)".into());
        out.push(p);
    }
    out
}

/// The clearance panel zoomed on the band where the closest approach and the configured clearance
/// lie ([`crate::layout::clearance_band`]), the closest approach marked; `None` when the full
/// panel shows them already.
pub fn clearance_zoom(t: &[f64], full: &Panel, clearance: Option<f64>) -> Option<Panel> {
    let values: Vec<&[f64]> = full.series.iter().map(|c| c.values.as_slice()).collect();
    let (lo, hi) = crate::layout::clearance_band(&values, clearance)?;
    let (mut at, mut closest, mut which) = (0.0, f64::INFINITY, "");
    for c in &full.series {
        for (k, v) in c.values.iter().enumerate() {
            if *v < closest {
                (at, closest, which) = (t[k], *v, c.label.as_str());
            }
        }
    }
    let mut p = full.clone();
    p.id = "clearance_zoom";
    p.title = format!("{} near contact (zoomed: {lo:.3} to {hi:.3} m)", full.title);
    p.ylim = Some((lo, hi));
    p.note = Some(format!(
        "closest approach {closest:.4} m ({which}, t = {at:.2} s); curves leave the band at its top"
    ));
    p.marker = Some((at, closest, format!("{closest:.4} m")));
    Some(p)
}

/// The start of the calm after an initial spike of `series`: with `late` the largest value after
/// the first tenth of the run, the first time after which every value stays within 1.5 `late`,
/// when the overall peak exceeds 4 `late` (a spike that flattens the rest) and the calm covers at
/// least half of the run; `None` when there is no such spike.
pub fn after_transient(t: &[f64], series: &[Curve]) -> Option<f64> {
    if t.len() < 4 {
        return None;
    }
    let env: Vec<f64> = (0..t.len())
        .map(|k| {
            series
                .iter()
                .map(|c| c.values.get(k).copied().unwrap_or(0.0).abs())
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max)
        })
        .collect();
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let peak = env.iter().copied().fold(0.0, f64::max);
    let tenth = t.partition_point(|x| *x < t0 + 0.1 * (t1 - t0));
    let late = env[tenth..].iter().copied().fold(0.0, f64::max);
    if !(peak > 4.0 * late) {
        return None;
    }
    let k = env
        .iter()
        .rposition(|v| *v > 1.5 * late)
        .map_or(0, |k| k + 1);
    let k = k.min(t.len() - 1);
    (t1 - t[k] >= 0.5 * (t1 - t0)).then_some(t[k])
}

/// `p` zoomed on what follows its initial spike, if it has one ([`after_transient`]).
pub fn transient_zoom(t: &[f64], p: &Panel) -> Option<Panel> {
    let tz = after_transient(t, &p.series)?;
    let mut z = p.clone();
    z.title = format!("{} after the initial transient (t ≥ {tz:.2} s)", p.title);
    z.window = Some((tz, t.last().copied().unwrap_or(tz)));
    z.zoom_after_transient = false;
    Some(z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_transient() {
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.01).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|t| -16.0 * (-20.0 * t).exp() + 0.3 * (t * 2.0).sin())
            .collect();
        let c = vec![curve(String::new(), v, 0)];
        let tz = after_transient(&t, &c).expect("a spike");
        assert!(tz > 0.0 && tz < 0.5, "{tz}");
        let calm = vec![curve(String::new(), t.iter().map(|t| t.sin()).collect(), 0)];
        assert!(after_transient(&t, &calm).is_none());
    }

    #[test]
    fn every_panel_of_a_filtered_run_is_there_once() {
        let mut s = aiauv_sim::Scenario::builtin("obstacle-pipe-filter").expect("a built-in");
        s.simulation.t_end = 0.2;
        let out = aiauv_sim::run(&s).expect("runs");
        let p = catalogue(&out.trajectory, &s.goal.q_desired, &Marks::default());
        let ids: Vec<&str> = p.iter().map(|p| p.id).collect();
        for want in [
            "errors",
            "angles",
            "u",
            "tau",
            "attitude",
            "clearance",
            "hji",
            "filter",
            "filter_rows",
        ] {
            assert_eq!(ids.iter().filter(|i| **i == want).count(), 1, "{ids:?}");
        }
        let n_samples = out.trajectory.len();
        assert!(
            p.iter()
                .all(|p| p.series.iter().all(|c| c.values.len() == n_samples)),
            "every curve has one value per sample"
        );
    }
}
