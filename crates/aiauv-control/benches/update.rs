//! One `Controller::update` for n = 8 with the paper's barriers: the game alone (joint
//! accelerations), with the feedback linearisation (41) on the AIAUV, and with station-keeping
//! through the thrust allocation (and a tip task), and with the MPC baseline.
//! divan reports the fastest, slowest (worst case), median and mean call.
//!
//! `cargo bench -p aiauv-control --bench update`

use aiauv_control::{Controller, Measurement, fixtures};

fn main() {
    divan::main();
}

/// A state along a motion near the goal (the regime after the start transient), so that every
/// call sees a new measurement.
fn measurement(k: usize, q: &mut [f64; 8], qdot: &mut [f64; 8]) {
    let s = (k % 1000) as f64 * 1e-3;
    for i in 0..8 {
        q[i] = fixtures::Q_DESIRED[i] + 0.05 * (1.0 - s) * ((i as f64) * 0.9).sin();
        qdot[i] = -0.05 * ((i as f64) * 0.9).sin();
    }
}

/// ξ on the state, after the transient.
fn xi_on_state() -> Vec<f64> {
    let (mut q, mut qdot) = ([0.0; 8], [0.0; 8]);
    measurement(0, &mut q, &mut qdot);
    let mut xi: Vec<f64> = (0..8).map(|i| q[i] - fixtures::Q_DESIRED[i]).collect();
    xi.extend_from_slice(&qdot);
    xi
}

fn bench_update(b: divan::Bencher, mut c: Controller) {
    let (mut q, mut qdot) = ([0.0; 8], [0.0; 8]);
    let xi0 = xi_on_state();
    c.set_xi(&xi0).unwrap();
    let mut k = 0usize;
    b.bench_local(|| {
        measurement(k, &mut q, &mut qdot);
        k += 1;
        if k.is_multiple_of(1000) {
            c.set_xi(&xi0).unwrap();
        }
        let m = Measurement::joints(&q, &qdot);
        divan::black_box(c.update(k as f64 * 1e-3, &m).unwrap()[0])
    });
}

/// The game: barrier weights at ξ, Lemma 1 per joint, u*, w*, ξ̇, the Euler step of ξ.
#[divan::bench]
fn update_n8_without_plant_model(b: divan::Bencher) {
    let c = Controller::new(fixtures::paper_double_integrator(1e-3), &[]).unwrap();
    bench_update(b, c);
}

/// The game and the feedback linearisation (41) with M̂ = 0.5 M, D̂ = 0.5 D (the estimate model
/// evaluated at the measurement: mass matrix with added mass, Coriolis, drag, restoring forces,
/// Cholesky, Schur complement).
#[divan::bench]
fn update_n8_with_feedback_linearisation(b: divan::Bencher) {
    let c = Controller::new(fixtures::paper_case2(1e-3), &[]).unwrap();
    bench_update(b, c);
}

/// The first call of the paper's case 1 at 1 kHz from ξ(0) = ξ_0, q(0): ξ̇ is stiff next to the
/// joint-limit poles (joints 3 and 5 start on their limits), and the adaptive ξ step takes
/// thousands of substeps: the worst case of the run.
#[divan::bench(sample_count = 10)]
fn first_call_of_case1_stiff_start(b: divan::Bencher) {
    let qdot = [0.0; 8];
    b.with_inputs(|| Controller::new(fixtures::paper_double_integrator(1e-3), &[]).unwrap())
        .bench_local_values(|mut c| {
            divan::black_box(
                c.update(0.0, &Measurement::joints(&fixtures::Q_INITIAL, &qdot))
                    .is_ok(),
            )
        });
}

/// A safety-filter-sized QP (8 inputs + 3 slacks, 60 barrier rows, 3 slack bounds): a nominal
/// input that violates about a third of the rows. `(h, f, g, b)`.
fn filter_sized_qp() -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let (n, rows) = (11, 63);
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut r = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let h = vec![1.0; n];
    let f: Vec<f64> = (0..n)
        .map(|i| {
            if i < 8 {
                20.0 * r()
            } else {
                -[1e6, 1e4, 1e2][i - 8]
            }
        })
        .collect();
    let mut g = vec![0.0; rows * n];
    let mut rhs = vec![0.0; rows];
    for k in 0..60 {
        for i in 0..8 {
            g[k * n + i] = 3.0 * r();
        }
        g[k * n + 8 + k % 3] = 1.0;
        rhs[k] = 30.0 * r();
    }
    for c in 0..3 {
        g[(60 + c) * n + 8 + c] = 1.0;
    }
    (h, f, g, rhs)
}

/// The dense active-set solver on [`filter_sized_qp`], from a cold start.
#[divan::bench]
fn qp_solve_8_inputs_60_rows(b: divan::Bencher) {
    let (h, f, g, rhs) = filter_sized_qp();
    let mut qp = aiauv_control::qp::DenseQp::new(11, 63);
    b.bench_local(|| divan::black_box(qp.solve(&h, &f, &g, &rhs).unwrap()[0]));
}

