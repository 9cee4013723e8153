//! The dense QP solver against its optimality conditions (KKT residuals) and against an
//! independent interior-point solver (Clarabel), on random programs of a safety filter's size.

use aiauv_control::qp::{DenseQp, QpError};

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

use test_support::lcg;

/// A filter-shaped program: 8 inputs near a nominal u*, 3 slacks with weights `rho`, `rows`
/// barrier rows `g u + s_class ≥ b` (each in one of three classes), and `s ≥ 0`. Always feasible.
struct Program {
    h: Vec<f64>,
    f: Vec<f64>,
    g: Vec<f64>,
    b: Vec<f64>,
}

fn program(seed: u64, rows: usize, rho: [f64; 3]) -> Program {
    let (nu, ns) = (8, 3);
    let n = nu + ns;
    let mut r = lcg(seed);
    let mut h = vec![1.0; n];
    for c in 0..ns {
        h[nu + c] = 2.0 * rho[c];
    }
    let mut f = vec![0.0; n];
    for i in 0..nu {
        f[i] = 20.0 * r(); // f = H u* with H = I on u
    }
    let mut g = vec![0.0; (rows + ns) * n];
    let mut b = vec![0.0; rows + ns];
    for k in 0..rows {
        for i in 0..nu {
            // Sparse-ish rows, as barrier rows are.
            g[k * n + i] = if r() > 0.3 { 3.0 * r() } else { 0.0 };
        }
        g[k * n + nu + (k % ns)] = 1.0;
        b[k] = 30.0 * r();
    }
    for c in 0..ns {
        g[(rows + c) * n + nu + c] = 1.0;
    }
    Program { h, f, g, b }
}

/// Largest relative KKT residual of `(z, λ)`: stationarity `H z − f − Gᵀλ = 0` (relative to the
/// size of its terms), primal feasibility `G z ≥ b`, dual feasibility `λ ≥ 0`, and complementarity
/// (`g_k z = b_k` where `λ_k > 0`), each relative to the size of its terms.
fn kkt(p: &Program, z: &[f64], lambda: &[f64]) -> f64 {
    let n = p.h.len();
    let m = p.b.len();
    let lmax = lambda.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let mut worst: f64 = 0.0;
    for i in 0..n {
        let (mut s, mut size) = (
            p.h[i] * z[i] - p.f[i],
            1.0 + (p.h[i] * z[i]).abs() + p.f[i].abs(),
        );
        for k in 0..m {
            s -= p.g[k * n + i] * lambda[k];
            size += (p.g[k * n + i] * lambda[k]).abs();
        }
        worst = worst.max(s.abs() / size);
    }
    for k in 0..m {
        let gz: f64 = (0..n).map(|i| p.g[k * n + i] * z[i]).sum();
        let size = 1.0 + p.b[k].abs() + (0..n).map(|i| (p.g[k * n + i] * z[i]).abs()).sum::<f64>();
        worst = worst.max((p.b[k] - gz).max(0.0) / size);
        worst = worst.max((-lambda[k]).max(0.0) / (1.0 + lmax));
        if lambda[k] > 0.0 {
            worst = worst.max((gz - p.b[k]).abs() / size);
        }
    }
    worst
}

#[test]
fn solutions_meet_the_kkt_conditions() {
    let mut qp = DenseQp::new(11, 80);
    let mut worst: f64 = 0.0;
    let mut iters = 0;
    for seed in 0..3000 {
        let rows = 10 + (seed as usize % 61);
        let p = program(seed, rows, [1e6, 1e4, 1e2]);
        let z = qp.solve(&p.h, &p.f, &p.g, &p.b).unwrap().to_vec();
        let lambda = qp.multipliers()[..p.b.len()].to_vec();
        worst = worst.max(kkt(&p, &z, &lambda));
        iters = iters.max(qp.iterations());
    }
    // Measured 6.1e-10 (relative): rounding amplified by the slack weights' spread of 1e6 (with
    // weights near 1 at most 1.8e-14, see `agrees_with_clarabel`); the tolerance keeps a factor 16.
    assert!(
        worst < 1e-8,
        "worst KKT residual {worst:e} (max iterations {iters})"
    );
}

