//! The robust rows' model of the error (`filter::Uncertainty`) against the forward dynamics of
//! the plant and of the controller's model, and the filter with the error told.

use aiauv_control::filter::{Uncertainty, model_error_terms};
use aiauv_control::{Controller, ControllerConfig, Measurement, ObstacleState, fixtures};
use aiauv_model::geometry::Shape;
use aiauv_model::{Dynamics, PAPER_LINK_RADIUS, Vehicle};
use nalgebra::Vector3;

/// A reproducible value in [−1, 1).
fn lcg(seed: u64) -> impl FnMut() -> f64 {
    // This file's own mixing of the seed into the state (its draws kept).
    test_support::lcg_from_state(seed.wrapping_mul(6364136223846793005).wrapping_add(1))
}

/// `ζ̇ = θ (ζ̇̂ + c + d) − c − θδ d` (θ = 1/μ, `c = M̂⁻¹Ĉζ`, `d = M̂⁻¹D̂ζ`): the plant's
/// acceleration from the model's under the same generalised forces, for estimates scaled in
/// inertia and drag by anything, at random states and forces (with thrust). Measured: 4.4e-13
/// relative at worst (the two Cholesky solves of M̂ and M, whose condition numbers reach 1e3).
#[test]
fn the_plants_acceleration_is_the_models_scaled_plus_a_bias() {
    let vehicle = Vehicle::paper(-0.5 * PAPER_LINK_RADIUS);
    let mut worst = 0.0_f64;
    for (s_m, s_d) in [(0.5, 0.5), (0.7, 1.3), (1.4, 0.2), (1.0, 1.0)] {
        let mut model = Dynamics::with_scales(vehicle.clone(), s_m, s_d).unwrap();
        let mut plant = Dynamics::new(vehicle.clone()).unwrap();
        let (dof, mt) = (model.dof(), vehicle.thrusters.len());
        let (theta, delta) = (s_m, 1.0 / s_d);
        for seed in 0..40 {
            let mut r = lcg(seed);
            let quat = aiauv_model::quaternion::normalised(&[1.0 + r(), r(), r(), r()]);
            let q: Vec<f64> = (0..8).map(|_| 1.5 * r()).collect();
            let zeta: Vec<f64> = (0..dof).map(|_| r()).collect();
            model.evaluate(&quat, &q, &zeta);
            plant.evaluate(&quat, &q, &zeta);
            let mut b = vec![0.0; dof * mt];
            model.thruster_matrix(&mut b);
            let thrust: Vec<f64> = (0..mt).map(|_| 40.0 * r()).collect();
            let tau: Vec<f64> = (0..dof)
                .map(|i| {
                    let joint = if i >= 6 { 60.0 * r() } else { 0.0 };
                    joint + (0..mt).map(|k| b[i * mt + k] * thrust[k]).sum::<f64>()
                })
                .collect();
            let (mut acc_hat, mut acc) = (vec![0.0; dof], vec![0.0; dof]);
            model.forward(&tau, &mut acc_hat).unwrap();
            plant.forward(&tau, &mut acc).unwrap();
            let (mut c, mut d, mut col) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
            model_error_terms(&mut model, &mut b, &mut c, &mut d, &mut [], &mut col);
            let scale = acc.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            for i in 0..dof {
                let predicted = theta * (acc_hat[i] + c[i] + d[i]) - c[i] - theta * delta * d[i];
                worst = worst.max((predicted - acc[i]).abs() / scale);
            }
        }
    }
    assert!(worst < 1e-12, "worst relative error {worst:e}");
}

