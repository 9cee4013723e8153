//! Station-keeping and the tip task in the controller: the tip Jacobian against finite
//! differences of the forward kinematics, the inverse kinematics converging to reachable targets
//! (within the joint limits, at the least change from the rest configuration) and refusing
//! unreachable ones with the distance, its rates against the path, the base acceleration that
//! the allocated thrust and (41) give on the true model, and the update allocating nothing.

use aiauv_control::tip::{TipTask, TipTaskConfig, tip_in_base, tip_in_world};
use aiauv_control::{ControlError, Controller, ControllerConfig, Measurement, fixtures};
use aiauv_model::{Dynamics, Vehicle};
use nalgebra::Vector3;

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

fn lcg(seed: u64) -> impl FnMut() -> f64 {
    // This file's own mixing of the seed into the state (its draws kept).
    test_support::lcg_from_state(seed.wrapping_mul(6364136223846793005).wrapping_add(7))
}

fn chain() -> aiauv_model::Chain {
    fixtures::weights(1.0).model.chain.clone()
}

fn task(path: Vec<[f64; 3]>, q_rest: &[f64], damping: f64) -> TipTask {
    TipTask::new(
        TipTaskConfig {
            path,
            segment_time: 5.0,
            q_rest: q_rest.to_vec(),
            limits: vec![0.98 * fixtures::PHYSICAL_LIMIT; 8],
            damping,
        },
        &chain(),
    )
    .unwrap()
}

/// The columns of the tip's Jacobian (`a_k × (p − o_{k+1})`) are the derivatives of the forward
/// kinematics: central differences with h = 1e-6 agree to 1e-9 (the truncation error ~h²).
#[test]
fn tip_jacobian_matches_finite_differences_of_the_forward_kinematics() {
    let c = chain();
    let mut r = lcg(11);
    let mut pose = c.new_pose();
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let q: Vec<f64> = (0..8).map(|_| 1.5 * r()).collect();
        c.pose_into(&q, &mut pose);
        let tip = tip_in_base(&c, &pose);
        for k in 0..8 {
            let col = pose.point_jacobian_column(8, &tip, k);
            let h = 1e-6;
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h;
            qm[k] -= h;
            let mut p2 = c.new_pose();
            c.pose_into(&qp, &mut p2);
            let up = tip_in_base(&c, &p2);
            c.pose_into(&qm, &mut p2);
            let down = tip_in_base(&c, &p2);
            worst = worst.max((col - (up - down) / (2.0 * h)).norm());
        }
    }
    // Measured 5.5e-10: the rounding of the difference, ε‖p‖/h ≈ 2e-10.
    eprintln!("worst |J_k − FD| {worst:e} m/rad");
    assert!(worst < 1e-9, "{worst:e}");
}

/// Targets that a configuration within the limits reaches (its tip, at a random base pose): the
/// inverse kinematics from the rest configuration puts the tip there to 1e-10 m, within the
/// limits, and at a stationary point of ‖q − q_rest‖ on the targets' manifold (q − q_rest in
/// the row space of J, unless a joint sits at its limit).
#[test]
fn inverse_kinematics_converges_to_reachable_targets() {
    let c = chain();
    let mut r = lcg(12);
    let q_rest = fixtures::Q_OPEN;
    let mut pose = c.new_pose();
    let (mut worst_res, mut worst_stat, mut iters): (f64, f64, usize) = (0.0, 0.0, 0);
    for case in 0..200 {
        let q_goal: Vec<f64> = (0..8).map(|i| q_rest[i] + 0.5 * r()).collect();
        let q_goal: Vec<f64> = q_goal.iter().map(|v| v.clamp(-1.5, 1.5)).collect();
        let half = 0.2 * r();
        let quat = [half.cos(), 0.0, half.sin(), 0.0];
        let p = [r(), r(), r()];
        let target = tip_in_world(&c, &q_goal, &p, &quat);
        let mut t = task(vec![target], &q_rest, 0.05);
        let (mut qd, mut v, mut a) = ([0.0; 8], [0.0; 8], [0.0; 8]);
        t.reference(&c, 0.0, (&p, &quat), &mut qd, &mut v, &mut a);
        iters = iters.max(t.iterations());
        let reached = tip_in_world(&c, &qd, &p, &quat);
        let res = (Vector3::from(reached) - Vector3::from(target)).norm();
        worst_res = worst_res.max(res);
        assert!(
            qd.iter()
                .all(|v| v.abs() <= 0.98 * fixtures::PHYSICAL_LIMIT),
            "case {case}: {qd:?}"
        );
        if qd
            .iter()
            .all(|v| v.abs() < 0.98 * fixtures::PHYSICAL_LIMIT - 1e-9)
        {
            c.pose_into(&qd, &mut pose);
            let tip = tip_in_base(&c, &pose);
            let cols: Vec<Vector3<f64>> = (0..8)
                .map(|k| pose.point_jacobian_column(8, &tip, k))
                .collect();
            let d: Vec<f64> = (0..8).map(|k| qd[k] - q_rest[k]).collect();
            let jjt = cols
                .iter()
                .fold(nalgebra::Matrix3::zeros(), |m, c| m + c * c.transpose());
            let jd = (0..8).fold(Vector3::zeros(), |s, k| s + cols[k] * d[k]);
            let y = jjt.cholesky().unwrap().solve(&jd);
            let null: f64 = (0..8).map(|k| (d[k] - cols[k].dot(&y)).powi(2)).sum();
            worst_stat = worst_stat.max(null.sqrt());
        }
    }
    eprintln!(
        "IK: worst residual {worst_res:e} m, worst null-space gradient {worst_stat:e} rad, most iterations {iters}"
    );
    // Measured 1.5e-12 m and 9.8e-12 rad (the solve stops at 1e-11).
    assert!(worst_res < 1e-11, "{worst_res:e}");
    assert!(worst_stat < 1e-10, "{worst_stat:e}");
}

