//! `table.md`: the shares per method with their intervals, the medians, the paired comparison,
//! the causes of the runs that are not safe, and those runs one by one.

use aiauv_sim::PerJoint;
use aiauv_sim::outcome::{RunStatus, UnsafeCause};
use aiauv_study::compare::{AvoidMethod, CompareRun, CompareSpec, MARGIN_TOLERANCE, MethodRow};
use std::fmt::Write as _;

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |x| format!("{x:.digits$}"))
}

/// A clearance (m): `contact` where it is not positive (the clearance at a contact is 0 to the
/// precision the contact is located with, and would print as `-0.0000`).
fn clearance(v: Option<f64>) -> String {
    match v {
        Some(c) if c <= 0.0 => "contact".into(),
        v => opt(v, 4),
    }
}

/// `0` or `[0.1, 0.2, …]`.
fn per_joint(v: &PerJoint) -> String {
    match v {
        PerJoint::Scalar(x) => format!("{x}"),
        PerJoint::Vector(v) => format!(
            "[{}]",
            v.iter().map(f64::to_string).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// Why a run is not safe or did not converge, in words.
fn why(r: &CompareRun) -> String {
    let mut parts = Vec::new();
    if let Some(f) = &r.failure {
        parts.push(match (f, r.min_clearance) {
            (UnsafeCause::MarginLost, Some(c)) => {
                format!("margin lost (closest approach {c:.4} m)")
            }
            (UnsafeCause::Saturated, _) => format!(
                "saturated (a command clipped for {:.2} s)",
                r.clipped_time.unwrap_or(0.0)
            ),
            _ => f.to_string(),
        });
    }
    if !r.converged {
        parts.push(match (r.status, r.final_error) {
            (RunStatus::Completed, Some(e)) => format!("not converged (‖q̃(t_end)‖ = {e:.3} rad)"),
            _ => "not converged (the run did not reach t_end)".into(),
        });
    }
    let mut s = parts.join("; ");
    if let Some(reason) = &r.reason {
        let _ = write!(s, ": {reason}");
    }
    s
}

pub(super) fn markdown(spec: &CompareSpec, rows: &[MethodRow], runs: &[CompareRun]) -> String {
    let mut s = header(spec);
    world(spec, &mut s);
    shares(rows, &mut s);
    figures(rows, &mut s);
    paired(runs, &mut s);
    causes(rows, runs, &mut s);
    not_clean(runs, &mut s);
    s
}

/// The table's heading: the scenes, the filter's settings, what *safe* means, and the head of the
/// shares' table.
fn header(spec: &CompareSpec) -> String {
    let f = &spec.filter;
    let d = f.clearance;
    let predicted = if spec.predicted == 0 {
        "the predicted search was not run (`--predicted 0`)".to_string()
    } else if spec.predicted >= spec.scenes {
        "the predicted search on every scene".to_string()
    } else {
        format!(
            "the predicted search on the first {} scenes only",
            spec.predicted
        )
    };
    format!(
        "# Avoidance methods on {} random scenes of the `{}` family (seed {})\n\n\
         Case 2 on the AIAUV (M̂ = 0.5 M, D̂ = 0.5 D), capsule links, joint torques limited to 150 N·m, 20 s; \
         {predicted}.\n\n\
         Filter: α₁ = {} 1/s, α₂ = {} 1/s, clearance d_safe = {d} m, w̄ = {} rad/s²; the robust methods' rows \
         hold for every true inertia μ ∈ [{}, {}] and drag δ ∈ [{}, {}] times the estimates{}.\n\n\
         *Safe*: the run reached the end (nothing stopped it), with no contact, no joint past its barrier, \
         its closest approach at least d_safe − {:.0} mm = {:.4} m (*margin kept*), and no command clipped by the \
         plant (*saturated*: a torque or thrust asked beyond its limit; a command on its bound is not). \
         Shares with their Wilson 95 % intervals in brackets.\n\n\
         | method | scenes | safe | collision-free | margin kept | joints within barriers | never saturated | converged | collision-free, unsaturated, converged |\n\
         |---|---|---|---|---|---|---|---|---|\n",
        spec.scenes,
        spec.family,
        spec.seed,
        f.alpha[0],
        f.alpha[1],
        per_joint(&f.w_bar),
        f.uncertainty.inertia[0],
        f.uncertainty.inertia[1],
        f.uncertainty.drag[0],
        f.uncertainty.drag[1],
        f.braking.map_or(String::new(), |b| format!(
            ", with braking rows at {b} of each row's capacity"
        )) + &f.observer.map_or(String::new(), |o| format!(
            "; robust-observer-thrusters beside them has a disturbance observer of gain K = {} 1/s \
             and rate bound ρ = {}",
            o.gain, o.rate_bound
        )),
        1e3 * MARGIN_TOLERANCE,
        d - MARGIN_TOLERANCE,
    )
}

/// The world's line, before the shares' table, when the scenes are not in still water.
fn world(spec: &CompareSpec, s: &mut String) {
    if spec.world != aiauv_sim::WorldPreset::Still {
        let told = if spec.world == aiauv_sim::WorldPreset::OceanTold {
            "the obstacles' true position and velocity handed to the controller"
        } else {
            "the obstacles seen through the sonar and the tracker (radii inflated by the estimate's bound)"
        };
        let line = format!(
            "World: `{}` (docs/world.md): a 0.2 m/s current with gusts, noisy and late sensors, 10 ms of \
             computation delay, actuator lags, the controller at {} Hz, {told}; the world's seeds drawn \
             per scene.\n\n",
            spec.world,
            aiauv_sim::OCEAN_CONTROLLER_RATE,
        );
        s.insert_str(s.rfind("| method | scenes |").unwrap_or(s.len()), &line);
    }
}

/// One row of shares per method.
fn shares(rows: &[MethodRow], s: &mut String) {
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.method.name(),
            r.scenes,
            r.safe.percent(),
            r.collision_free.percent(),
            r.kept_margin.percent(),
            r.joints_within.percent(),
            r.unsaturated.percent(),
            r.converged.percent(),
            r.all_three.percent(),
        );
    }
}

/// The medians and extremes per method.
fn figures(rows: &[MethodRow], s: &mut String) {
    s.push_str(
        "\n| method | median / worst clearance (m) | base drift median / max (m) | attitude drift median / max (rad) | median settle (s) | median ∫‖u‖² | median peak τ (N·m) | median time (s) |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} / {} | {} / {} | {} / {} | {} | {} | {} | {:.3} |",
            r.method.name(),
            clearance(r.median_clearance),
            clearance(r.worst_clearance),
            opt(r.median_base_drift, 3),
            opt(r.max_base_drift, 3),
            opt(r.median_attitude_drift, 3),
            opt(r.max_attitude_drift, 3),
            opt(r.median_settle, 2),
            opt(r.median_effort, 1),
            opt(r.median_peak_torque, 1),
            r.median_wall_time_s,
        );
    }
}

