//! The thrust allocation: within the limits always; the wrench reproduced to rounding when the
//! limits allow it (the least thrust that does, against Clarabel); the bounded least-squares
//! optimum when they do not (against Clarabel on the unregularised program); never worse than
//! the clipped pseudo-inverse.

use aiauv_control::allocation::{AllocationMethod, LS_REGULARISATION, ThrustAllocator};
use aiauv_model::{Dynamics, Vehicle};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

fn lcg(seed: u64) -> impl FnMut() -> f64 {
    // This file's own mixing of the seed into the state (its draws kept).
    test_support::lcg_from_state(seed.wrapping_mul(6364136223846793005).wrapping_add(1))
}

const M: usize = 7;
const MAX: f64 = 50.0;

/// `B_b(q)` (6 × 7) of the paper's vehicle at a random configuration.
fn base_rows(r: &mut impl FnMut() -> f64) -> Vec<f64> {
    let mut model = Dynamics::new(Vehicle::paper(-0.0425)).unwrap();
    let q: Vec<f64> = (0..8).map(|_| 1.5 * r()).collect();
    model.evaluate(&[1.0, 0.0, 0.0, 0.0], &q, &[0.0; 14]);
    let mut b = vec![0.0; 14 * M];
    model.thruster_matrix(&mut b);
    b.truncate(6 * M);
    b
}

fn times(b: &[f64], f: &[f64]) -> [f64; 6] {
    std::array::from_fn(|r| (0..M).map(|k| b[r * M + k] * f[k]).sum())
}