/// A target beyond the chain's length is refused, with the distance from the nearest tip.
#[test]
fn an_unreachable_target_is_refused_with_how_far_it_is() {
    let c = chain();
    let reach: f64 = c.lengths()[1..].iter().sum::<f64>() + c.lengths()[0];
    let target = [reach + 0.5, 0.0, 0.0];
    let mut t = task(vec![[0.0; 3], target], &fixtures::Q_OPEN, 0.05);
    let e = t
        .check_reach(&c, (&[0.0; 3], &[1.0, 0.0, 0.0, 0.0]), 1e-6)
        .unwrap_err();
    let ControlError::TipOutOfReach {
        target: tg,
        nearest,
        short,
    } = e.clone()
    else {
        panic!("{e:?}")
    };
    assert_eq!(tg, target);
    let d = (Vector3::from(nearest) - Vector3::from(target)).norm();
    assert!(
        (d - short).abs() < 1e-12 && short > 0.5 - 1e-6,
        "{d} {short}"
    );
    assert!(e.to_string().contains("out of reach by"), "{e}");
}

/// With a small damping the rates solve the task: `J q̇_d = ṗ_t` and `J q̈_d + J̇ q̇_d = p̈_t`
/// along a moving target (base at rest at the origin).
#[test]
fn reference_rates_follow_the_tip_path() {
    let c = chain();
    let start = tip_in_world(&c, &fixtures::Q_OPEN, &[0.0; 3], &[1.0, 0.0, 0.0, 0.0]);
    let goal = [start[0] + 0.2, start[1] - 0.1, start[2] - 0.15];
    let mut t = task(vec![start, goal], &fixtures::Q_OPEN, 1e-7);
    let mut pose = c.new_pose();
    let mut worst: [f64; 2] = [0.0; 2];
    for k in 1..50 {
        let time = 0.1 * k as f64;
        let (mut qd, mut v, mut a) = ([0.0; 8], [0.0; 8], [0.0; 8]);
        t.reference(
            &c,
            time,
            (&[0.0; 3], &[1.0, 0.0, 0.0, 0.0]),
            &mut qd,
            &mut v,
            &mut a,
        );
        let (_, pd, pdd) = t.target_at(time);
        c.pose_into(&qd, &mut pose);
        let tip = tip_in_base(&c, &pose);
        let jv = pose.point_velocity(8, &tip, &v);
        let ja = pose.point_velocity(8, &tip, &a) + pose.point_bias(8, &tip, &v);
        worst[0] = worst[0].max((jv - Vector3::from(pd)).norm());
        worst[1] = worst[1].max((ja - Vector3::from(pdd)).norm());
    }
    eprintln!(
        "rates: worst |J q̇_d − ṗ| {:e}, |J q̈_d + J̇q̇_d − p̈| {:e}",
        worst[0], worst[1]
    );
    // λ = 1e-7 m leaves λ²/σ² ≈ 1e-14 of the rates (measured 7e-16, 5e-16).
    assert!(worst[0] < 1e-12 && worst[1] < 1e-12, "{worst:?}");
}

/// A measured base off its hold pose, moving.
fn off_hold<'a>(q: &'a [f64], qdot: &'a [f64]) -> Measurement<'a> {
    let half: f64 = 0.01;
    Measurement {
        base_position: [0.02, -0.01, 0.005],
        base_orientation: [half.cos(), 0.0, 0.0, half.sin()],
        base_twist: [0.01, 0.0, -0.02, 0.01, 0.0, 0.005],
        ..Measurement::joints(q, qdot)
    }
}