/// The paired comparison, scene by scene, of the pairs of methods run.
fn paired(runs: &[CompareRun], s: &mut String) {
    s.push_str(
        "\n## Paired, scene by scene\n\n\
         Scenes safe with one method and not the other (the same scenes; McNemar's exact test on \
         the discordant scenes):\n\n\
         | A | B | scenes | safe with A only | safe with B only | safe with both | p |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for (a, b) in aiauv_study::compare::PAIRS {
        let p = aiauv_study::compare::paired(runs, a, b);
        if p.scenes > 0 {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {:.2e} |",
                a.name(),
                b.name(),
                p.scenes,
                p.only_a,
                p.only_b,
                p.both,
                p.p_value()
            );
        }
    }
}

/// How many runs of each method are not safe for each cause.
fn causes(rows: &[MethodRow], runs: &[CompareRun], s: &mut String) {
    let causes: Vec<UnsafeCause> = UnsafeCause::ALL
        .iter()
        .copied()
        .filter(|c| runs.iter().any(|r| r.failure == Some(*c)))
        .collect();
    s.push_str("\n## Why runs are not safe\n\n");
    if causes.is_empty() {
        s.push_str("Every run is safe.\n");
    } else {
        let _ = writeln!(
            s,
            "| method | {} |\n|---|{}",
            causes
                .iter()
                .map(|c| c.as_str())
                .collect::<Vec<_>>()
                .join(" | "),
            "---|".repeat(causes.len())
        );
        for r in rows {
            let _ = write!(s, "| {} |", r.method.name());
            for c in &causes {
                let k = runs
                    .iter()
                    .filter(|x| x.method == r.method && x.failure == Some(*c))
                    .count();
                let _ = write!(s, " {k} |");
            }
            s.push('\n');
        }
    }
}

/// The filters' runs that are not safe or did not converge, each with why.
fn not_clean(runs: &[CompareRun], s: &mut String) {
    let mut clean = Vec::new();
    for m in AvoidMethod::ALL.into_iter().filter(|m| m.is_filtered()) {
        let bad: Vec<&CompareRun> = runs
            .iter()
            .filter(|r| r.method == m && !(r.safe && r.converged))
            .collect();
        if bad.is_empty() {
            if runs.iter().any(|r| r.method == m) {
                clean.push(format!("`{}`", m.name()));
            }
            continue;
        }
        let _ = write!(
            s,
            "\n## Runs of `{}` that are not safe or did not converge\n\n",
            m.name()
        );
        for r in bad {
            let _ = writeln!(s, "- scene {}: {}", r.scene, why(r));
        }
    }
    if !clean.is_empty() {
        let _ = writeln!(
            s,
            "\nEvery run of {} is safe and converged.",
            clean.join(", ")
        );
    }
}