/// Clarabel (interior point) on the same program, solver set up once, for comparison.
#[divan::bench(sample_count = 30)]
fn clarabel_solve_8_inputs_60_rows(b: divan::Bencher) {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT};
    let (h, f, g, rhs) = filter_sized_qp();
    let (n, m) = (11, 63);
    let pm = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), h);
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for i in 0..n {
        for k in 0..m {
            rowval.push(k);
            nzval.push(-g[k * n + i]);
        }
        colptr.push(rowval.len());
    }
    let am = CscMatrix::new(m, n, colptr, rowval, nzval);
    let q: Vec<f64> = f.iter().map(|v| -v).collect();
    let bb: Vec<f64> = rhs.iter().map(|v| -v).collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let cones = [NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(&pm, &q, &am, &bb, &cones, settings).unwrap();
    b.bench_local(|| {
        solver.solve();
        divan::black_box(solver.solution.x[0])
    });
}

/// One filtered update on the AIAUV: the game, the safety filter with 6 pairs, 16 joint-limit
/// rows, 4 obstacles × 9 links and 16 torque rows (77 rows with the slack bounds), and (41).
#[divan::bench]
fn update_n8_with_filter_4_obstacles(b: divan::Bencher) {
    filtered_update(b, false);
}

/// The same with the 7 thrusters as inputs of the filter too (15 inputs, 14 more rows).
#[divan::bench]
fn update_n8_with_filter_4_obstacles_and_thrusters(b: divan::Bencher) {
    filtered_update(b, true);
}

/// The robust filter with the thrusters (case 2's estimates told within μ, δ ∈ [1.5, 2.5],
/// braking rows at β = 0.5, d_safe = 0.005 m): the rows of `compare`'s robust-thrusters.
#[divan::bench]
fn update_n8_with_robust_filter_4_obstacles_and_thrusters(b: divan::Bencher) {
    filtered_update_with(b, true, true, true);
}

/// [`update_n8_with_filter_4_obstacles_and_thrusters`] with every row built and every QP solved
/// cold (the path before the distance screen and warm starts), for comparison in one run.
#[divan::bench]
fn update_n8_with_filter_4_obstacles_and_thrusters_every_row_cold(b: divan::Bencher) {
    filtered_update_with(b, true, false, false);
}

/// [`update_n8_with_robust_filter_4_obstacles_and_thrusters`] with every row built and every QP
/// solved cold.
#[divan::bench]
fn update_n8_with_robust_filter_4_obstacles_and_thrusters_every_row_cold(b: divan::Bencher) {
    filtered_update_with(b, true, true, false);
}

/// One update on the AIAUV with the MPC instead of the filter (the 4 balls of
/// [`update_n8_with_filter_4_obstacles`], the screening distance 1 m so that every (obstacle,
/// link) pair of every predicted step is a row, torque rows through (41) at every step): the
/// game, the prediction and linearisation over N = 10 steps of 0.05 s, the QP (90 variables),
/// and (41).
#[divan::bench]
fn update_n8_with_mpc_4_obstacles_horizon_10(b: divan::Bencher) {
    mpc_update(b, 10);
}

/// The same over N = 20 steps of 0.05 s (180 variables).
#[divan::bench(sample_count = 30)]
fn update_n8_with_mpc_4_obstacles_horizon_20(b: divan::Bencher) {
    mpc_update(b, 20);
}

fn mpc_update(b: divan::Bencher, horizon: usize) {
    let shapes = four_balls();
    let mut cfg = fixtures::paper_case2_filtered(1e-3, &shapes, None);
    cfg.filter = None;
    cfg.mpc = Some(aiauv_control::MpcConfig {
        horizon,
        dt: 0.05,
        discount: 1.0,
        slack_weight: 1e3,
        range: 1.0,
        limit_range: 0.2,
        clearance: 0.02,
        joint_limit: vec![fixtures::PHYSICAL_LIMIT; 8],
        torque_limit: Some(vec![150.0; 8]),
    });
    let mut c = Controller::new(cfg, &[]).unwrap();
    obstacle_updates(b, &mut c, &shapes);
}

/// The four balls of the filtered and MPC benches, moving at 0.1 m/s.
fn four_balls() -> Vec<aiauv_model::geometry::Shape> {
    (0..4)
        .map(|k| aiauv_model::geometry::Shape::Sphere {
            centre: nalgebra::Vector3::new(0.3 * k as f64, 0.8, -0.5 + 0.2 * k as f64),
            radius: 0.08,
        })
        .collect()
}