/// Far from every row the program returns the nominal input exactly, with no multiplier.
#[test]
fn inactive_constraints_return_the_nominal_input_exactly() {
    let p = program(7, 20, [1e6, 1e4, 1e2]);
    let mut b = p.b.clone();
    for v in b.iter_mut().take(20) {
        *v = -1e6;
    }
    let mut qp = DenseQp::new(11, 80);
    let z = qp.solve(&p.h, &p.f, &p.g, &b).unwrap().to_vec();
    for i in 0..8 {
        assert_eq!(z[i], p.f[i]);
    }
    assert!(qp.multipliers().iter().all(|l| *l == 0.0));
}

#[test]
fn contradictory_constraints_are_infeasible() {
    let mut qp = DenseQp::new(2, 4);
    // z1 ≥ 1 and −z1 ≥ 0.
    let g = [1.0, 0.0, -1.0, 0.0];
    let r = qp.solve(&[1.0, 1.0], &[0.0, 0.0], &g, &[1.0, 0.0]);
    assert!(matches!(r, Err(QpError::Infeasible { .. })), "{r:?}");
    let r = qp.solve(&[1.0, 1.0], &[0.0], &g, &[1.0, 0.0]);
    assert!(matches!(r, Err(QpError::Size { .. })), "{r:?}");
}

#[test]
fn solving_allocates_nothing() {
    let p = program(3, 60, [1e6, 1e4, 1e2]);
    let mut qp = DenseQp::new(11, 80);
    qp.solve(&p.h, &p.f, &p.g, &p.b).unwrap();
    assert_eq!(
        test_support::count(|| drop(std::hint::black_box(vec![1u8]))),
        1
    );
    let n = test_support::count(|| {
        for _ in 0..20 {
            qp.solve(&p.h, &p.f, &p.g, &p.b).unwrap();
        }
    });
    assert_eq!(n, 0);
}

/// Clarabel (interior point, `Ax + s = b, s ≥ 0`: a row `g z ≥ b` enters as `−g z + s = −b`)
/// finds the same optimum, to its own tolerance, on 3000 programs.
#[test]
fn agrees_with_clarabel() {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{
        DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    };
    let mut qp = DenseQp::new(11, 80);
    let (mut worst, mut kkt_worst): (f64, f64) = (0.0, 0.0);
    for seed in 0..3000 {
        let p = program(10_000 + seed, 20 + (seed as usize % 41), [10.0, 3.0, 1.0]);
        let (n, m) = (p.h.len(), p.b.len());
        let z = qp.solve(&p.h, &p.f, &p.g, &p.b).unwrap().to_vec();
        // P = diag(h) (upper triangle), q = −f, A = −G (column-major CSC, every entry kept).
        let pm = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), p.h.clone());
        let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
        for i in 0..n {
            for k in 0..m {
                rowval.push(k);
                nzval.push(-p.g[k * n + i]);
            }
            colptr.push(rowval.len());
        }
        let am = CscMatrix::new(m, n, colptr, rowval, nzval);
        let q: Vec<f64> = p.f.iter().map(|v| -v).collect();
        let b: Vec<f64> = p.b.iter().map(|v| -v).collect();
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(1e-11)
            .tol_gap_rel(1e-11)
            .tol_feas(1e-11)
            .build()
            .unwrap();
        let cones = [NonnegativeConeT(m)];
        let mut solver = DefaultSolver::new(&pm, &q, &am, &b, &cones, settings).unwrap();
        solver.solve();
        assert_eq!(solver.solution.status, SolverStatus::Solved, "seed {seed}");
        let x = &solver.solution.x;
        // Strong convexity (H ≥ I): for Clarabel's point x, feasible to its tolerance,
        // ½‖x − z*‖² ≤ F(x) − F(z*). So our objective must not exceed Clarabel's, and the distance
        // between the two points is bounded by the objective gap.
        let obj = |v: &[f64]| {
            (0..n)
                .map(|i| 0.5 * p.h[i] * v[i] * v[i] - p.f[i] * v[i])
                .sum::<f64>()
        };
        let (fo, fc) = (obj(&z), obj(x));
        assert!(
            fo <= fc + 1e-12 * fc.abs().max(1.0),
            "seed {seed}: ours {fo} vs {fc}"
        );
        let d2: f64 = (0..n).map(|i| (z[i] - x[i]).powi(2)).sum();
        worst = worst.max(d2 / (2.0 * (fc - fo).max(0.0) + 1e-12 * fc.abs().max(1.0)));
        let lam = qp.multipliers()[..m].to_vec();
        kkt_worst = kkt_worst.max(kkt(&p, &z, &lam));
    }
    // ‖x − z‖² / (2 (F(x) − F(z))): at most 1 by strong convexity, up to rounding.
    assert!(
        worst < 1.5,
        "distance beyond the objective gap: ratio {worst}"
    );
    // With moderate weights the solution is exact to rounding: measured 1.8e-14 (relative) at
    // worst over these 3000 programs.
    assert!(kkt_worst < 5e-14, "{kkt_worst:e}");
}

