//! The linear MPC with obstacle constraints: its program's optimality conditions and agreement
//! with an independent interior-point solver (Clarabel), the planned trajectory against the true
//! (nonlinear) clearances, the nominal command kept exactly when nothing is near, its settings,
//! and an update with it that allocates nothing.

use aiauv_control::mpc::{MpcInput, MpcReport};
use aiauv_control::{
    BarrierWeights, ControlError, Controller, ControllerConfig, Measurement, Mpc, MpcConfig,
    ObstacleState, fixtures,
};
use aiauv_model::geometry::{Shape, link_contact};
use nalgebra::Vector3;

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

const QDOT: [f64; 8] = [0.3, -0.2, 0.25, 0.2, -0.3, 0.2, 0.4, 0.1];

fn weights(ball: Shape) -> BarrierWeights {
    fixtures::paper_case2_filtered(1e-3, &[ball], None).weights
}

fn config() -> MpcConfig {
    MpcConfig {
        horizon: 12,
        dt: 0.04,
        discount: 0.9,
        slack_weight: 1e3,
        range: 0.2,
        limit_range: 0.2,
        clearance: 0.02,
        joint_limit: vec![fixtures::PHYSICAL_LIMIT; 8],
        torque_limit: None,
    }
}

/// Link 7's (0-based 6) core midpoint in the world at `q`.
fn link_mid(w: &BarrierWeights, q: &[f64]) -> Vector3<f64> {
    let mut pose = w.model.chain.new_pose();
    w.model.chain.pose_into(q, &mut pose);
    let (a, b, _) = w
        .model
        .obstacles
        .link_core(&w.model.chain, &pose, &w.context, 6);
    0.5 * (a + b)
}

/// A ball of 0.05 m whose centre is on link 7's axis where the nominal (`q̇` held, no input)
/// puts it at `t` s, moved back by `velocity · t` so that it arrives there then.
fn ball_on_path(t: f64, velocity: Vector3<f64>) -> Shape {
    let w = weights(Shape::Sphere {
        centre: Vector3::new(9.0, 9.0, 9.0),
        radius: 0.05,
    });
    let q: Vec<f64> = (0..8)
        .map(|i| fixtures::Q_INITIAL[i] + t * QDOT[i])
        .collect();
    Shape::Sphere {
        centre: link_mid(&w, &q) - velocity * t,
        radius: 0.05,
    }
}

fn solve(mpc: &mut Mpc, w: &BarrierWeights, velocity: Vector3<f64>) -> Vec<f64> {
    let zero = [0.0; 8];
    let v = [velocity];
    let input = MpcInput {
        q: &fixtures::Q_INITIAL,
        qdot: &QDOT,
        u_star: &zero,
        offset: &zero,
        base_twist: [0.0; 6],
        base_acceleration: None,
        obstacle_velocity: &v,
        torque_map: None,
    };
    mpc.solve(w, &input).unwrap().to_vec()
}

/// `‖H z − f − Gᵀλ‖∞`, the most negative `λ`, the worst primal violation and the worst
/// complementarity `|λ_k (g_k z − b_k)|`, each relative to the program's scale.
fn kkt(mpc: &Mpc) -> [f64; 4] {
    let (h, f, g, b) = mpc.program();
    let (z, lam) = (mpc.solution(), mpc.multipliers());
    let (nv, m) = (h.len(), b.len());
    let scale = lam
        .iter()
        .chain(f.iter())
        .chain(z.iter())
        .fold(1.0f64, |a, v| a.max(v.abs()));
    let mut out = [0.0f64; 4];
    for i in 0..nv {
        let mut r = h[i] * z[i] - f[i];
        for k in 0..m {
            r -= g[k * nv + i] * lam[k];
        }
        out[0] = out[0].max(r.abs() / scale);
    }
    for k in 0..m {
        let gz: f64 = (0..nv).map(|i| g[k * nv + i] * z[i]).sum();
        out[1] = out[1].max(-lam[k] / scale);
        out[2] = out[2].max((b[k] - gz) / scale.max(b[k].abs()));
        out[3] = out[3].max((lam[k] * (gz - b[k])).abs() / (scale * scale));
    }
    out
}

