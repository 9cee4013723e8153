//! `aiauv compare`: every avoidance method on the same random scenes — table and figure.

use crate::figures::register_font;
use crate::outdir::{Origin, OutputDir};
use crate::output::{temp_path, write_atomic};
use aiauv_sim::FilterSpec;
use aiauv_sim::compare::{
    AvoidMethod, CompareRun, MethodRow, aggregate, compare, compare_template,
};
use anyhow::{Context, Result, anyhow};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// Runs the comparison and writes `DIR/table.md`, `table.json`, `runs.csv`, `clearances.png`.
pub fn run(
    filter: &FilterSpec,
    scenes: u64,
    seed: u64,
    predicted: u64,
    target: &Path,
    force: bool,
) -> Result<()> {
    let subject = format!("seed {seed}");
    let dir = OutputDir::prepare(target, Origin::new("compare", &subject), force)?;
    let out = dir.path();
    let runs = compare(&compare_template(), filter, scenes, seed, predicted)?;
    let rows = aggregate(&runs);
    let mut md = markdown(&rows, &runs, scenes, seed, predicted);
    md.insert_str(
        md.find("\n\n").map_or(0, |i| i + 2),
        &format!(
            "Filter: α = {:?} 1/s, clearance {} m, w̄ = {:?} rad/s²; the robust methods' rows \
             hold for every true inertia μ ∈ {:?} and drag δ ∈ {:?} times the estimates.\n\n",
            filter.alpha,
            filter.clearance,
            filter.w_bar,
            filter.uncertainty.inertia,
            filter.uncertainty.drag
        ),
    );
    write_atomic(&out.join("table.md"), md.as_bytes())?;
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "scenes": scenes, "seed": seed, "predicted_scenes": predicted, "filter": filter,
        "methods": rows, "runs": runs,
    }))?;
    write_atomic(&out.join("table.json"), json.as_bytes())?;
    write_atomic(&out.join("runs.csv"), csv(&runs).as_bytes())?;
    figure(&runs, filter.clearance, &out.join("clearances.png"))?;
    dir.commit()?;
    crate::emit(&md)?;
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{x:.2}"))
}

fn markdown(rows: &[MethodRow], runs: &[CompareRun], scenes: u64, seed: u64, pred: u64) -> String {
    let mut s = format!(
        "# Avoidance methods on {scenes} random scenes (seed {seed})\n\n\
         Case 2 on the AIAUV (M̂ = 0.5 M, D̂ = 0.5 D), capsule links, joint torques limited to 150 N·m, 20 s; \
         the predicted search on the first {pred} scenes only. *Safe*: the run reached the end (nothing \
         stopped it), with no contact, no joint past its barrier and no torque saturated.\n\n\
         | method | scenes | safe | collision-free | joints within barriers | within torque | collision-free and within torque | converged | all three | median / worst clearance (m) | median settle (s) | median ∫‖u‖² | median peak τ (N·m) | median time (s) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.4} / {:.4} | {} | {:.1} | {:.1} | {:.3} |",
            r.method.name(),
            r.scenes,
            100.0 * r.safe,
            100.0 * r.collision_free,
            100.0 * r.joints_within,
            100.0 * r.within_torque,
            100.0 * r.collision_free_within_torque,
            100.0 * r.converged,
            100.0 * r.all_three,
            r.median_clearance,
            r.worst_clearance,
            opt(r.median_settle),
            r.median_effort,
            r.median_peak_torque,
            r.median_wall_time_s,
        );
    }
    s.push_str("\n## Why runs are not safe\n\n| method | ");
    let causes = [
        "contact",
        "contact after relaxing",
        "joint limit",
        "controller stopped",
        "saturated",
        "search failed",
        "invalid",
    ];
    s.push_str(&causes.join(" | "));
    s.push_str(" |\n|---|");
    s.push_str(&"---|".repeat(causes.len()));
    s.push('\n');
    for r in rows {
        let _ = write!(s, "| {} |", r.method.name());
        for c in causes {
            let k = runs
                .iter()
                .filter(|x| x.method == r.method && x.failure.as_deref() == Some(c))
                .count();
            let _ = write!(s, " {k} |");
        }
        s.push('\n');
    }
    for m in [
        AvoidMethod::Filter,
        AvoidMethod::FilterBaseline,
        AvoidMethod::FilterThrusters,
        AvoidMethod::Robust,
        AvoidMethod::RobustThrusters,
    ] {
        let _ = write!(
            s,
            "\n## Runs of `{}` that are not safe or did not converge\n\n",
            m.name()
        );
        for r in runs
            .iter()
            .filter(|r| r.method == m && !(r.safe && r.converged))
        {
            let _ = writeln!(
                s,
                "- scene {}: {}{} {}",
                r.scene,
                r.failure
                    .as_deref()
                    .map_or(String::new(), |f| format!("{f}; ")),
                if r.converged { "" } else { "not converged;" },
                r.reason.as_deref().unwrap_or("")
            );
        }
    }
    s
}

