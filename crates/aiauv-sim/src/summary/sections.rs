//! The summary's optional sections, each from its columns: the filter's activity, station keeping,
//! the tip task and the sonar's perception.

use super::{
    FilterSummary, PerceptionSummary, StationSummary, TipSummary, max_of, rms, settle_time,
    trapezoid,
};
use crate::record::{FilterColumns, Trajectory};
use crate::{Prepared, Simulated};

/// The filter's activity from its columns.
pub(super) fn filter_summary(tr: &Trajectory) -> Option<FilterSummary> {
    let fc = tr.layout.filter?;
    let t = tr.series(0);
    let active_time_s = (1..tr.len())
        .filter(|&r| tr.row(r)[fc.active_rows] > 0.0)
        .fold(0.0, |a, r| a + (t[r] - t[r - 1]));
    let (r, max_change) = (0..tr.len())
        .map(|r| (r, tr.row(r)[fc.change]))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let max_slack: [f64; FilterColumns::SLACKS] =
        std::array::from_fn(|c| (0..tr.len()).fold(0.0_f64, |a, r| a.max(tr.row(r)[fc.slack + c])));
    let max_abs_thrust = tr.layout.thrust.map(|k| {
        (0..tr.len()).fold(0.0_f64, |a, r| {
            k.of(tr.row(r)).iter().fold(a, |a, v| a.max(v.abs()))
        })
    });
    Some(FilterSummary {
        active_time_s,
        max_change,
        max_change_time: t.get(r).copied().unwrap_or(0.0),
        max_slack,
        max_abs_thrust,
    })
}

/// The base's drift and the thrust, from the station columns.
pub(super) fn station_summary(tr: &Trajectory, prep: &Prepared) -> Option<StationSummary> {
    let sc = tr.layout.station?;
    let st = prep.station.as_ref()?;
    let t = tr.series(0);
    let (pos, att) = (tr.series(sc.drift), tr.series(sc.attitude));
    let (mut peak, mut within, mut sums) = (0.0_f64, true, Vec::with_capacity(tr.len()));
    if let Some(k) = tr.layout.thrust {
        for r in 0..tr.len() {
            let f = k.of(tr.row(r));
            for (i, v) in f.iter().enumerate() {
                peak = peak.max(v.abs());
                within &= v.abs() <= st.max_force[i] * (1.0 + 1e-12);
            }
            sums.push(f.iter().map(|v| v.abs()).sum::<f64>());
        }
    }
    let attitude_max = max_of(&att);
    Some(StationSummary {
        allocation: match st.allocation {
            aiauv_control::allocation::AllocationMethod::Qp => "qp",
            aiauv_control::allocation::AllocationMethod::PseudoInverse => "pseudo-inverse",
        }
        .into(),
        position_max: max_of(&pos),
        position_rms: rms(&t, &pos),
        attitude_max,
        attitude_rms: rms(&t, &att),
        attitude_max_deg: attitude_max.to_degrees(),
        max_abs_thrust: peak,
        thrust_within_limits: within,
        thrust_impulse: trapezoid(&t, &sums),
    })
}

/// The tip task's error, from the tip columns.
pub(super) fn tip_summary(tr: &Trajectory, prep: &Prepared) -> Option<TipSummary> {
    let tc = tr.layout.tip?;
    let task = prep.tip.as_ref()?;
    let t = tr.series(0);
    let (err, goal_err) = (tr.series(tc.error), tr.series(tc.goal_error));
    let tolerance = prep.tip_tolerance;
    Some(TipSummary {
        goal: task.path.last().copied().unwrap_or([f64::NAN; 3]),
        final_error: goal_err.last().copied().unwrap_or(f64::NAN),
        rms_error: rms(&t, &err),
        max_error: max_of(&err),
        tolerance,
        time_to_tolerance: settle_time(&t, &goal_err, tolerance),
    })
}

/// The perception's counts of a run that had one.
pub(super) fn perception_summary(out: &Simulated) -> Option<PerceptionSummary> {
    out.perception.map(|p| PerceptionSummary {
        detections: p.detections,
        capped: p.capped,
        last_capped_time: p.last_capped_time,
        largest_inflation_wanted: p.largest_wanted,
        largest_inflation_used: p.largest_used,
    })
}
