//! `[station]` and `[tip]`: station-keeping of the base and the tip task, checked.

use super::problems::Problems;
use crate::spec::{AllocationSpec, PlantModel, Scenario};
use aiauv_control::allocation::AllocationMethod;
use aiauv_control::station::StationConfig;
use aiauv_control::tip::{TipTask, TipTaskConfig, tip_in_world};
use aiauv_model::{Chain, Vehicle};

/// The base pose at t = 0 (the plant starts at the origin, level).
pub const INITIAL_BASE: ([f64; 3], [f64; 4]) = ([0.0; 3], [1.0, 0.0, 0.0, 0.0]);

/// The fraction of each physical joint limit the tip task's joint references stay within.
pub const TIP_LIMIT_FRACTION: f64 = 0.98;

/// A reachable point of the path is found by the inverse kinematics to this distance (m).
pub const REACH_TOLERANCE: f64 = 1e-6;

/// The `[station]` section, or `None` (problems recorded).
pub(super) fn station(
    s: &Scenario,
    vehicle: Option<&Vehicle>,
    p: &mut Problems,
) -> Option<StationConfig> {
    let st = s.station.as_ref()?;
    let m = vehicle.map_or(0, |v| v.thrusters.len());
    if s.plant.model != PlantModel::Aiauv {
        p.push(
            "station",
            "needs plant.model = \"aiauv\" (the double integrator has no base to hold)",
        );
    } else if vehicle.is_some() && m == 0 {
        p.push("station", "needs thrusters, but vehicle.thrusters is empty");
    }
    for (field, v) in [
        ("station.kp_position", st.kp_position),
        ("station.kd_position", st.kd_position),
        ("station.kp_attitude", st.kp_attitude),
        ("station.kd_attitude", st.kd_attitude),
    ] {
        if !(v >= 0.0 && v.is_finite()) {
            p.push(field, format!("= {v} must be a finite gain ≥ 0"));
        }
    }
    let position = st.hold_position.unwrap_or(INITIAL_BASE.0);
    let orientation = st.hold_orientation.unwrap_or(INITIAL_BASE.1);
    if let Some(v) = position.iter().find(|v| !v.is_finite()) {
        p.push(
            "station.hold_position",
            format!("has {v}; finite coordinates (m) are needed"),
        );
    }
    let norm = aiauv_model::quaternion::norm(&orientation);
    if !(norm > 1e-6 && norm.is_finite()) {
        p.push(
            "station.hold_orientation",
            format!(
                "{orientation:?} has norm {norm}; a quaternion [w, x, y, z] of norm > 0 is needed"
            ),
        );
    }
    let orientation = orientation.map(|v| v / norm);
    let mut config = StationConfig::hold(
        position,
        orientation,
        vehicle
            .map(|v| v.thrusters.iter().map(|t| t.max_force).collect())
            .unwrap_or_default(),
    );
    config.kp_position = st.kp_position;
    config.kd_position = st.kd_position;
    config.kp_attitude = st.kp_attitude;
    config.kd_attitude = st.kd_attitude;
    config.feed_forward = st.feed_forward;
    config.allocation = match st.allocation {
        AllocationSpec::Qp => AllocationMethod::Qp,
        AllocationSpec::PseudoInverse => AllocationMethod::PseudoInverse,
    };
    Some(config)
}

/// The `[tip]` section as the controller's task, and `q_d(0)` (the inverse kinematics at the
/// start), or `None` (problems recorded). The path starts at the tip of `q0` at the base pose
/// `base` (the hold pose) and the redundancy is resolved towards `q_rest` (`goal.q_desired`).
pub(super) fn tip(
    s: &Scenario,
    chain: &Chain,
    q0: &[f64],
    q_rest: &[f64],
    physical_limit: &[f64],
    base: ([f64; 3], [f64; 4]),
    p: &mut Problems,
) -> Option<(TipTaskConfig, Vec<f64>)> {
    let t = s.tip.as_ref()?;
    let before = p.0.len();
    if t.waypoints.is_empty() {
        p.push(
            "tip.waypoints",
            "is empty; at least one point (the goal) is needed",
        );
    }
    for (k, w) in t.waypoints.iter().enumerate() {
        if w.iter().any(|v| !v.is_finite()) {
            p.push(
                format!("tip.waypoints[{k}]"),
                format!("{w:?} must have finite coordinates (m)"),
            );
        }
    }
    p.positive("tip.segment_time", t.segment_time);
    p.positive("tip.tolerance", t.tolerance);
    p.positive("tip.damping", t.damping);
    if p.0.len() > before {
        return None;
    }
    let mut path = vec![tip_in_world(chain, q0, &base.0, &base.1)];
    path.extend_from_slice(&t.waypoints);
    let config = TipTaskConfig {
        path,
        segment_time: t.segment_time,
        q_rest: q_rest.to_vec(),
        limits: physical_limit
            .iter()
            .map(|l| TIP_LIMIT_FRACTION * l)
            .collect(),
        damping: t.damping,
    };
    let mut task = match TipTask::new(config.clone(), chain) {
        Ok(task) => task,
        Err(e) => {
            p.push("tip", e.to_string());
            return None;
        }
    };
    if let Err(e) = task.check_reach(chain, (&base.0, &base.1), REACH_TOLERANCE) {
        let k = match e {
            aiauv_control::ControlError::TipOutOfReach { target, .. } => {
                t.waypoints.iter().position(|w| *w == target)
            }
            _ => None,
        };
        let field = k.map_or("tip.waypoints".to_string(), |k| {
            format!("tip.waypoints[{k}]")
        });
        p.push(field, e.to_string());
        return None;
    }
    let n = q0.len();
    let (mut q_d0, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    task.reference(chain, 0.0, (&base.0, &base.1), &mut q_d0, &mut v, &mut a);
    Some((config, q_d0))
}
