//! The avoidance sections of a scenario beside the game's barriers: the potential field
//! (`[potential]`), the MPC (`[mpc]`) and the safety filter (`[filter]`: its thrusters, its limits'
//! α, the model's uncertainty, and the budgets its rows may use).

use super::problems::{Bound, Problems};
use crate::spec::Scenario;

/// The `[potential]` section: the field's settings, each checked.
pub(super) fn potential(s: &Scenario, p: &mut Problems) -> Option<aiauv_control::PotentialConfig> {
    let f = s.potential.as_ref()?;
    let c = aiauv_control::PotentialConfig {
        gain: f.gain,
        range: f.range,
        clearance: f.clearance,
    };
    if let Err(aiauv_control::ControlError::BadSetting {
        field,
        value,
        valid,
    }) = c.validate()
    {
        p.push(field, format!("= {value} is invalid: {valid}"));
        return None;
    }
    Some(c)
}

/// The `[mpc]` section: the MPC's settings, each checked, with the physical joint limits and the
/// plant's torque limits.
pub(super) fn mpc(
    s: &Scenario,
    phys: &[f64],
    plant: &super::PlantChoice,
    p: &mut Problems,
) -> Option<aiauv_control::MpcConfig> {
    let m = s.mpc.as_ref()?;
    let torque_limit = match plant {
        super::PlantChoice::Aiauv { torque_limit, .. } => torque_limit.clone(),
        super::PlantChoice::DoubleIntegrator => None,
    };
    let c = aiauv_control::MpcConfig {
        horizon: m.horizon,
        dt: m.dt,
        discount: m.discount,
        slack_weight: m.slack_weight,
        range: m.range,
        limit_range: m.limit_range,
        clearance: m.clearance,
        joint_limit: phys.to_vec(),
        torque_limit,
    };
    match c.validate(phys.len()) {
        Ok(()) => Some(c),
        Err(aiauv_control::ControlError::BadSetting {
            field,
            value,
            valid,
        }) => {
            p.push(field, format!("= {value} is invalid: {valid}"));
            None
        }
        Err(e) => {
            p.push("mpc", e.to_string());
            None
        }
    }
}

/// The `[filter]` section: the safety filter's settings, with the physical joint limits and the
/// plant's torque limits.
pub(super) fn filter(
    s: &Scenario,
    phys: &[f64],
    plant: &super::PlantChoice,
    p: &mut Problems,
) -> Option<aiauv_control::FilterConfig> {
    let f = s.filter.as_ref()?;
    let n = phys.len();
    for (k, a) in f.alpha.iter().enumerate() {
        p.positive(&format!("filter.alpha[{k}]"), *a);
    }
    if !(f.clearance >= 0.0 && f.clearance.is_finite()) {
        p.push(
            "filter.clearance",
            format!("= {} m must be a finite number ≥ 0", f.clearance),
        );
    }
    let w_bar = p.per_joint_in("filter.w_bar", &f.w_bar, n, Bound::NonNegative, "rad/s²");
    for (k, w) in f.slack_weights.iter().enumerate() {
        p.positive(&format!("filter.slack_weights[{k}]"), *w);
    }
    let torque_limit = match plant {
        super::PlantChoice::Aiauv { torque_limit, .. } => torque_limit.clone(),
        super::PlantChoice::DoubleIntegrator => None,
    };
    let thrusters = filter_thrusters(s, f, plant, p);
    let limit_alpha = filter_limit_alpha(f, p);
    let uncertainty = filter_uncertainty(f, plant, p);
    let observer = f.observer.map(|o| aiauv_control::filter::ObserverConfig {
        gain: o.gain,
        rate_bound: o.rate_bound,
    });
    if let Some((field, value, valid)) = observer.as_ref().and_then(|o| o.invalid()) {
        p.push(
            format!("filter.{field}"),
            format!("has {value}: it must be {valid}"),
        );
    }
    check_filter_budgets(f, torque_limit.is_some(), p);
    Some(aiauv_control::FilterConfig {
        alpha: f.alpha,
        braking: f.braking,
        limit_alpha,
        max_alpha: f.max_alpha,
        clearance: f.clearance,
        w_bar,
        uncertainty,
        observer,
        physical_limit: phys.to_vec(),
        torque_limit,
        hard_torque: f.hard_torque,
        slack_weights: f.slack_weights,
        thrusters,
        max_qp_iterations: f.max_qp_iterations,
    })
}