/// Clarabel on `min ½ fᵀ P_f f + ½ ‖s‖² · w_s` s.t. `B f + s = τ`, `|f| ≤ MAX` (variables
/// `(f, s)`), `s` fixed at 0 when `w_s` is `None`.
fn clarabel(b: &[f64], tau: &[f64; 6], p_f: f64, w_s: Option<f64>) -> Vec<f64> {
    let n = M + 6;
    let diag: Vec<f64> = (0..n)
        .map(|i| if i < M { p_f } else { w_s.unwrap_or(0.0) })
        .collect();
    let pm = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), diag);
    // Rows: 6 equalities B f + s = τ (zero cone; with w_s = None, 6 more fixing s = 0), then
    // 2M bounds MAX ∓ f ≥ 0 (as b − A x ∈ K).
    let eq = if w_s.is_some() { 6 } else { 12 };
    let rows = eq + 2 * M;
    let mut a = vec![0.0; rows * n];
    let mut rhs = vec![0.0; rows];
    for r in 0..6 {
        for k in 0..M {
            a[r * n + k] = b[r * M + k];
        }
        a[r * n + M + r] = 1.0;
        rhs[r] = tau[r];
        if w_s.is_none() {
            a[(6 + r) * n + M + r] = 1.0;
        }
    }
    for k in 0..M {
        a[(eq + 2 * k) * n + k] = 1.0;
        a[(eq + 2 * k + 1) * n + k] = -1.0;
        rhs[eq + 2 * k] = MAX;
        rhs[eq + 2 * k + 1] = MAX;
    }
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for i in 0..n {
        for k in 0..rows {
            rowval.push(k);
            nzval.push(a[k * n + i]);
        }
        colptr.push(rowval.len());
    }
    let am = CscMatrix::new(rows, n, colptr, rowval, nzval);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .max_iter(400)
        .build()
        .unwrap();
    let cones = [ZeroConeT(eq), NonnegativeConeT(2 * M)];
    let mut s = DefaultSolver::new(&pm, &vec![0.0; n], &am, &rhs, &cones, settings).unwrap();
    s.solve();
    assert!(
        matches!(
            s.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ),
        "{:?}",
        s.solution.status
    );
    s.solution.x[..M].to_vec()
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Wrenches the thrusters can produce: reproduced to rounding, with the least thrust (Clarabel's
/// minimum-norm solution of the same program), within the limits.
#[test]
fn feasible_wrenches_are_reproduced_at_rounding_with_the_least_thrust() {
    let mut r = lcg(1);
    let mut a = ThrustAllocator::new(AllocationMethod::Qp, vec![MAX; M], vec![1.0; M]).unwrap();
    let (mut worst_res, mut worst_f): (f64, f64) = (0.0, 0.0);
    for case in 0..300 {
        let b = base_rows(&mut r);
        let f_true: Vec<f64> = (0..M).map(|_| 0.6 * MAX * r()).collect();
        let tau = times(&b, &f_true);
        let f = a.allocate(&b, &tau).unwrap().to_vec();
        let rep = a.report();
        assert!(rep.exact, "case {case}: {rep:?}");
        assert!(f.iter().all(|v| v.abs() <= MAX), "{f:?}");
        let scale = norm(&tau).max(1.0);
        worst_res = worst_res.max(norm(&rep.residual) / scale);
        // No more thrust than the one that made the wrench, and the same as Clarabel's.
        assert!(norm(&f) <= norm(&f_true) * (1.0 + 1e-12));
        let c = clarabel(&b, &tau, 1.0, None);
        let d: Vec<f64> = (0..M).map(|k| f[k] - c[k]).collect();
        worst_f = worst_f.max(norm(&d) / MAX);
    }
    eprintln!(
        "feasible: worst relative residual {worst_res:e}, worst |f − f_clarabel|/f_max {worst_f:e}"
    );
    // Measured 1.8e-15 and 7.0e-14 (Clarabel's own tolerance 1e-12).
    assert!(worst_res < 1e-14, "{worst_res:e}");
    assert!(worst_f < 1e-11, "{worst_f:e}");
}

/// Wrenches beyond the limits: the residual is the bounded least-squares optimum (Clarabel on
/// the unregularised program, which has the same unique optimal residual), the forces within
/// the limits, and never a larger residual than the clipped pseudo-inverse.
#[test]
fn infeasible_wrenches_get_the_bounded_least_squares_optimum() {
    let mut r = lcg(2);
    let mut qp = ThrustAllocator::new(AllocationMethod::Qp, vec![MAX; M], vec![1.0; M]).unwrap();
    let mut pinv =
        ThrustAllocator::new(AllocationMethod::PseudoInverse, vec![MAX; M], vec![1.0; M]).unwrap();
    let (mut worst, mut worst_obj, mut gain): (f64, f64, f64) = (0.0, 0.0, f64::INFINITY);
    let mut reachable = 0;
    for case in 0..300 {
        let b = base_rows(&mut r);
        let f_true: Vec<f64> = (0..M).map(|_| 4.0 * MAX * r()).collect();
        let tau = times(&b, &f_true);
        let f = qp.allocate(&b, &tau).unwrap().to_vec();
        let rep = qp.report();
        assert!(f.iter().all(|v| v.abs() <= MAX));
        if rep.exact {
            // Another thrust within the limits makes this wrench (checked above).
            reachable += 1;
            continue;
        }
        let c = clarabel(&b, &tau, 0.0, Some(1.0));
        let rc = times(&b, &c);
        let res_c: Vec<f64> = (0..6).map(|i| rc[i] - tau[i]).collect();
        let d: Vec<f64> = (0..6).map(|i| rep.residual[i] - res_c[i]).collect();
        let scale = norm(&tau);
        worst = worst.max(norm(&d) / scale);
        // Optimal to the regularisation: ½‖r‖² ≤ ½‖r_c‖² + ½ ε ‖f_c‖².
        let excess = 0.5 * (norm(&rep.residual).powi(2) - norm(&res_c).powi(2))
            - 0.5 * LS_REGULARISATION * norm(&c).powi(2);
        worst_obj = worst_obj.max(excess / scale.powi(2));
        pinv.allocate(&b, &tau).unwrap();
        let rp = norm(&pinv.report().residual);
        assert!(norm(&rep.residual) <= rp * (1.0 + 1e-12), "case {case}");
        gain = gain.min(rp / norm(&rep.residual));
    }
    eprintln!(
        "infeasible: {} of 300, worst |r − r_clarabel|/|τ| {worst:e}, worst objective excess {worst_obj:e}, smallest pinv/qp residual ratio {gain}",
        300 - reachable
    );
    assert!(reachable < 30, "{reachable}");
    // The regularisation ε = 1e-9 moves the residual by 2.3e-9 of |τ| at most (measured).
    assert!(worst < 1e-8, "{worst:e}");
    assert!(worst_obj < 1e-9, "{worst_obj:e}");
}

/// The pseudo-inverse reproduces a wrench exactly when no force saturates (the minimum-norm
/// solution, which the QP finds too), and the clipping keeps it within the limits otherwise.
#[test]
fn the_pseudo_inverse_baseline_is_exact_until_a_force_saturates() {
    let mut r = lcg(3);
    let mut pinv =
        ThrustAllocator::new(AllocationMethod::PseudoInverse, vec![MAX; M], vec![1.0; M]).unwrap();
    let mut qp = ThrustAllocator::new(AllocationMethod::Qp, vec![MAX; M], vec![1.0; M]).unwrap();
    for _ in 0..100 {
        let b = base_rows(&mut r);
        let f_true: Vec<f64> = (0..M).map(|_| 0.05 * MAX * r()).collect();
        let tau = times(&b, &f_true);
        let fp = pinv.allocate(&b, &tau).unwrap().to_vec();
        if pinv.report().saturated == 0 {
            assert!(norm(&pinv.report().residual) < 1e-9 * norm(&tau).max(1.0));
            let fq = qp.allocate(&b, &tau).unwrap();
            let d: Vec<f64> = (0..M).map(|k| fp[k] - fq[k]).collect();
            assert!(norm(&d) < 1e-6 * MAX, "{d:?}");
        }
        let big: [f64; 6] = std::array::from_fn(|i| 50.0 * tau[i]);
        let f = pinv.allocate(&b, &big).unwrap();
        assert!(f.iter().all(|v| v.abs() <= MAX));
    }
}

#[test]
fn allocating_allocates_nothing_and_bad_input_is_an_error() {
    let mut r = lcg(4);
    let b = base_rows(&mut r);
    let mut a = ThrustAllocator::new(AllocationMethod::Qp, vec![MAX; M], vec![1.0; M]).unwrap();
    let (small, big) = (
        [10.0, 0.0, 5.0, 1.0, 0.0, 0.0],
        [900.0, 0.0, 500.0, 100.0, 0.0, 0.0],
    );
    a.allocate(&b, &small).unwrap();
    a.allocate(&b, &big).unwrap();
    let n = test_support::count(|| {
        a.allocate(&b, &small).unwrap();
        a.allocate(&b, &big).unwrap();
    });
    assert_eq!(n, 0);
    assert!(a.allocate(&b[..6], &small).is_err());
    assert!(a.allocate(&b, &[f64::NAN; 6]).is_err());
    assert!(ThrustAllocator::new(AllocationMethod::Qp, vec![MAX, -1.0], vec![1.0; 2]).is_err());
    assert!(ThrustAllocator::new(AllocationMethod::Qp, vec![MAX; 2], vec![1.0]).is_err());
}