/// A program moved a little: `f` and `b` perturbed by `eps` of their scale (a filter's program
/// from one call to the next).
fn perturbed(p: &Program, seed: u64, eps: f64) -> Program {
    let mut r = lcg(seed);
    let mut q = Program {
        h: p.h.clone(),
        f: p.f.clone(),
        g: p.g.clone(),
        b: p.b.clone(),
    };
    for i in 0..8 {
        q.f[i] += 20.0 * eps * r();
    }
    let rows = q.b.len() - 3;
    for k in 0..rows {
        q.b[k] += 30.0 * eps * r();
        for i in 0..8 {
            if q.g[k * 11 + i] != 0.0 {
                q.g[k * 11 + i] += 3.0 * eps * r();
            }
        }
    }
    q
}

/// Started from the last program's active set (or from a wrong guess), the solver finds the cold
/// solve's optimum to rounding, meets the KKT conditions, and keeps most warm starts along a
/// slowly moving sequence.
#[test]
fn warm_starts_find_the_cold_optimum() {
    let (mut cold, mut warm) = (DenseQp::new(11, 80), DenseQp::new(11, 80));
    let (mut worst, mut worst_kkt): (f64, f64) = (0.0, 0.0);
    let (mut kept, mut total, mut cold_iters, mut warm_iters) = (0, 0, 0, 0);
    for seq in 0..300u64 {
        let rows = 10 + (seq as usize % 61);
        let mut p = program(50_000 + seq, rows, [1e6, 1e4, 1e2]);
        let mut guess: Vec<usize> = Vec::new();
        for step in 0..20u64 {
            let zc = cold.solve(&p.h, &p.f, &p.g, &p.b).unwrap().to_vec();
            cold_iters += cold.iterations();
            // Every fifth step a wrong guess: rows that are not active (or out of range).
            if step % 5 == 4 {
                guess = (0..8)
                    .map(|k| (k * 7 + step as usize) % (rows + 10))
                    .collect();
            }
            let was_kept = warm.solve_warm(&p.h, &p.f, &p.g, &p.b, &guess).unwrap();
            warm_iters += warm.iterations();
            let zw = warm.solution().to_vec();
            let lam = warm.multipliers()[..p.b.len()].to_vec();
            let scale = zc.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
            for i in 0..11 {
                worst = worst.max((zc[i] - zw[i]).abs() / scale);
            }
            worst_kkt = worst_kkt.max(kkt(&p, &zw, &lam));
            kept += usize::from(was_kept);
            total += 1;
            guess = warm.active_rows().to_vec();
            p = perturbed(&p, seq * 100 + step, 1e-3);
        }
    }
    eprintln!(
        "warm vs cold {worst:e}, KKT {worst_kkt:e}, {kept} of {total} kept, \
         {warm_iters} iterations warm against {cold_iters} cold"
    );
    // Measured: the same point to 8.6e-11 of its size, KKT 1.4e-10 (rounding amplified by the
    // weights' spread of 1e6, as in `solutions_meet_the_kkt_conditions`: 6.1e-10 cold); 85 % of
    // the warm starts kept, 54 % of the cold solves' iterations.
    assert!(worst < 1e-9, "warm vs cold {worst:e}");
    assert!(worst_kkt < 1e-8, "KKT {worst_kkt:e}");
    assert!(
        kept * 10 > total * 7,
        "{kept} of {total} warm starts kept ({warm_iters} iterations against {cold_iters} cold)"
    );
    assert!(warm_iters < cold_iters, "{warm_iters} vs {cold_iters}");
}

