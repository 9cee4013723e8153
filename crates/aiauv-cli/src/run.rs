//! `aiauv run`: one scenario, its outputs (trajectory.csv, summary.json, the report and the
//! figures) and its summary on standard output.

use crate::{figures, outdir, output, progress, report, scenario_file::load};
use aiauv_sim::Scenario;
use anyhow::{Context, Result};
use std::path::Path;
use std::process::ExitCode;

pub(crate) fn run(
    scenario: &str,
    target: &Path,
    no_figures: bool,
    baseline: bool,
    force: bool,
    (world, columns): (aiauv_sim::WorldPreset, Option<aiauv_sim::ColumnSet>),
) -> Result<ExitCode> {
    let mut so = std::io::stdout().lock();
    let mut s = world.apply(&load(scenario)?);
    if let Some(c) = columns {
        s.simulation.columns = c;
    }
    let s = if baseline { s.baseline() } else { s };
    let dir = outdir::OutputDir::prepare(target, outdir::Origin::new("run", &s.name), force)?;
    // Prepared once: the run, its outputs and the report all use this.
    let mut prep = aiauv_sim::prepare(&s).map_err(aiauv_sim::RunError::from)?;
    let e = prep.estimate;
    if e.output_mb > 50.0 {
        eprintln!(
            "note: {:.0} samples of {} columns: trajectory.csv will take about {:.0} MB",
            e.samples, e.columns, e.output_mb
        );
    }
    let result = match aiauv_sim::run_prepared(&mut prep) {
        Ok(r) => r,
        Err(e) => return failed_search(&s, &prep, &e, dir, no_figures),
    };
    write_outputs(&s, &prep, &result, dir.path(), no_figures)?;
    dir.commit()?;
    let out = target;
    print_summary(&mut so, &result.summary, out)?;
    if let Some(f) = &result.failure {
        eprintln!("error: the run stopped early: {f}");
        if matches!(f, aiauv_sim::SimError::Interrupted { .. }) {
            eprintln!(
                "       the samples up to that moment are in {}",
                out.join("trajectory.csv").display()
            );
            return Ok(ExitCode::from(progress::INTERRUPTED));
        }
        eprintln!(
            "       the samples up to that moment are in {}",
            out.join("trajectory.csv").display()
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// The summary of a run as `aiauv run` prints it.
fn print_summary(
    so: &mut impl std::io::Write,
    sm: &aiauv_sim::Summary,
    out: &Path,
) -> std::io::Result<()> {
    writeln!(so, "scenario        {}", sm.scenario)?;
    writeln!(so, "status          {}", sm.status)?;
    // A run stopped before its first step has only its start: nothing to hold or settle.
    let no_step = sm.solver.stats.accepted == 0;
    if no_step {
        writeln!(
            so,
            "final |q~|      {:.3e} rad at t = {} s (the start: no step was taken)",
            sm.final_error_norm, sm.t_final
        )?;
    } else {
        writeln!(
            so,
            "final |q~|      {:.3e} rad at t = {} s",
            sm.final_error_norm, sm.t_final
        )?;
    }
    writeln!(
        so,
        "settle 1e-2     {}",
        sm.settle_time_1e_2
            .map_or("never".into(), |t| format!("{t:.2} s"))
    )?;
    let state = sm.columns == aiauv_sim::ColumnSet::State;
    if sm.min_clearance.is_nan() {
        writeln!(so, "min clearance   not recorded (columns = state)")?;
    } else {
        writeln!(
            so,
            "min clearance   {:.4} m (links {}, t = {:.2} s{})",
            sm.min_clearance,
            sm.min_clearance_pair,
            sm.min_clearance_time,
            at_contact(sm, sm.min_clearance)
        )?;
    }
    if state {
        writeln!(so, "HJI held        not recorded (columns = state)")?;
    } else if no_step {
        writeln!(so, "HJI held        not assessed (no step was taken)")?;
    } else {
        writeln!(
            so,
            "HJI held        derived: {}, printed: {}",
            sm.hji_held, sm.hji_printed_held
        )?;
    }
    print_surroundings(so, sm)?;
    writeln!(so, "xi(0) distance  {:.4}", sm.xi_search_distance)?;
    if let Some(se) = sm.xi_search.as_ref().filter(|se| !se.predicted.is_empty()) {
        let tightest = se
            .predicted
            .iter()
            .min_by(|a, b| (a.margin - a.required).total_cmp(&(b.margin - b.required)))
            .expect("not empty");
        writeln!(
            so,
            "xi(0) search    {} predicted runs; tightest: {} = {:.4} (required {})",
            se.predictions, tightest.name, tightest.margin, tightest.required
        )?;
    }
    writeln!(
        so,
        "steps           {} accepted, {} rejected",
        sm.solver.stats.accepted, sm.solver.stats.rejected
    )?;
    writeln!(so, "wall time       {:.1} ms", 1e3 * sm.wall_time_s)?;
    writeln!(so, "outputs         {}", out.display())?;
    Ok(())
}

/// The obstacles', the base's and the tip's lines of the printed summary.
fn print_surroundings(
    so: &mut impl std::io::Write,
    sm: &aiauv_sim::Summary,
) -> std::io::Result<()> {
    for (name, o) in &sm.obstacles {
        if o.min_clearance.is_nan() {
            writeln!(so, "obstacle {name:<7}not recorded (columns = state)")?;
            continue;
        }
        writeln!(
            so,
            "obstacle {name:<7}min clearance {:.4} m (link {}, t = {:.2} s{})",
            o.min_clearance,
            o.link,
            o.time,
            at_contact(sm, o.min_clearance)
        )?;
    }
    if let Some(st) = &sm.station {
        writeln!(
            so,
            "base drift      max {:.4} m, {:.3}° (RMS {:.4} m, {:.3}°); thrust max {:.1} N",
            st.position_max,
            st.attitude_max_deg,
            st.position_rms,
            st.attitude_rms.to_degrees(),
            st.max_abs_thrust
        )?;
    }
    if let Some(tip) = &sm.tip {
        let within = tip
            .time_to_tolerance
            .map_or("never".to_string(), |t| format!("from {t:.2} s"));
        writeln!(
            so,
            "tip error       final {:.2e} m, RMS {:.4} m; within {} m {within}",
            tip.final_error, tip.rms_error, tip.tolerance
        )?;
    }
    Ok(())
}

/// " at the contact" when the clearance `c` is the one at which the run stopped on a contact.
fn at_contact(sm: &aiauv_sim::Summary, c: f64) -> &'static str {
    if sm.clearance_at_contact == Some(c) {
        " at the contact"
    } else {
        ""
    }
}

/// A ξ(0) search that found no admissible point: the run from its best attempt is written,
/// marked as such (`status: search-failed`), unless the search was interrupted.
fn failed_search(
    s: &Scenario,
    prep: &aiauv_sim::Prepared,
    e: &aiauv_sim::SearchError,
    dir: outdir::OutputDir,
    no_figures: bool,
) -> Result<ExitCode> {
    eprintln!("error: {e}");
    if e.interrupted() {
        let text = serde_json::to_string_pretty(&serde_json::json!({
            "scenario": s.name, "status": aiauv_sim::outcome::RunStatus::Interrupted, "error": e.to_string(),
        }))?;
        output::write_atomic(&dir.path().join("summary.json"), text.as_bytes())?;
        let target = dir.target().to_path_buf();
        dir.commit()?;
        eprintln!(
            "       what the search found is in {}",
            target.join("summary.json").display()
        );
        return Ok(ExitCode::from(progress::INTERRUPTED));
    }
    let attempt = aiauv_sim::run_best_attempt_prepared(prep, e);
    write_outputs(s, prep, &attempt, dir.path(), no_figures)?;
    let target = dir.target().to_path_buf();
    dir.commit()?;
    eprintln!(
        "       the run from its best attempt (not a result: summary.json says status \"search-failed\") is in {}",
        target.display()
    );
    Ok(ExitCode::from(3))
}

/// Writes the outputs of one run of `s` (prepared as `prep`) into `out`.
pub(crate) fn write_outputs(
    s: &Scenario,
    prep: &aiauv_sim::Prepared,
    result: &aiauv_sim::RunOutput,
    out: &Path,
    no_figures: bool,
) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let scene = result
        .trajectory
        .with_scene(&prep.vehicle.chain(), &prep.world);
    output::write_trajectory_csv(&out.join("trajectory.csv"), &scene)?;
    let summary = aiauv_sim::summary_json(&result.summary);
    let json = serde_json::to_string_pretty(&summary)?;
    output::write_atomic(&out.join("summary.json"), json.as_bytes())?;
    report::write(
        out,
        &report::ReportData::new(s, prep, &scene, &summary, result.failure.as_ref()),
    )?;
    if !no_figures && result.trajectory.len() > 1 {
        let dir = out.join("figures");
        std::fs::create_dir_all(&dir)?;
        figures::case_figure(
            &dir,
            &figures::title(s, &result.summary),
            &scene,
            &s.goal.q_desired,
            &report::figure_marks(prep, &scene, result.failure.as_ref()),
        )?;
    }
    Ok(())
}