/// `c.update` along the joint trajectory of [`measurement`], the base moving and `shapes` seen
/// moving at 0.1 m/s; ξ reset every 1000 calls.
fn obstacle_updates(
    b: divan::Bencher,
    c: &mut Controller,
    shapes: &[aiauv_model::geometry::Shape],
) {
    let obstacles: Vec<aiauv_control::ObstacleState> = shapes
        .iter()
        .map(|s| aiauv_control::ObstacleState {
            shape: *s,
            velocity: nalgebra::Vector3::new(0.0, 0.0, 0.1),
            velocity_error: 0.0,
        })
        .collect();
    let (mut q, mut qdot) = ([0.0; 8], [0.0; 8]);
    let xi0 = xi_on_state();
    c.set_xi(&xi0).unwrap();
    let mut k = 0usize;
    b.bench_local(|| {
        measurement(k, &mut q, &mut qdot);
        k += 1;
        if k.is_multiple_of(1000) {
            c.set_xi(&xi0).unwrap();
        }
        let m = Measurement {
            obstacles: &obstacles,
            base_twist: [0.01, 0.0, -0.02, 0.05, 0.0, 0.02],
            ..Measurement::joints(&q, &qdot)
        };
        divan::black_box(c.update(k as f64 * 1e-3, &m).unwrap()[0])
    });
}

fn filtered_update(b: divan::Bencher, thrusters: bool) {
    filtered_update_with(b, thrusters, false, true);
}

fn filtered_update_with(b: divan::Bencher, thrusters: bool, robust: bool, fast: bool) {
    let shapes = four_balls();
    let mut cfg = fixtures::paper_case2_filtered(1e-3, &shapes, thrusters.then_some(50.0));
    if robust && let Some(f) = cfg.filter.as_mut() {
        f.uncertainty = aiauv_control::filter::Uncertainty::ratios([1.5, 2.5], [1.5, 2.5]);
        f.braking = Some(0.5);
        f.clearance = 0.005;
    }
    let mut c = Controller::new(cfg, &[]).unwrap();
    if !fast && let Some(f) = c.filter_mut() {
        f.set_screening(false);
        f.set_warm_start(false);
    }
    obstacle_updates(b, &mut c, &shapes);
}

/// A measured base off its hold pose and moving, as station-keeping sees it.
fn drifting_base<'a>(q: &'a [f64], qdot: &'a [f64], k: usize) -> Measurement<'a> {
    let s = (k % 1000) as f64 * 1e-3;
    let half = 0.5 * (0.02 * (1.0 - s));
    Measurement {
        base_position: [0.01 * s, -0.005, 0.002],
        base_orientation: [half.cos(), half.sin(), 0.0, 0.0],
        base_twist: [0.01, 0.0, -0.02, 0.05, 0.0, 0.02],
        ..Measurement::joints(q, qdot)
    }
}

fn station_update(b: divan::Bencher, mut c: Controller) {
    let (mut q, mut qdot) = ([0.0; 8], [0.0; 8]);
    let xi0 = xi_on_state();
    c.set_xi(&xi0).unwrap();
    let mut k = 0usize;
    b.bench_local(|| {
        measurement(k, &mut q, &mut qdot);
        k += 1;
        if k.is_multiple_of(1000) {
            c.set_xi(&xi0).unwrap();
        }
        let m = drifting_base(&q, &qdot, k);
        divan::black_box(c.update(k as f64 * 1e-3, &m).unwrap()[0])
    });
}

/// The game, (41), and station-keeping: the PD law on the base pose, the base wrench with the
/// arm's reaction fed forward, the thrust allocation QP (7 thrusters, 26 rows) and (41) under
/// the allocated thrust.
#[divan::bench]
fn update_n8_with_station_keeping_qp(b: divan::Bencher) {
    let c = Controller::new(fixtures::paper_case2_station(1e-3, 50.0), &[]).unwrap();
    station_update(b, c);
}

/// The same with the pseudo-inverse allocation (the baseline).
#[divan::bench]
fn update_n8_with_station_keeping_pseudo_inverse(b: divan::Bencher) {
    let mut cfg = fixtures::paper_case2_station(1e-3, 50.0);
    if let Some(st) = cfg.station.as_mut() {
        st.allocation = aiauv_control::allocation::AllocationMethod::PseudoInverse;
    }
    station_update(b, Controller::new(cfg, &[]).unwrap());
}

/// Station-keeping and a tip task: the inverse kinematics (warm-started) at every call.
#[divan::bench]
fn update_n8_with_station_keeping_and_tip_task(b: divan::Bencher) {
    let c = Controller::new(fixtures::paper_case2_tip(1e-3, 50.0), &[]).unwrap();
    station_update(b, c);
}

/// The thrust allocation alone on a wrench the thrusters cannot produce (program (A)
/// infeasible, then (B)).
#[divan::bench]
fn allocation_qp_infeasible_wrench(b: divan::Bencher) {
    use aiauv_control::allocation::{AllocationMethod, ThrustAllocator};
    let mut model = aiauv_model::Dynamics::new(aiauv_model::Vehicle::paper(-0.0425)).unwrap();
    model.evaluate(&[1.0, 0.0, 0.0, 0.0], &fixtures::Q_INITIAL, &[0.0; 14]);
    let mut bm = vec![0.0; 14 * 7];
    model.thruster_matrix(&mut bm);
    let mut a = ThrustAllocator::new(AllocationMethod::Qp, vec![50.0; 7], vec![1.0; 7]).unwrap();
    let tau = [400.0, -300.0, 250.0, 80.0, -60.0, 120.0];
    b.bench_local(|| divan::black_box(a.allocate(&bm[..42], &tau).unwrap()[0]));
}
