//! The summary of a run (`summary.json`), one function a metric, reading the trajectory by
//! the offsets of its layout.

use crate::ode::{Method, Stats};
use crate::outcome::RunStatus;
use crate::record::{Run, Trajectory, scalar};
use crate::xi::XiSearch;
use crate::{PlantChoice, Prepared, Simulated};

mod clearance;
mod json;
mod sections;
mod types;

use clearance::{clearances, xi_min_clearance};
use sections::{filter_summary, perception_summary, station_summary, tip_summary};

pub use json::{COUNTS, NOTES, UNITS, summary_json};
pub use types::{
    FilterSummary, ObstacleClearance, PerceptionSummary, SolverSummary, StationSummary, Summary,
    TipSummary,
};

/// `√(∫ f² dt / T)` over the samples (trapezoid; the single value for one sample).
fn rms(t: &[f64], f: &[f64]) -> f64 {
    let span = t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0);
    if span > 0.0 {
        let sq: Vec<f64> = f.iter().map(|v| v * v).collect();
        (trapezoid(t, &sq) / span).sqrt()
    } else {
        f.first().map_or(f64::NAN, |v| v.abs())
    }
}

fn max_of(f: &[f64]) -> f64 {
    f.iter()
        .fold(0.0_f64, |a, b| if *b > a || b.is_nan() { *b } else { a })
}

/// First time after which `err` stays below `thr` (`None` if it ends above).
fn settle_time(t: &[f64], err: &[f64], thr: f64) -> Option<f64> {
    if err.last().is_none_or(|e| !(*e < thr)) {
        return None;
    }
    let last_bad = err.iter().rposition(|e| !(*e < thr));
    Some(match last_bad {
        None => t[0],
        Some(i) => t[i + 1],
    })
}

