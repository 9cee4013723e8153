//! One run of one method on one scene, scored: what a user can call safe, and what it cost.

use super::{AvoidMethod, CompareRun};
use aiauv_sim::Scenario;
use aiauv_sim::outcome::{RunStatus, UnsafeCause};
use aiauv_sim::record::Trajectory;
use aiauv_sim::{RunError, RunOutput, SimError, run};
use std::time::Instant;

/// How far below the clearance `d_safe` the closest approach may go and still count as keeping
/// the margin (m): integration and sampling error, not a loss of the margin.
pub const MARGIN_TOLERANCE: f64 = 1e-3;

/// A number that is finite, or none.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// A run that did not start: `status` (`search-failed`, `invalid`) and why.
fn not_run(
    scene: u64,
    method: AvoidMethod,
    status: RunStatus,
    reason: String,
    start: Instant,
) -> CompareRun {
    CompareRun {
        scene,
        method,
        status,
        stop: None,
        safe: false,
        failure: Some(if status == RunStatus::SearchFailed {
            UnsafeCause::SearchFailed
        } else {
            UnsafeCause::Invalid
        }),
        collision_free: false,
        kept_margin: false,
        joints_within: false,
        converged: false,
        saturated: false,
        min_clearance: None,
        clearance_at_contact: None,
        final_error: None,
        settle_time: None,
        effort: None,
        peak_torque: None,
        clipped_time: None,
        base_drift: None,
        base_attitude_drift: None,
        reason: Some(one_line(&reason)),
        wall_time_s: start.elapsed().as_secs_f64(),
    }
}

/// The text on one line (a record of the journal is one line).
fn one_line(s: &str) -> String {
    s.replace(['\n', '\r'], " ")
}

/// Whether the run stopped because a robot barrier of this kind was crossed: a pair or an
/// obstacle (a contact), or a joint past its barrier (not a collision).
fn crossed(out: &RunOutput, joint: bool) -> bool {
    match &out.failure {
        Some(SimError::BarrierCrossed {
            robot: true,
            margin,
            ..
        }) => margin.is_joint_limit() == joint,
        _ => false,
    }
}

/// Why a run is not safe, in a word (see [`CompareRun::failure`]), most serious first.
fn failure_cause(out: &RunOutput, r: &CompareRun) -> Option<UnsafeCause> {
    let relaxed = out
        .summary
        .filter
        .as_ref()
        .is_some_and(|f| f.max_slack.iter().any(|v| *v > 0.0));
    if !r.collision_free {
        Some(if relaxed {
            UnsafeCause::ContactAfterRelaxing
        } else {
            UnsafeCause::Contact
        })
    } else if crossed(out, true) {
        Some(UnsafeCause::JointLimit)
    } else if out.failure.is_some() {
        Some(UnsafeCause::ControllerStopped)
    } else if !r.kept_margin {
        Some(UnsafeCause::MarginLost)
    } else if r.saturated {
        Some(UnsafeCause::Saturated)
    } else {
        None
    }
}

/// The largest drift of the base from where it started over a run: of its position (m) and of
/// its attitude (rad, the angle of the rotation from the initial attitude). `None` without a
/// base (the double integrator) or samples.
pub fn run_base_drift(tr: &Trajectory) -> Option<(f64, f64)> {
    let b = tr.layout.base?;
    if tr.is_empty() {
        return None;
    }
    let r0 = tr.row(0);
    let (p0, q0) = (b.position_in(r0), b.quaternion_in(r0));
    let n0 = aiauv_model::quaternion::norm(q0);
    let (mut dp, mut da) = (0.0_f64, 0.0_f64);
    for i in 0..tr.len() {
        let r = tr.row(i);
        let pk = b.position_in(r);
        let d: f64 = (0..3).map(|k| (pk[k] - p0[k]).powi(2)).sum();
        dp = dp.max(d.sqrt());
        let qk = b.quaternion_in(r);
        let n = aiauv_model::quaternion::norm(qk);
        let dot: f64 = (0..4).map(|k| qk[k] * q0[k]).sum::<f64>() / (n * n0);
        da = da.max(2.0 * dot.abs().min(1.0).acos());
    }
    Some((dp, da))
}

/// Runs `s` (method `method` on scene `scene`) and scores it against the clearance `d_safe`
/// (m). `None` when the run was interrupted (Ctrl-C): an interrupted run is no result.
pub(super) fn record(
    scene: u64,
    method: AvoidMethod,
    s: &Scenario,
    d_safe: f64,
) -> Option<CompareRun> {
    let start = Instant::now();
    let result = run(s);
    if aiauv_sim::cut_short(&result) {
        return None;
    }
    let out = match result {
        Ok(o) => o,
        Err(RunError::Search(e)) => {
            return Some(not_run(
                scene,
                method,
                RunStatus::SearchFailed,
                e.to_string(),
                start,
            ));
        }
        Err(e) => {
            return Some(not_run(
                scene,
                method,
                RunStatus::Invalid,
                e.to_string(),
                start,
            ));
        }
    };
    let sm = &out.summary;
    let obst = sm
        .obstacles
        .values()
        .map(|o| o.min_clearance)
        .fold(f64::INFINITY, f64::min);
    let min_clearance = sm.min_clearance.min(obst);
    let drift = run_base_drift(&out.trajectory);
    let mut r = CompareRun {
        scene,
        method,
        status: if out.failure.is_some() {
            RunStatus::Stopped
        } else {
            RunStatus::Completed
        },
        stop: out.failure.as_ref().map(SimError::kind),
        safe: false,
        failure: None,
        collision_free: !crossed(&out, false) && min_clearance > 0.0,
        kept_margin: min_clearance >= d_safe - MARGIN_TOLERANCE,
        joints_within: !crossed(&out, true),
        converged: out.failure.is_none() && sm.final_error_norm < 1e-2,
        saturated: sm.command_clipped_time.is_some_and(|t| t > 0.0)
            || sm
                .max_command_excess
                .is_some_and(|e| e.iter().any(|v| *v > 0.0)),
        min_clearance: finite(min_clearance),
        clearance_at_contact: sm.clearance_at_contact,
        final_error: finite(sm.final_error_norm),
        settle_time: sm.settle_time_1e_2,
        effort: finite(sm.control_effort),
        peak_torque: sm.max_abs_tau.and_then(finite),
        clipped_time: sm.command_clipped_time,
        base_drift: drift.map(|d| d.0),
        base_attitude_drift: drift.map(|d| d.1),
        reason: out.failure.as_ref().map(|f| one_line(&f.to_string())),
        wall_time_s: 0.0,
    };
    let failure = failure_cause(&out, &r);
    r.safe = failure.is_none();
    r.failure = failure;
    r.wall_time_s = start.elapsed().as_secs_f64();
    Some(r)
}

/// A run that stands for the columns (the CSV header).
pub(super) fn placeholder() -> CompareRun {
    not_run(
        0,
        AvoidMethod::Baseline,
        RunStatus::Invalid,
        String::new(),
        Instant::now(),
    )
}