/// A guess the program cannot take (rows whose multipliers come out negative as equalities)
/// is dropped: the same optimum; an infeasible program is still
/// reported as the cold solve reports it.
#[test]
fn wrong_guesses_fall_back_to_the_cold_solve() {
    let mut qp = DenseQp::new(2, 4);
    // z ≥ (0, 0) from the unconstrained minimum (1, 1): nothing active, but a guess of both rows
    // forces z to (0, 0) with negative multipliers.
    let (h, f) = ([1.0, 1.0], [1.0, 1.0]);
    let g = [1.0, 0.0, 0.0, 1.0];
    let b = [0.0, 0.0];
    qp.solve_warm(&h, &f, &g, &b, &[0, 1]).unwrap();
    assert_eq!(qp.solution(), &[1.0, 1.0]);
    assert_eq!(qp.multipliers()[..2], [0.0, 0.0]);
    assert!(qp.active_rows().is_empty());
    // z1 ≥ 1 and −z1 ≥ 0: infeasible whatever the guess.
    let g = [1.0, 0.0, -1.0, 0.0];
    let r = qp.solve_warm(&h, &[0.0, 0.0], &g, &[1.0, 0.0], &[1]);
    assert!(matches!(r, Err(QpError::Infeasible { .. })), "{r:?}");
}

#[test]
fn warm_solving_allocates_nothing() {
    let p = program(3, 60, [1e6, 1e4, 1e2]);
    let mut qp = DenseQp::new(11, 80);
    qp.solve(&p.h, &p.f, &p.g, &p.b).unwrap();
    let guess = qp.active_rows().to_vec();
    qp.solve_warm(&p.h, &p.f, &p.g, &p.b, &guess).unwrap();
    let n = test_support::count(|| {
        for _ in 0..20 {
            qp.solve_warm(&p.h, &p.f, &p.g, &p.b, &guess).unwrap();
        }
    });
    assert_eq!(n, 0);
}

/// The iteration cap bounds a whole call: a cold solve stops at exactly the cap, a solve that
/// needs no more than it is untouched, and a warm start that is given up counts its attempts
/// ([`DenseQp::work`] ≥ [`DenseQp::iterations`]), so the cap bounds those too.
#[test]
fn the_iteration_cap_bounds_the_work_of_a_call() {
    let p = program(7, 60, [1e6, 1e4, 1e2]);
    let mut free = DenseQp::new(11, 80);
    let z = free.solve(&p.h, &p.f, &p.g, &p.b).unwrap().to_vec();
    let need = free.iterations();
    assert!(need >= 3, "{need} iterations");
    assert_eq!(free.work(), need);
    let mut capped = DenseQp::new(11, 80);
    capped.set_max_iterations(need - 1);
    let r = capped.solve(&p.h, &p.f, &p.g, &p.b);
    assert!(
        matches!(r, Err(QpError::IterationLimit { iterations }) if iterations == need - 1),
        "{r:?}"
    );
    assert_eq!(capped.work(), need);
    capped.set_max_iterations(need);
    assert_eq!(capped.solve(&p.h, &p.f, &p.g, &p.b).unwrap(), &z[..]);
    // A wrong guess (rows that are not active) is given up; its forced rows count.
    let wrong: Vec<usize> = (0..60)
        .filter(|k| !free.active_rows().contains(k))
        .take(6)
        .collect();
    let mut warm = DenseQp::new(11, 80);
    warm.solve_warm(&p.h, &p.f, &p.g, &p.b, &wrong).unwrap();
    assert!(
        warm.work() > warm.iterations(),
        "{} vs {}",
        warm.work(),
        warm.iterations()
    );
    warm.set_max_iterations(need);
    let r = warm.solve_warm(&p.h, &p.f, &p.g, &p.b, &wrong);
    assert!(matches!(r, Err(QpError::IterationLimit { .. })), "{r:?}");
    assert!(warm.work() <= need + 6, "{} iterations", warm.work());
}