/// A ball the nominal runs through, static and moving: the program has screened rows, binding
/// ones among them, and its solution meets the optimality conditions to rounding.
#[test]
fn the_program_meets_its_optimality_conditions() {
    for velocity in [Vector3::zeros(), Vector3::new(0.2, -0.1, 0.05)] {
        let ball = ball_on_path(0.3, velocity);
        let w = weights(ball);
        let mut mpc = Mpc::new(config(), &w).unwrap();
        let d0 = solve(&mut mpc, &w, velocity);
        let r = mpc.report();
        assert!(r.soft_rows > 10, "{r:?}");
        assert!(d0.iter().any(|v| v.abs() > 1e-3), "{d0:?}");
        assert!(mpc.multipliers().iter().filter(|l| **l > 0.0).count() > 0);
        let [stat, dual, primal, comp] = kkt(&mpc);
        // The dense solver's own checks (tests/qp.rs) reach 5e-14 on programs of a filter's size;
        // these bounds leave room for the larger, less well scaled program here.
        assert!(stat < 1e-11, "stationarity {stat:e}");
        assert!(dual < 1e-14, "dual {dual:e}");
        assert!(primal < 1e-11, "primal {primal:e}");
        assert!(comp < 1e-11, "complementarity {comp:e}");
    }
}

/// Clarabel (interior point; a row `g z ≥ b` as `−g z + s = −b`, `s ≥ 0`) finds the same
/// optimum of the MPC's program. Strong convexity (`H ≥ γ^{N−1} I`) bounds the distance of the
/// two points by the objective gap; both are checked.
#[test]
fn the_program_agrees_with_clarabel() {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{
        DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    };
    let velocity = Vector3::new(0.2, -0.1, 0.05);
    let ball = ball_on_path(0.3, velocity);
    let w = weights(ball);
    let mut mpc = Mpc::new(config(), &w).unwrap();
    solve(&mut mpc, &w, velocity);
    let (h, f, g, b) = mpc.program();
    let (n, m) = (h.len(), b.len());
    let z = mpc.solution().to_vec();
    let pm = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), h.to_vec());
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for i in 0..n {
        for k in 0..m {
            if g[k * n + i] != 0.0 {
                rowval.push(k);
                nzval.push(-g[k * n + i]);
            }
        }
        colptr.push(rowval.len());
    }
    let am = CscMatrix::new(m, n, colptr, rowval, nzval);
    let q: Vec<f64> = f.iter().map(|v| -v).collect();
    let bb: Vec<f64> = b.iter().map(|v| -v).collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .unwrap();
    let cones = [NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(&pm, &q, &am, &bb, &cones, settings).unwrap();
    solver.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    let x = &solver.solution.x;
    let obj = |v: &[f64]| {
        (0..n)
            .map(|i| 0.5 * h[i] * v[i] * v[i] - f[i] * v[i])
            .sum::<f64>()
    };
    let (fo, fc) = (obj(&z), obj(x));
    let scale = fc.abs().max(1.0);
    assert!(fo <= fc + 1e-9 * scale, "ours {fo} vs Clarabel {fc}");
    let worst = z
        .iter()
        .zip(x)
        .fold(0.0f64, |a, (p, c)| a.max((p - c).abs()));
    let zmax = z.iter().fold(1.0f64, |a, v| a.max(v.abs()));
    // Clarabel's point is within its tolerance (1e-10 on gap and feasibility) of the optimum;
    // the bound leaves room for the conditioning of the program.
    assert!(
        worst < 1e-5 * zmax,
        "largest difference {worst:e} of {zmax}"
    );
}

