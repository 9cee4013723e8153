//! The closed loop on the AIAUV: the feedback linearisation (41) against a dense evaluation of its
//! formula, exact cancellation, and case 1 on the plant against case 1 on the double integrator.

use aiauv_control::Measurement;
use aiauv_model::Dynamics;
use aiauv_sim::closed_loop::{ContinuousLoop, SimPlant};
use aiauv_sim::ode::OdeSystem;
use aiauv_sim::{Scenario, XiMode, prepare, run};
use nalgebra::{DMatrix, DVector};

/// A state with base and joint motion and a tilt, so every term of (37) is active:
/// `[p, Q, q, ζ]`.
fn state_of_motion(q0: &[f64]) -> Vec<f64> {
    let n = 8;
    let mut y = vec![0.0; 13 + 2 * n];
    y[3..7].copy_from_slice(&[0.9, 0.2, -0.3, 0.1]);
    y[7..7 + n].copy_from_slice(q0);
    for (k, v) in y[7 + n..7 + n + 14].iter_mut().enumerate() {
        *v = 0.3 * ((k as f64) * 1.7).sin();
    }
    y
}

/// τ_q of (41) with the corrected signs, from dense M̂ = s_M M, Ĉζ = s_M Cζ, D̂ζ = s_D Dζ and the
/// explicit inverse, against the controller component's Schur-complement evaluation.
#[test]
fn linearising_torques_match_eq41_evaluated_densely() {
    for (sm, sd) in [(1.0, 1.0), (0.5, 0.5), (0.7, 1.3)] {
        let mut sc = Scenario::paper_case2();
        sc.plant.inertia_estimate = sm;
        sc.plant.drag_estimate = sd;
        let p = prepare(&sc).unwrap();
        let XiMode::Search { from: xi, .. } = p.xi.clone() else {
            unreachable!()
        };
        let y = state_of_motion(&p.q0);
        let mut ctrl = p.controller(&xi, 1e-3).unwrap();
        let m = Measurement {
            q: &y[7..15],
            qdot: &y[21..29],
            base_position: [y[0], y[1], y[2]],
            base_orientation: [y[3], y[4], y[5], y[6]],
            base_twist: std::array::from_fn(|k| y[15 + k]),
            obstacles: &[],
        };
        let tau = ctrl.evaluate(0.0, &m, &xi).unwrap().to_vec();
        let u = ctrl.u_star().to_vec();
        // Dense evaluation.
        let mut d = Dynamics::new(p.vehicle.clone()).unwrap();
        let quat = aiauv_model::quaternion::normalised(&y[3..7]);
        d.evaluate(&quat, &y[7..15], &y[15..29]);
        let m_hat = DMatrix::from_row_slice(14, 14, d.m()) * sm;
        let m_hat_inv = m_hat.clone().try_inverse().unwrap();
        let minv_q = m_hat_inv.view((6, 6), (8, 8)).into_owned();
        let rhs = -(DVector::from_column_slice(d.c_zeta()) * sm)
            - DVector::from_column_slice(d.d_zeta()) * sd
            - DVector::from_column_slice(d.g());
        let yq = (&m_hat_inv * rhs).rows(6, 8).into_owned();
        let want = minv_q.try_inverse().unwrap() * (DVector::from_column_slice(&u) - yq);
        let worst = (0..8)
            .map(|i| (tau[i] - want[i]).abs() / (1.0 + want[i].abs()))
            .fold(0.0, f64::max);
        eprintln!("(41) s = ({sm}, {sd}): torques off by {worst:e} (relative)");
        // Measured: 3.0e-14 relative at worst; tolerance 1e-12.
        for i in 0..8 {
            assert!(
                (tau[i] - want[i]).abs() < 1e-12 * (1.0 + want[i].abs()),
                "s = ({sm}, {sd}) joint {}: {} vs {}",
                i + 1,
                tau[i],
                want[i]
            );
        }
        // With exact estimates the joints accelerate exactly as commanded: q̈ = u*, in the
        // continuous loop's right-hand side.
        if sm == 1.0 && sd == 1.0 {
            let plant = SimPlant::new(&p.plant, &p.vehicle, &p.q_d0()).unwrap();
            let mut sys = ContinuousLoop::new(ctrl, plant, p.world.clone(), false);
            let mut yy = y.clone();
            yy.extend_from_slice(&xi);
            yy.extend_from_slice(&[0.0, 0.0]);
            let mut dy = vec![0.0; yy.len()];
            sys.rhs(0.0, &yy, &mut dy).unwrap();
            let worst = (0..8)
                .map(|i| (dy[21 + i] - u[i]).abs() / (1.0 + u[i].abs()))
                .fold(0.0, f64::max);
            eprintln!("q̈ − u*: {worst:e} (relative)");
            // Measured: 1.2e-14 relative; tolerance 5e-13.
            for i in 0..8 {
                assert!(
                    (dy[21 + i] - u[i]).abs() < 5e-13 * (1.0 + u[i].abs()),
                    "q̈ ≠ u at joint {}",
                    i + 1
                );
            }
        }
    }
}

/// Exact feedback linearisation cancels the plant: case 1 on the AIAUV gives the joint trajectories
/// of case 1 on the double integrator, to the integration tolerance.
#[test]
fn case1_on_the_plant_reproduces_the_double_integrator() {
    let di = run(&Scenario::paper_case1()).unwrap();
    let pl = run(&Scenario::paper_case1_plant()).unwrap();
    assert!(pl.failure.is_none(), "{:?}", pl.failure);
    for name in (1..=8).flat_map(|i| {
        [
            format!("q{i}"),
            format!("qdot{i}"),
            format!("u{i}"),
            format!("w{i}"),
        ]
    }) {
        let (a, b) = (
            di.trajectory.column(&name).unwrap(),
            pl.trajectory.column(&name).unwrap(),
        );
        let d = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        let tol = if name.starts_with('q') { 1e-6 } else { 1e-4 };
        assert!(
            d < tol,
            "{name}: plant and double integrator differ by {d:e}"
        );
    }
    // The base floats freely and rotates because of the joint motion.
    let s = &pl.summary;
    let rpy = s.final_rpy.unwrap();
    assert!(
        rpy.iter().map(|v| v.abs()).fold(0.0, f64::max) > 0.05,
        "{rpy:?}"
    );
    assert!(s.max_abs_tau.unwrap() > 1.0);
}