/// With exact estimates and a wrench within the thrusters' reach, the true model under the
/// command (the torques of (41) and the allocated thrust) accelerates the base exactly as
/// station-keeping asked (`ν̇_b = ν̇_b,d`) and the joints as the virtual input (`q̈ = v`).
#[test]
fn allocated_thrust_gives_the_desired_base_acceleration_on_the_true_model() {
    let mut cfg = fixtures::paper_case2_station(1e-3, 500.0);
    // Near a setpoint at the open configuration: a joint acceleration of a few rad/s².
    cfg.reference = aiauv_control::Reference::Setpoint(fixtures::Q_OPEN.to_vec());
    cfg.xi0 = vec![0.0; 16];
    if let Some(v) = cfg.vehicle.as_mut() {
        v.inertia_estimate = 1.0;
        v.drag_estimate = 1.0;
    }
    let mut c = Controller::new(cfg, &[]).unwrap();
    let (q, qdot) = (
        fixtures::Q_OPEN,
        [0.05, -0.02, 0.0, 0.03, 0.0, -0.01, 0.02, 0.0],
    );
    let m = off_hold(&q, &qdot);
    let tau_q = c.update(0.0, &m).unwrap().to_vec();
    let st = c.station().unwrap();
    assert!(st.allocation().exact, "{:?}", st.allocation());
    // The pose error it acted on: the offset from the hold position, and `2ε` of `Q_h⁻¹Q` (the
    // hold attitude is the identity here, and the measured one a 0.02 rad turn about z).
    let hold = st.config();
    assert_eq!(hold.hold_orientation, [1.0, 0.0, 0.0, 0.0]);
    let e = st.pose_error();
    for k in 0..3 {
        assert_eq!(e[k], m.base_position[k] - hold.hold_position[k]);
    }
    let half: f64 = 0.01;
    let want = [0.0, 0.0, 2.0 * half.sin()];
    for k in 0..3 {
        assert!((e[3 + k] - want[k]).abs() <= 1e-16, "e_R {:?}", &e[3..]);
    }
    let thrust = c.thrust().to_vec();
    let mut plant = Dynamics::new(Vehicle::paper(-0.5 * aiauv_model::PAPER_LINK_RADIUS)).unwrap();
    let mut zeta = m.base_twist.to_vec();
    zeta.extend_from_slice(&qdot);
    let quat = aiauv_model::quaternion::normalised(&m.base_orientation);
    plant.evaluate(&quat, &q, &zeta);
    let mut b = vec![0.0; 14 * 7];
    plant.thruster_matrix(&mut b);
    let mut tau = vec![0.0; 14];
    for r in 0..14 {
        tau[r] = (0..7).map(|k| b[r * 7 + k] * thrust[k]).sum::<f64>();
        if r >= 6 {
            tau[r] += tau_q[r - 6];
        }
    }
    let mut acc = vec![0.0; 14];
    plant.forward(&tau, &mut acc).unwrap();
    let want = st.acceleration();
    for i in 0..6 {
        assert!(
            (acc[i] - want[i]).abs() < 1e-9,
            "{i}: {} vs {}",
            acc[i],
            want[i]
        );
    }
    for i in 0..8 {
        assert!((acc[6 + i] - c.virtual_input()[i]).abs() < 1e-9);
    }
    // The PD law pulls back: the desired acceleration opposes the offset.
    assert!(want[0] < 0.0 && want[5] < 0.0, "{want:?}");
}

/// The update with station-keeping (either allocation) and a tip task allocates nothing and
/// keeps every force within its limit.
#[test]
fn station_keeping_update_allocates_nothing_and_respects_the_limits() {
    let (q, qdot) = (fixtures::Q_OPEN, [0.0; 8]);
    for cfg in [
        fixtures::paper_case2_station(1e-3, 50.0),
        fixtures::paper_case2_tip(1e-3, 50.0),
        {
            let mut c = fixtures::paper_case2_station(1e-3, 50.0);
            if let Some(s) = c.station.as_mut() {
                s.allocation = aiauv_control::allocation::AllocationMethod::PseudoInverse;
            }
            c
        },
    ] {
        let mut c = Controller::new(cfg, &[]).unwrap();
        let m = off_hold(&q, &qdot);
        c.update(0.0, &m).unwrap();
        let n = test_support::count(|| {
            for k in 1..20 {
                c.update(k as f64 * 1e-3, &m).unwrap();
            }
        });
        assert_eq!(n, 0);
        assert!(
            c.thrust().iter().all(|f| f.abs() <= 50.0),
            "{:?}",
            c.thrust()
        );
        assert!(c.thrust().iter().any(|f| *f != 0.0));
    }
}
/// Station-keeping needs a vehicle with thrusters.
#[test]
fn station_keeping_on_a_double_integrator_is_refused() {
    let cfg = ControllerConfig {
        station: fixtures::paper_case2_station(1e-3, 50.0).station,
        ..fixtures::paper_double_integrator(1e-3)
    };
    let e = Controller::new(cfg, &[]).unwrap_err();
    assert!(e.to_string().contains("station-keeping"), "{e}");
}