/// The planned trajectory (`q_j` of the solution) against the true clearances: every pair keeps
/// `d_safe` up to the linearisation's error, second order in the plan's departure from the
/// nominal, and up to what the slacks relax (a row of step `j` holds to `Δt² s_j`); every joint
/// within its limit to the same relaxation. The static ball can be avoided within the limits
/// (every slack zero); the moving one, arriving from the side, cannot quite (the slacks take the
/// rest, measured 28 m/s² at most, 0.045 m of clearance). The nominal itself runs into the ball.
#[test]
fn the_planned_trajectory_keeps_every_clearance() {
    for (velocity, avoidable) in [
        (Vector3::zeros(), true),
        (Vector3::new(0.2, -0.1, 0.05), false),
    ] {
        let ball = ball_on_path(0.3, velocity);
        let w = weights(ball);
        let cfg = config();
        let mut mpc = Mpc::new(cfg.clone(), &w).unwrap();
        solve(&mut mpc, &w, velocity);
        let slack = mpc.report().max_slack;
        if avoidable {
            // Zero to rounding (measured 1.8e-15): every row holds without its slack.
            assert!(slack < 1e-12, "{:?}", mpc.report());
        } else {
            assert!(slack > 1.0, "{:?}", mpc.report());
        }
        let relaxed = cfg.dt * cfg.dt * slack;
        let mut pose = w.model.chain.new_pose();
        let mut q = vec![0.0; 8];
        let (mut nominal_min, mut worst, mut departure) = (f64::INFINITY, f64::INFINITY, 0.0f64);
        for j in 1..=cfg.horizon {
            let t = j as f64 * cfg.dt;
            let ball_t = match ball {
                Shape::Sphere { centre, radius } => Shape::Sphere {
                    centre: centre + velocity * t,
                    radius,
                },
                s => s,
            };
            let clearance = |q: &[f64], pose: &mut aiauv_model::ChainPose| {
                w.model.chain.pose_into(q, pose);
                w.model
                    .obstacles
                    .links
                    .iter()
                    .map(|&l| {
                        let (a, b, r) =
                            w.model
                                .obstacles
                                .link_core(&w.model.chain, pose, &w.context, l);
                        link_contact(&a, &b, r, &ball_t).clearance
                    })
                    .fold(f64::INFINITY, f64::min)
            };
            nominal_min = nominal_min.min(clearance(mpc.nominal(j), &mut pose));
            mpc.predicted(j, &mut q);
            worst = worst.min(clearance(&q, &mut pose));
            for i in 0..8 {
                assert!(
                    q[i].abs() <= fixtures::PHYSICAL_LIMIT + relaxed + 1e-12,
                    "{q:?}"
                );
                departure = departure.max((q[i] - mpc.nominal(j)[i]).abs());
            }
        }
        assert!(
            nominal_min < 0.0,
            "the nominal misses the ball: {nominal_min}"
        );
        // The linearisation's error is at most ½ ρ''‖Δq‖∞² with ‖Δq‖∞ the departure (rad) and
        // ρ'' the curvature of a clearance in q in that norm, below 8 m/rad² here (eight joints,
        // each within 1 m of every link point).
        let bound = 0.5 * 8.0 * departure * departure;
        assert!(
            worst >= cfg.clearance - bound - relaxed,
            "planned clearance {worst} (departure {departure} rad, bound {bound})"
        );
    }
}

/// Nothing within the screening distance (the ball 5 m off, joint limits of 3 rad: joints 3 and
/// 5 start on π/2): no row, the command is that of the loop without the MPC, bit for bit; a ball
/// on the path: the command departs from it.
#[test]
fn with_nothing_near_the_command_is_the_nominal_exactly() {
    let q = fixtures::Q_INITIAL;
    for (ball, near) in [
        (
            Shape::Sphere {
                centre: Vector3::new(5.0, 5.0, 5.0),
                radius: 0.05,
            },
            false,
        ),
        (ball_on_path(0.3, Vector3::zeros()), true),
    ] {
        let mut cfg = fixtures::paper_case2_filtered(1e-3, &[ball], None);
        cfg.filter = None;
        let mut plain = Controller::new(cfg.clone(), &[]).unwrap();
        cfg.mpc = Some(MpcConfig {
            torque_limit: Some(vec![150.0; 8]),
            joint_limit: vec![3.0; 8],
            ..config()
        });
        let mut c = Controller::new(cfg, &[]).unwrap();
        let obstacles = [ObstacleState {
            shape: ball,
            velocity: Vector3::zeros(),
            velocity_error: 0.0,
        }];
        let m = Measurement {
            obstacles: &obstacles,
            ..Measurement::joints(&q, &QDOT)
        };
        let a = plain.update(0.0, &m).unwrap().to_vec();
        let b = c.update(0.0, &m).unwrap().to_vec();
        let r = c.mpc_report().unwrap();
        if near {
            assert!(r.rows > 0, "{r:?}");
            assert_ne!(a, b);
            assert!(c.mpc_change().iter().any(|v| v.abs() > 1e-3));
        } else {
            assert_eq!(r, MpcReport::default());
            assert_eq!(a, b);
            assert!(c.mpc_change().iter().all(|v| *v == 0.0));
        }
        assert_eq!(c.mpc_failures(), 0);
        assert_eq!(c.u_star(), plain.u_star());
    }
}

