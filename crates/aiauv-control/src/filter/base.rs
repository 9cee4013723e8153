//! What the filter needs of the controller's model at one call: the base's response to the
//! joints and thrusters, and the terms through which the model error acts.

use crate::ControlError;
use aiauv_model::Dynamics;

/// The base's acceleration `ν̇_b = A q̈ + a` from the base rows of (37) with the controller's
/// estimates: `M̂_bb ν̇_b + M̂_bq q̈ + n̂_b = (B τ_thr)_b`, so `A = −M̂_bb⁻¹ M̂_bq` (into `acc_map`,
/// 6 × n row-major) and `a = −M̂_bb⁻¹ (n̂_b − (B τ_thr)_b)` (returned), `n̂ = Ĉζ + D̂ζ + g`, at the
/// model's last evaluation; `b` holds the thruster matrix (dof × thrusters). With a `thrust_map`
/// of 6 × thrusters entries (empty: not wanted), also `E = M̂_bb⁻¹ B_b` of `ν̇_b = A q̈ + a + E δ`
/// for thrust `δ` beyond `thrust`. Allocates nothing.
///
/// # Errors
/// [`ControlError::Model`] when the base block of `M̂` is not positive definite.
pub fn base_acceleration(
    model: &mut Dynamics,
    thrust: &[f64],
    b: &mut [f64],
    acc_map: &mut [f64],
    thrust_map: &mut [f64],
) -> Result<[f64; 6], ControlError> {
    // The thruster matrix is dof × (the vehicle's thrusters); `thrust` is empty or one a thruster.
    let (n, dof, mt) = (model.n(), model.dof(), model.vehicle().thrusters.len());
    let mm = model.m();
    let mbb = nalgebra::Matrix6::from_fn(|r, c| mm[r * dof + c]);
    let chol = mbb.cholesky().ok_or_else(|| {
        ControlError::Model(aiauv_model::ModelError::NotPositive {
            field: "base block of the estimated mass matrix".into(),
            value: 0.0,
        })
    })?;
    for k in 0..n {
        let col = nalgebra::Vector6::from_fn(|r, _| mm[r * dof + 6 + k]);
        let z = chol.solve(&col);
        for r in 0..6 {
            acc_map[r * n + k] = -z[r];
        }
    }
    let thrusting = thrust.iter().any(|f| *f != 0.0);
    let mapping = !thrust_map.is_empty() && thrust_map.len() == 6 * mt;
    if thrusting || mapping {
        model.thruster_matrix(b);
    }
    if mapping {
        for k in 0..mt {
            let col = nalgebra::Vector6::from_fn(|r, _| b[r * mt + k]);
            let z = chol.solve(&col);
            for r in 0..6 {
                thrust_map[r * mt + k] = z[r];
            }
        }
    }
    let nb = nalgebra::Vector6::from_fn(|r, _| {
        let mut s = model.c_zeta()[r] + model.d_zeta()[r] + model.g()[r];
        if thrusting {
            for (k, f) in thrust.iter().enumerate() {
                s -= b[r * mt + k] * f;
            }
        }
        s
    });
    let a = -chol.solve(&nb);
    Ok([a[0], a[1], a[2], a[3], a[4], a[5]])
}

/// The model-error terms of [`super::Uncertainty`] at the model's last evaluation (after
/// [`Dynamics::factorize`]): `c = M̂⁻¹Ĉζ` and `d = M̂⁻¹D̂ζ` (dof each), and, with a non-empty
/// `thrust_gain` (dof × thrusters, row-major), `M̂⁻¹B`; `b` holds the thruster matrix
/// (dof × thrusters) already (see [`base_acceleration`]). Allocates nothing.
pub fn model_error_terms(
    model: &mut Dynamics,
    b: &mut [f64],
    c: &mut [f64],
    d: &mut [f64],
    thrust_gain: &mut [f64],
    column: &mut [f64],
) {
    c.copy_from_slice(model.c_zeta());
    model.solve(c);
    d.copy_from_slice(model.d_zeta());
    model.solve(d);
    let (dof, mt) = (model.dof(), model.vehicle().thrusters.len());
    if mt == 0 || thrust_gain.len() != dof * mt {
        return;
    }
    model.thruster_matrix(b);
    for k in 0..mt {
        for r in 0..dof {
            column[r] = b[r * mt + k];
        }
        model.solve(column);
        for r in 0..dof {
            thrust_gain[r * mt + k] = column[r];
        }
    }
}

/// `T = ∂τ_q/∂τ_thr` of (41) from the base's response, with no solve: holding `q̈ = v`, the base
/// rows give `ν̇_b = M̂_bb⁻¹ (B_b τ_thr − M̂_bq v − n̂_b)` and the joint rows
/// `τ_q = M̂_qb ν̇_b + M̂_qq v + n̂_q − B_q τ_thr`, so `T = M̂_qb M̂_bb⁻¹ B_b − B_q = −(B_q + Aᵀ B_b)`
/// (`M̂_qb M̂_bb⁻¹ = −Aᵀ`), the same map as
/// [`aiauv_model::FeedbackLinearisation::thrust_map`] (`−S [0 I] M̂⁻¹ B`, a solve a thruster).
/// `b` is the thruster matrix (dof × m, row-major), `acc_map` the `A` of
/// [`base_acceleration`] (6 × n), `t` n × m. Allocates nothing.
pub fn thrust_torque_map(b: &[f64], acc_map: &[f64], n: usize, t: &mut [f64]) {
    let m = t.len() / n.max(1);
    for i in 0..n {
        for k in 0..m {
            let mut s = b[(6 + i) * m + k];
            for r in 0..6 {
                s += acc_map[r * n + i] * b[r * m + k];
            }
            t[i * m + k] = -s;
        }
    }
}