/// The thrusters as the filter's inputs (`filter.thrusters`): a vehicle with thrusters needed.
fn filter_thrusters(
    s: &Scenario,
    f: &crate::spec::FilterSpec,
    plant: &super::PlantChoice,
    p: &mut Problems,
) -> Option<aiauv_control::filter::ThrusterInputs> {
    if f.thrusters {
        p.positive("filter.thrust_weight", f.thrust_weight);
    }
    let thrusters = f.thrusters.then(|| aiauv_control::filter::ThrusterInputs {
        max_force: s.vehicle.thrusters.iter().map(|t| t.max_force).collect(),
        weight: f.thrust_weight,
    });
    if f.thrusters {
        if matches!(plant, super::PlantChoice::DoubleIntegrator) {
            p.push(
                "filter.thrusters",
                "= true needs a vehicle to push: set plant.model = \"aiauv\"".to_string(),
            );
        } else if s.vehicle.thrusters.is_empty() {
            p.push(
                "filter.thrusters",
                "= true but the vehicle has no thrusters (vehicle.thrusters is empty)".to_string(),
            );
        }
    }
    thrusters
}

/// The joint-limit rows' α (the contact rows' where not given), under `filter.max_alpha`.
fn filter_limit_alpha(f: &crate::spec::FilterSpec, p: &mut Problems) -> [f64; 2] {
    let limit_alpha = f.limit_alpha.unwrap_or(f.alpha);
    for (k, a) in limit_alpha.iter().enumerate() {
        p.positive(&format!("filter.limit_alpha[{k}]"), *a);
    }
    let lowest = f.alpha[0].max(limit_alpha[0]);
    if !(f.max_alpha >= lowest && f.max_alpha.is_finite()) {
        p.push(
            "filter.max_alpha",
            format!(
                "= {} 1/s must be a finite number ≥ the rows' α₁ ({lowest} 1/s)",
                f.max_alpha
            ),
        );
    }
    limit_alpha
}

/// The model error the rows hold for (`filter.uncertainty`).
fn filter_uncertainty(
    f: &crate::spec::FilterSpec,
    plant: &super::PlantChoice,
    p: &mut Problems,
) -> aiauv_control::filter::Uncertainty {
    let uncertainty = aiauv_control::filter::Uncertainty {
        inertia: f.uncertainty.inertia,
        drag: f.uncertainty.drag,
        thrust: f.uncertainty.thrust,
    };
    if let Some((field, value, valid)) = uncertainty.invalid() {
        p.push(
            format!("filter.{field}"),
            format!("has {value}: it must be {valid}"),
        );
    }
    if !uncertainty.is_exact() && matches!(plant, super::PlantChoice::DoubleIntegrator) {
        // The double integrator has no model: only the input gain is uncertain (inertia).
        if f.uncertainty.drag != [1.0, 1.0] {
            p.push(
                "filter.uncertainty.drag",
                "≠ [1, 1] needs a vehicle model: set plant.model = \"aiauv\"".to_string(),
            );
        }
    }
    uncertainty
}

/// The braking rows' fraction (within the torque limits) and the QP's iteration budget.
fn check_filter_budgets(f: &crate::spec::FilterSpec, torque_limits: bool, p: &mut Problems) {
    if let Some(beta) = f.braking {
        if !(beta > 0.0 && beta <= 1.0) {
            p.push(
                "filter.braking",
                format!("= {beta} must be a fraction in (0, 1] of the braking capacity"),
            );
        } else if !torque_limits {
            p.push(
                "filter.braking",
                "needs the torque limits the capacity is computed within: set plant.torque_limit"
                    .to_string(),
            );
        }
    }
    if f.max_qp_iterations == Some(0) {
        p.push(
            "filter.max_qp_iterations",
            "= 0 would hold the first command for ever: give at least 1 iteration (or leave it out: unbounded)"
                .to_string(),
        );
    }
}