/// Each bad setting is a typed error naming its field, from the MPC and from the controller.
#[test]
fn bad_settings_are_named() {
    let w = weights(ball_on_path(0.3, Vector3::zeros()));
    let ok = config();
    for (bad, field) in [
        (
            MpcConfig {
                horizon: 0,
                ..ok.clone()
            },
            "mpc.horizon",
        ),
        (
            MpcConfig {
                horizon: 51,
                ..ok.clone()
            },
            "mpc.horizon",
        ),
        (
            MpcConfig {
                dt: 0.0,
                ..ok.clone()
            },
            "mpc.dt",
        ),
        (
            MpcConfig {
                dt: f64::NAN,
                ..ok.clone()
            },
            "mpc.dt",
        ),
        (
            MpcConfig {
                discount: 1.5,
                ..ok.clone()
            },
            "mpc.discount",
        ),
        (
            MpcConfig {
                slack_weight: -1.0,
                ..ok.clone()
            },
            "mpc.slack_weight",
        ),
        (
            MpcConfig {
                range: f64::INFINITY,
                ..ok.clone()
            },
            "mpc.range",
        ),
        (
            MpcConfig {
                limit_range: 0.0,
                ..ok.clone()
            },
            "mpc.limit_range",
        ),
        (
            MpcConfig {
                clearance: -0.01,
                ..ok.clone()
            },
            "mpc.clearance",
        ),
        (
            MpcConfig {
                joint_limit: vec![-1.0; 8],
                ..ok.clone()
            },
            "mpc.joint_limit",
        ),
        (
            MpcConfig {
                torque_limit: Some(vec![0.0; 8]),
                ..ok.clone()
            },
            "mpc.torque_limit",
        ),
    ] {
        match Mpc::new(bad.clone(), &w) {
            Err(ControlError::BadSetting { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{bad:?}: {other:?}"),
        }
        let cfg = ControllerConfig {
            mpc: Some(bad),
            ..fixtures::paper_case2(1e-3)
        };
        assert!(matches!(
            Controller::new(cfg, &[]),
            Err(ControlError::BadSetting { .. })
        ));
    }
    let short = MpcConfig {
        joint_limit: vec![1.0; 3],
        ..ok
    };
    assert!(matches!(
        Mpc::new(short, &w),
        Err(ControlError::WrongLength {
            what: "mpc.joint_limit",
            expected: 8,
            found: 3
        })
    ));
}

/// The update with the MPC solving (a ball on the path, torque rows through (41)) allocates
/// nothing, warm-started or not.
#[test]
fn an_update_with_the_mpc_allocates_nothing() {
    let q = fixtures::Q_INITIAL;
    let ball = ball_on_path(0.3, Vector3::new(0.1, 0.0, 0.0));
    let mut cfg = fixtures::paper_case2_filtered(1e-3, &[ball], None);
    cfg.filter = None;
    cfg.mpc = Some(MpcConfig {
        torque_limit: Some(vec![150.0; 8]),
        ..config()
    });
    let mut c = Controller::new(cfg, &[]).unwrap();
    let obstacles = [ObstacleState {
        shape: ball,
        velocity: Vector3::new(0.1, 0.0, 0.0),
        velocity_error: 0.0,
    }];
    let m = Measurement {
        obstacles: &obstacles,
        ..Measurement::joints(&q, &QDOT)
    };
    c.update(0.0, &m).unwrap();
    let mut rows = 0;
    let n = test_support::count(|| {
        for k in 1..30 {
            c.update(k as f64 * 1e-3, &m).unwrap();
            rows = rows.max(c.mpc_report().unwrap().rows);
        }
    });
    assert!(rows > 0);
    assert_eq!(n, 0);
    assert_eq!(c.mpc_failures(), 0);
}