fn csv(runs: &[CompareRun]) -> String {
    let mut s = String::from(
        "scene,method,status,stop,safe,failure,collision_free,joints_within,converged,within_torque,min_clearance,settle_time,effort,peak_torque,wall_time_s\n",
    );
    for r in runs {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.scene,
            r.method.name(),
            r.status,
            r.stop.as_deref().unwrap_or(""),
            r.safe,
            r.failure.as_deref().unwrap_or(""),
            r.collision_free,
            r.joints_within,
            r.converged,
            r.within_torque,
            r.min_clearance,
            r.settle_time.map_or(String::new(), |v| v.to_string()),
            r.effort,
            r.peak_torque,
            r.wall_time_s
        );
    }
    s
}

/// The smallest clearance of every run, one column of points per method (red: without the
/// filter), with lines at 0 and at the filter's clearance.
fn figure(runs: &[CompareRun], clearance: f64, path: &Path) -> Result<()> {
    register_font();
    let right = AvoidMethod::ALL.len() as f64 - 0.5;
    let tmp = temp_path(path);
    {
        let root = BitMapBackend::new(&tmp, (1200, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let hi = runs
            .iter()
            .map(|r| r.min_clearance)
            .filter(|v| v.is_finite())
            .fold(0.05_f64, f64::max);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Smallest clearance per run (m), by method",
                ("sans-serif", 26),
            )
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5f64..right, -0.01f64..hi * 1.05)
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .configure_mesh()
            .x_labels(AvoidMethod::ALL.len())
            .x_label_formatter(&|x| {
                let k = x.round() as usize;
                AvoidMethod::ALL
                    .get(k)
                    .map_or(String::new(), |m| m.name().to_string())
            })
            .y_desc("clearance [m]")
            .label_style(("sans-serif", 18))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .draw_series(LineSeries::new(
                [(-0.5, 0.0), (right, 0.0)],
                BLACK.stroke_width(2),
            ))
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .draw_series(LineSeries::new(
                [(-0.5, clearance), (right, clearance)],
                RGBColor(120, 120, 120),
            ))
            .map_err(|e| anyhow!("{e}"))?;
        for (k, m) in AvoidMethod::ALL.iter().enumerate() {
            let pts = runs
                .iter()
                .filter(|r| r.method == *m && r.min_clearance.is_finite())
                .map(|r| {
                    let jitter = ((r.scene * 2654435761) % 1000) as f64 / 1000.0 - 0.5;
                    (k as f64 + 0.6 * jitter, r.min_clearance.max(-0.01))
                });
            let color = if r_contact_color(*m) {
                RGBColor(200, 40, 40)
            } else {
                RGBColor(30, 90, 200)
            };
            chart
                .draw_series(pts.map(|p| Circle::new(p, 3, color.filled())))
                .map_err(|e| anyhow!("{e}"))?;
        }
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} into place", path.display()))
}

fn r_contact_color(m: AvoidMethod) -> bool {
    matches!(m, AvoidMethod::Baseline | AvoidMethod::Paper)
}
