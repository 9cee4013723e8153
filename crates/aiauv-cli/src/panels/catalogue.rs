//! The catalogue: every panel a run's trajectory has, built from its column layout (a panel a
//! group of columns: errors, angles, inputs, attitude, clearances, the inequalities (10), thrusters,
//! the filter's activity, the intervention).

use super::{
    Curve, Marks, Panel, RefLine, curve, dashed, plus_minus, relative_gap_symlog, same_value, zero,
};
use aiauv_sim::Trajectory;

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
            let q = tr.series(c.q.col(i));
            let e = match c.q_desired {
                Some(j) => q
                    .iter()
                    .zip(tr.series(j.col(i)))
                    .map(|(a, b)| a - b)
                    .collect(),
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
        .map(|i| curve(format!("q{}", i + 1), tr.series(c.q.col(i)), i))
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
        .map(|i| curve(format!("u*{}", i + 1), tr.series(d.u.col(i)), i))
        .collect();
    if let Some(fc) = c.filter {
        series.extend((0..n).map(|i| {
            let applied = tr.series(fc.u_applied.col(i));
            dashed(curve(format!("applied {}", i + 1), applied, i))
        }));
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
            .map(|i| curve(format!("τ{}", i + 1), tr.series(j.col(i)), i))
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
    let mut series: Vec<Curve> = (0..c.pairs.len())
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
        series.push(dashed(curve(label, tr.series(j), c.pairs.len() + o)));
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
    let series = (0..j.len())
        .map(|k| curve(format!("thruster {}", k + 1), tr.series(j.col(k)), k))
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
    let Some(fc) = tr.layout.filter else {
        return Vec::new();
    };
    vec![
        Panel::new(
            "filter",
            "Safety filter: change of the input",
            "‖u applied − u*‖ [rad/s²]",
            vec![curve("‖u applied − u*‖".into(), tr.series(fc.change), 0)],
        ),
        Panel::new(
            "filter_rows",
            "Safety filter: active constraints",
            "rows",
            vec![curve("active rows".into(), tr.series(fc.active_rows), 0)],
        ),
    ]
}

/// Station-keeping's base drift and the tip task's error, when the run has them.
fn intervention(tr: &Trajectory, marks: &Marks) -> Vec<Panel> {
    let c = &tr.layout;
    let mut out = Vec::new();
    if let Some(sc) = c.station {
        let mut p = Panel::new(
            "base_drift",
            "Base drift from the hold pose",
            "‖p − p_h‖ [m]",
            vec![curve("position".into(), tr.series(sc.drift), 0)],
        );
        p.refs.push(zero());
        out.push(p);
        let deg: Vec<f64> = tr
            .series(sc.attitude)
            .iter()
            .map(|v| v.to_degrees())
            .collect();
        let mut p = Panel::new(
            "base_attitude_error",
            "Base attitude error from the hold pose",
            "angle of Q_h⁻¹Q [°]",
            vec![curve("attitude".into(), deg, 1)],
        );
        p.refs.push(zero());
        out.push(p);
    }
    if let Some(tc) = c.tip {
        let mut p = Panel::new(
            "tip_error",
            "Tip error",
            "distance [m]",
            vec![
                curve("to the target".into(), tr.series(tc.error), 0),
                dashed(curve("to the goal".into(), tr.series(tc.goal_error), 3)),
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