/// Case 2 (`M̂ = 0.5 M`, `D̂ = 0.5 D`) with a ball closing on links 5–7 at 0.15 m/s: the filter
/// told the error `μ, δ ∈ [1.5, 2.5]` keeps `ḧ + k₁ḣ + k₀h ≥ 0` of every row, with `ḧ` from the
/// forward dynamics of each plant of the box (its corners and centre) under the commanded
/// torques; the nominal rows hold for the model (μ = δ = 1) but not for the plant (μ = δ = 2:
/// −0.59 m/s² measured).
#[test]
fn robust_rows_hold_at_every_corner_of_the_box() {
    let ball = Shape::Sphere {
        radius: 0.1,
        centre: Vector3::new(0.40, 1.09, -0.60),
    };
    let measured = [ObstacleState {
        shape: ball,
        velocity: Vector3::new(0.0, -0.15, 0.0),
        velocity_error: 0.0,
    }];
    let build = |unc: Uncertainty| {
        let mut cfg: ControllerConfig = fixtures::paper_case2_filtered(1e-3, &[ball], None);
        cfg.filter.as_mut().unwrap().uncertainty = unc;
        Controller::new(cfg, &["ball".to_string()]).unwrap()
    };
    let q = fixtures::Q_INITIAL;
    let qdot = [0.3, -0.2, -0.4, 0.1, 0.3, 0.2, 0.5, -0.1];
    let m = Measurement {
        q: &q,
        qdot: &qdot,
        base_position: [0.0; 3],
        base_orientation: [1.0, 0.0, 0.0, 0.0],
        base_twist: [0.02, -0.01, 0.03, 0.01, 0.02, -0.01],
        obstacles: &measured,
    };
    let box_ = Uncertainty::ratios([1.5, 2.5], [1.5, 2.5]);
    let mut robust = build(box_);
    let mut nominal = build(Uncertainty::default());
    let tau_r = robust.update(0.0, &m).unwrap().to_vec();
    let tau_n = nominal.update(0.0, &m).unwrap().to_vec();
    let report = robust.filter().unwrap().report();
    assert!(report.active_rows > 0, "a row must bind: {report:?}");
    assert_eq!(report.relaxed_rows, 0, "{report:?}");
    let vehicle = Vehicle::paper(-0.5 * PAPER_LINK_RADIUS);
    let quat = [1.0, 0.0, 0.0, 0.0];
    let zeta: Vec<f64> = m.base_twist.iter().chain(&qdot).copied().collect();
    // The least `ḧ + k₁ḣ + k₀h` over the barrier rows for the plant `M = μ M̂`, `D = δ D̂`
    // (M̂ = 0.5 M of the paper's vehicle) under the torques `tau`.
    let least = |c: &Controller, tau: &[f64], mu: f64, delta: f64| -> f64 {
        let mut plant = Dynamics::with_scales(vehicle.clone(), 0.5 * mu, 0.5 * delta).unwrap();
        plant.evaluate(&quat, &q, &zeta);
        let mut force = vec![0.0; 14];
        force[6..].copy_from_slice(tau);
        let mut acc = vec![0.0; 14];
        plant.forward(&force, &mut acc).unwrap();
        let f = c.filter().unwrap();
        (0..f.rows().len())
            .filter_map(|k| f.row_terms(k))
            .map(|t| {
                let hdd = (0..6).map(|r| t.base[r] * acc[r]).sum::<f64>()
                    + (0..8).map(|i| t.joints[i] * acc[6 + i]).sum::<f64>()
                    + t.kinematic;
                hdd + t.gains[0] * t.hdot + t.gains[1] * t.h
            })
            .fold(f64::INFINITY, f64::min)
    };
    for mu in [1.5, 2.0, 2.5] {
        for delta in [1.5, 2.0, 2.5] {
            let v = least(&robust, &tau_r, mu, delta);
            assert!(v >= -1e-9, "μ = {mu}, δ = {delta}: {v:e}");
        }
    }
    // The nominal rows hold for the model (μ = δ = 1) but not for the plant.
    assert!(least(&nominal, &tau_n, 1.0, 1.0) >= -1e-9);
    let broken = least(&nominal, &tau_n, 2.0, 2.0);
    assert!(broken < -1e-2, "{broken:e}");
}
