//! The contact a stopped run ends at, and what the case figure marks.

use super::{ContactData, rounded3, v3};
use aiauv_control::{MarginEvent, MarginId, MarginLayout};
use aiauv_model::WorldContext;
use aiauv_sim::{PlantChoice, Prepared, SimError, Trajectory, XiMode};
use nalgebra::{Matrix3, Vector3};

/// Base position and rotation at sample `i` (origin and identity on the double integrator).
fn base_pose(tr: &Trajectory, i: usize) -> (Vector3<f64>, Matrix3<f64>) {
    match tr.layout.base {
        Some(b) => b.pose_in(tr.row(i)),
        None => (Vector3::zeros(), Matrix3::identity()),
    }
}

pub(super) fn nearest_sample(t: &[f64], time: f64) -> usize {
    let k = t.partition_point(|x| *x < time);
    if k == 0 {
        return 0;
    }
    if k >= t.len() {
        return t.len() - 1;
    }
    if (t[k] - time).abs() < (time - t[k - 1]).abs() {
        k
    } else {
        k - 1
    }
}

/// The contact of a run: where it stopped on a crossed barrier, else the first sample with a
/// negative clearance, if any.
pub(super) fn contact(
    prep: &Prepared,
    tr: &Trajectory,
    t: &[f64],
    failure: Option<&SimError>,
) -> Option<ContactData> {
    if tr.is_empty() {
        return None;
    }
    let c = &tr.layout;
    let w = prep.weights();
    let layout = MarginLayout::new(w, &prep.world.names());
    let (i, margin, label, tc) = match failure {
        Some(SimError::BarrierCrossed {
            time,
            what,
            margin,
            robot,
        }) => {
            let i = nearest_sample(t, *time);
            let m = if *robot { Some(*margin) } else { None };
            (i, m, format!("{what} at t = {time:.3} s"), *time)
        }
        _ => first_crossing(&layout, prep, tr, t)?,
    };
    let chain = prep.vehicle.chain();
    let mut pose = chain.new_pose();
    chain.pose_into(c.q.of(tr.row(i)), &mut pose);
    let (base_p, base_r) = base_pose(tr, i);
    let at = WorldContext {
        t: tc,
        base_p,
        base_r,
        obstacles: prep.world.shapes(tc),
    };
    let (point, links) = match margin.and_then(|m| layout.locate(w, &pose, &at, m)) {
        Some(l) => (Some(rounded3(v3(&l.point))), l.links),
        None => (None, Vec::new()),
    };
    Some(ContactData {
        t: tc,
        label,
        point,
        links,
    })
}

/// The first sample with a negative clearance (none recorded: the state alone): its index,
/// margin, label and time.
fn first_crossing(
    layout: &MarginLayout,
    prep: &Prepared,
    tr: &Trajectory,
    t: &[f64],
) -> Option<(usize, Option<MarginId>, String, f64)> {
    let c = &tr.layout;
    let d = c.derived?;
    let (i, m) = (0..tr.len()).find_map(|i| {
        let r = tr.row(i);
        if let Some(k) = (0..d.pairs.len()).find(|&k| r[d.pair(k)] < 0.0) {
            return Some((i, MarginId::Pair(k)));
        }
        (0..d.n_obstacles)
            .find(|&o| r[d.obstacle(o)] < 0.0)
            .map(|o| {
                let link = r[d.obstacle_link(o)] as usize - 1;
                (i, MarginId::Obstacle { obstacle: o, link })
            })
    })?;
    let what = layout.say(prep.weights(), m, MarginEvent::Sampled);
    Some((i, Some(m), format!("{what} at t = {:.3} s", t[i]), t[i]))
}

fn torque_limit(prep: &Prepared) -> Option<Vec<f64>> {
    match &prep.plant {
        PlantChoice::Aiauv { torque_limit, .. } => torque_limit.clone(),
        PlantChoice::DoubleIntegrator => None,
    }
}

/// The clearance the run is asked to keep: the safety filter's, else the predicted run's.
fn configured_clearance(prep: &Prepared) -> Option<(f64, &'static str)> {
    if let Some(f) = &prep.filter {
        return Some((f.clearance, "filter clearance"));
    }
    match &prep.xi {
        XiMode::Search {
            predict: Some(p), ..
        } => Some((p.clearance, "predicted-run clearance")),
        _ => None,
    }
}

/// What the case figure marks: the configured clearance, the limits, the contact.
pub fn figure_marks(
    prep: &Prepared,
    tr: &Trajectory,
    failure: Option<&SimError>,
) -> crate::panels::Marks {
    let t = tr.series(0);
    crate::panels::Marks {
        clearance: configured_clearance(prep).map(|(v, what)| (v, what.to_string())),
        physical_limit: prep.physical_limit.clone(),
        torque_limit: torque_limit(prep),
        max_force: prep.vehicle.thrusters.iter().map(|t| t.max_force).collect(),
        contact: contact(prep, tr, &t, failure).map(|c| (c.t, c.label)),
        tip_tolerance: prep.tip.as_ref().map(|_| prep.tip_tolerance),
    }
}