/// `‖run - offset‖` per row (`offset` a run of as many columns, or zero).
fn norms(tr: &Trajectory, run: Run, offset: Option<Run>) -> Vec<f64> {
    (0..tr.len())
        .map(|r| {
            let row = tr.row(r);
            (0..run.len())
                .map(|i| (row[run.col(i)] - offset.map_or(0.0, |o| row[o.col(i)])).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect()
}

/// Smallest value of column `j` and its row (NaN-propagating through the comparison order).
fn argmin(tr: &Trajectory, j: usize) -> (usize, f64) {
    (0..tr.len())
        .map(|r| (r, tr.row(r)[j]))
        .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
}

/// NaN-propagating minimum and maximum of a column.
fn extreme(tr: &Trajectory, j: usize, max: bool) -> f64 {
    let init = if max {
        f64::NEG_INFINITY
    } else {
        f64::INFINITY
    };
    (0..tr.len()).map(|r| tr.row(r)[j]).fold(init, |a, b| {
        let better = if max { b > a } else { b < a };
        if better || b.is_nan() { b } else { a }
    })
}

fn trapezoid(t: &[f64], f: &[f64]) -> f64 {
    (1..t.len())
        .map(|r| 0.5 * (f[r] + f[r - 1]) * (t[r] - t[r - 1]))
        .sum()
}

/// Largest `|q_i|`, its joint, and whether every joint stayed within its physical limit.
fn joint_extremes(tr: &Trajectory, prep: &Prepared) -> (f64, usize, bool) {
    let c = &tr.layout;
    let (mut max_q, mut max_j, mut ok) = (0.0_f64, 0, true);
    for r in 0..tr.len() {
        for i in 0..c.n {
            let v = tr.row(r)[c.q.col(i)];
            if v.abs() > max_q {
                (max_q, max_j) = (v.abs(), i + 1);
            }
            if v.abs() > prep.physical_limit[i] * (1.0 + 1e-9) {
                ok = false;
            }
        }
    }
    (max_q, max_j, ok)
}

/// `∫‖z1‖² = ∫ xᵀQ1x + ‖u‖²`, `∫‖w‖²`, `∫‖x‖²` (trapezoid over the samples; the first two NaN
/// when not recorded).
fn energies(tr: &Trajectory, err: &[f64], vel: &[f64]) -> [f64; 3] {
    let c = &tr.layout;
    let t = tr.series(0);
    let x2: Vec<f64> = (0..tr.len())
        .map(|r| err[r] * err[r] + vel[r] * vel[r])
        .collect();
    let Some(d) = c.derived else {
        return [f64::NAN, f64::NAN, trapezoid(&t, &x2)];
    };
    let sq = |run: Run, r: usize| run.of(tr.row(r)).iter().map(|v| v.powi(2)).sum::<f64>();
    let z1: Vec<f64> = (0..tr.len())
        .map(|r| tr.row(r)[d.clearance_min + scalar::H1_SQ] + sq(d.u, r))
        .collect();
    let w2: Vec<f64> = (0..tr.len()).map(|r| sq(d.w, r)).collect();
    [trapezoid(&t, &z1), trapezoid(&t, &w2), trapezoid(&t, &x2)]
}

/// Per joint: the largest |τ_i|, and the time it spent at its limit (samples at the limit, each
/// counting the interval that ends there).
fn torque_stats(tr: &Trajectory, prep: &Prepared) -> (Option<Vec<f64>>, Option<Vec<f64>>) {
    let c = &tr.layout;
    let Some(j) = c.tau else {
        return (None, None);
    };
    let peak = (0..c.n)
        .map(|i| (0..tr.len()).fold(0.0_f64, |a, r| a.max(tr.row(r)[j.col(i)].abs())))
        .collect();
    let PlantChoice::Aiauv {
        torque_limit: Some(limit),
        ..
    } = &prep.plant
    else {
        return (Some(peak), None);
    };
    let t = tr.series(0);
    let saturated = (0..c.n)
        .map(|i| {
            (1..tr.len())
                .filter(|&r| tr.row(r)[j.col(i)].abs() >= limit[i] * (1.0 - 1e-12))
                .fold(0.0, |a, r| a + (t[r] - t[r - 1]))
        })
        .collect();
    (Some(peak), Some(saturated))
}

fn solver_summary(method: Method, stats: Stats) -> SolverSummary {
    let (method, rtol, atol, step) = match method {
        Method::Dopri5 { rtol, atol } => ("dopri5", Some(rtol), Some(atol), None),
        Method::Rk4 { h } => ("rk4", None, None, Some(h)),
    };
    SolverSummary {
        method: method.into(),
        rtol,
        atol,
        step,
        stats,
    }
}

fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { (a / b).sqrt() } else { f64::NAN }
}

/// `‖q - q_d‖` per row: against the `q_desired` columns when tracking, else the setpoint.
fn error_norms(tr: &Trajectory, prep: &Prepared) -> Vec<f64> {
    let c = &tr.layout;
    match c.q_desired {
        Some(qd) => norms(tr, c.q, Some(qd)),
        None => {
            let q_d = prep.q_d0();
            (0..tr.len())
                .map(|r| {
                    (0..c.n)
                        .map(|i| (tr.row(r)[c.q.col(i)] - q_d[i]).powi(2))
                        .sum::<f64>()
                        .sqrt()
                })
                .collect()
        }
    }
}

/// `[min hji1, max hji2, min hji1_printed, max hji2_printed]` over the samples.
fn hji_extremes(tr: &Trajectory) -> [f64; 4] {
    let Some(d) = tr.layout.derived else {
        return [f64::NAN; 4];
    };
    let at = d.clearance_min;
    [
        extreme(tr, at + scalar::HJI1, false),
        extreme(tr, at + scalar::HJI2, true),
        extreme(tr, at + scalar::HJI1_PRINTED, false),
        extreme(tr, at + scalar::HJI2_PRINTED, true),
    ]
}

/// The largest `|τ_i|` over every joint and sample, on the AIAUV.
fn max_abs_tau(tr: &Trajectory) -> Option<f64> {
    let c = &tr.layout;
    c.tau.map(|j| {
        (0..tr.len())
            .flat_map(|r| j.of(tr.row(r)).iter())
            .fold(0.0_f64, |a, b| a.max(b.abs()))
    })
}

/// Roll, pitch, yaw of the base at the last sample, on the AIAUV.
fn final_rpy(tr: &Trajectory) -> Option<[f64; 3]> {
    let b = tr.layout.base?;
    let last = tr.len().checked_sub(1)?;
    let row = tr.row(last);
    Some([row[b.rpy], row[b.rpy + 1], row[b.rpy + 2]])
}

/// The largest error over the last quarter of the samples' time span.
fn tracking_error_late(t: &[f64], err: &[f64]) -> f64 {
    let late = t.last().map_or(0.0, |te| 0.75 * te);
    t.iter()
        .zip(err)
        .filter(|(ti, _)| **ti >= late)
        .fold(0.0_f64, |a, (_, e)| a.max(*e))
}

/// The plant's name in the summary.
fn plant_name(prep: &Prepared) -> String {
    match prep.plant {
        PlantChoice::DoubleIntegrator => "DoubleIntegrator",
        PlantChoice::Aiauv { .. } => "Aiauv",
    }
    .into()
}

/// `continuous`, or the controller rate of a sampled-data run.
fn loop_mode(prep: &Prepared) -> String {
    prep.sim
        .controller_rate
        .map_or("continuous".into(), |r| format!("sampled-data at {r} Hz"))
}

/// The summary of a simulation.
pub(crate) fn summarize(
    prep: &Prepared,
    out: &Simulated,
    xi0: Vec<f64>,
    search: Option<XiSearch>,
    wall: f64,
) -> Summary {
    let tr = &out.trajectory;
    let failure = out.failure.as_ref();
    let t = tr.series(0);
    let err = error_norms(tr, prep);
    let vel = norms(tr, tr.layout.qdot, None);
    let (max_q, max_j, phys_ok) = joint_extremes(tr, prep);
    let [h1, h2, h1p, h2p] = hji_extremes(tr);
    let [z1_energy, w_energy, x_energy] = energies(tr, &err, &vel);
    let (max_abs_tau_per_joint, torque_saturated_time) = torque_stats(tr, prep);
    // Over the samples written: up to the stop when the run stopped early (a run that reached
    // 1e-10 rad and then ran out of steps has settled).
    let settle = |thr| settle_time(&t, &err, thr);
    let (per_pair, (min_c, min_pair, min_t), obstacles, contact) = clearances(prep, out);
    // The clipping is noted at the samples' evaluations (none in a state layout).
    let aiauv = matches!(prep.plant, PlantChoice::Aiauv { .. }) && tr.layout.derived.is_some();
    Summary {
        scenario: prep.name.clone(),
        status: failure.map_or(RunStatus::Completed, |_| RunStatus::Stopped),
        error: failure.map(|f| f.to_string()),
        t_final: t.last().copied().unwrap_or(0.0),
        final_error_norm: err.last().copied().unwrap_or(f64::NAN),
        final_velocity_norm: vel.last().copied().unwrap_or(f64::NAN),
        settle_time_1e_2: settle(1e-2),
        settle_time_1e_3: settle(1e-3),
        min_clearance: min_c,
        min_clearance_pair: min_pair,
        min_clearance_time: min_t,
        min_clearance_per_pair: per_pair,
        obstacles,
        xi_min_clearance: xi_min_clearance(tr),
        max_abs_q: max_q,
        max_abs_q_joint: max_j,
        physical_limits_respected: phys_ok,
        hji1_min: h1,
        hji2_max: h2,
        hji_held: h1 >= 0.0 && h2 <= 0.0,
        hji1_printed_min: h1p,
        hji2_printed_max: h2p,
        hji_printed_held: h1p >= 0.0 && h2p <= 0.0,
        control_effort: out.quadratures[0],
        disturbance_energy: out.quadratures[1],
        z1_energy,
        w_energy,
        l2_gain_estimate: ratio(z1_energy, w_energy),
        gamma: prep.game.design().gamma(),
        x_energy,
        state_gain_estimate: ratio(x_energy, w_energy),
        max_abs_tau: max_abs_tau(tr),
        max_abs_tau_per_joint,
        torque_saturated_time,
        command_clipped_time: aiauv.then_some(out.clipping.time),
        max_command_excess: aiauv.then_some(out.clipping.max_excess()),
        clearance_at_contact: contact.map(|c| c.1),
        filter: filter_summary(tr),
        station: station_summary(tr, prep),
        tip: tip_summary(tr, prep),
        final_rpy: final_rpy(tr),
        plant: plant_name(prep),
        xi_search_distance: search.as_ref().map_or(0.0, |s| s.distance),
        xi_initial: xi0,
        xi_search: search,
        solver: solver_summary(prep.sim.method, out.stats),
        loop_mode: loop_mode(prep),
        controller_calls: out.controller_calls,
        degraded_calls: out.degraded,
        perception: perception_summary(out),
        tracking_error_late: tracking_error_late(&t, &err),
        samples: tr.len(),
        columns: tr.layout.set(),
        wall_time_s: wall,
    }
}
