//! The game controller against finite differences and the Hamiltonians.
mod common;

use common::{SmoothWeights, paper_design};
use h2hinf::{Certificate, GameController, H2HinfError, StateWeights, WeightBlocks};
use proptest::prelude::*;

fn random_point(n: usize, seed: u64, scale: f64) -> (Vec<f64>, Vec<f64>) {
    let mut r = test_support::lcg(seed);
    let x = (0..2 * n).map(|_| scale * r()).collect();
    let xi = (0..2 * n).map(|_| scale * r()).collect();
    (x, xi)
}

/// Kronecker-form R for odd `n`, dense R for even `n` (both product paths are exercised).
fn controller(n: usize) -> GameController<SmoothWeights> {
    let design = if n.is_multiple_of(2) {
        common::dense_r_design(n)
    } else {
        paper_design(n)
    };
    GameController::new(design, SmoothWeights::example(n)).unwrap()
}

fn central(f: &mut dyn FnMut(&[f64]) -> f64, z: &[f64], j: usize, h: f64) -> f64 {
    let mut zp = z.to_vec();
    let mut zm = z.to_vec();
    zp[j] += h;
    zm[j] -= h;
    (f(&zp) - f(&zm)) / (2.0 * h)
}

/// The test weights' own pull-back against a finite difference (validates the fixture).
#[test]
fn test_weights_pullback_matches_finite_difference() {
    let n = 4;
    let w = SmoothWeights::example(n);
    let (x, _) = random_point(n, 3, 0.8);
    let mut cache = w.new_cache();
    let mut out = WeightBlocks::zeros(n);
    let mut r = test_support::lcg(9);
    let mut cot = WeightBlocks::zeros(n);
    for b in [&mut cot.q1, &mut cot.q2] {
        for v in b
            .q11
            .iter_mut()
            .chain(b.q12.iter_mut())
            .chain(b.q22.iter_mut())
        {
            *v = r();
        }
    }
    w.eval(&x, &mut out, &mut cache);
    let mut g = vec![0.0; 2 * n];
    w.pullback(&cache, &cot, &mut g);
    let mut f = |z: &[f64]| {
        let mut o = WeightBlocks::zeros(n);
        let mut c = w.new_cache();
        w.eval(z, &mut o, &mut c);
        let mut s = 0.0;
        for (a, b) in [(&o.q1, &cot.q1), (&o.q2, &cot.q2)] {
            for k in 0..n {
                s += a.q11[k] * b.q11[k] + a.q12[k] * b.q12[k] + a.q22[k] * b.q22[k];
            }
        }
        s
    };
    // Measured: 1.3e-10 (central differences, step 1e-6); tolerance 3e-9.
    for j in 0..2 * n {
        let fd = central(&mut f, &x, j, 1e-6);
        assert!(
            (fd - g[j]).abs() < 3e-9 * (1.0 + fd.abs()),
            "j={j}: {fd} vs {}",
            g[j]
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// ∂P_i/∂ξ_j (chain rule through (25), (28), (29), (36)) against central differences.
    /// Measured: 3.2e-9 over 400 cases (the differences' error, step 1e-6); tolerance 1e-7.
    #[test]
    fn dpbar_dxi_matches_finite_difference(n in 1usize..6, seed in any::<u64>()) {
        let mut c = controller(n);
        let (_, xi) = random_point(n, seed, 1.0);
        let (dp1, dp2) = c.dpbar_dxi(&xi);
        let h = 1e-6;
        for j in 0..2 * n {
            let mut xp = xi.clone();
            let mut xm = xi.clone();
            xp[j] += h;
            xm[j] -= h;
            let (pp, pm) = (c.pbar_at(&xp), c.pbar_at(&xm));
            let fd1 = (&pp.p1 - &pm.p1) / (2.0 * h);
            let fd2 = (&pp.p2 - &pm.p2) / (2.0 * h);
            prop_assert!((&fd1 - &dp1[j]).amax() < 1e-7 * (1.0 + fd1.amax()), "dP1/dxi_{j}");
            prop_assert!((&fd2 - &dp2[j]).amax() < 1e-7 * (1.0 + fd2.amax()), "dP2/dxi_{j}");
        }
    }

    /// ∂V_i/∂x and ∂V_i/∂ξ of (9) against central differences of V_i; ξ̇ = -κ(∂V2/∂ξ - ∂V1/∂ξ).
    /// Measured over 400 cases: 9.6e-9 (∂V/∂x), 1.2e-8 (∂V/∂ξ), 1.1e-8 (ξ̇), all the
    /// differences' error at step 1e-6; tolerance 3e-7.
    #[test]
    fn value_gradients_match_finite_difference(n in 1usize..6, seed in any::<u64>()) {
        let mut c = controller(n);
        let (x, xi) = random_point(n, seed, 1.0);
        c.certify(&x, &xi).unwrap();
        let (v1x, v2x) = (c.v1_x().to_vec(), c.v2_x().to_vec());
        let (v1xi, v2xi) = (c.v1_xi().to_vec(), c.v2_xi().to_vec());
        let xi_dot_cert = c.xi_dot().to_vec();
        c.evaluate(&x, &xi).unwrap();
        let xi_dot = c.xi_dot().to_vec();
        let h = 1e-6;
        for j in 0..2 * n {
            let tol = |fd: f64| 3e-7 * (1.0 + fd.abs());
            let mut fx = |z: &[f64]| c.values(z, &xi).unwrap();
            let fd1 = central(&mut |z| fx(z).0, &x, j, h);
            let fd2 = central(&mut |z| fx(z).1, &x, j, h);
            prop_assert!((fd1 - v1x[j]).abs() < tol(fd1), "dV1/dx_{j}: {fd1} vs {}", v1x[j]);
            prop_assert!((fd2 - v2x[j]).abs() < tol(fd2), "dV2/dx_{j}: {fd2} vs {}", v2x[j]);
            let mut fxi = |z: &[f64]| c.values(&x, z).unwrap();
            let fd1 = central(&mut |z| fxi(z).0, &xi, j, h);
            let fd2 = central(&mut |z| fxi(z).1, &xi, j, h);
            prop_assert!((fd1 - v1xi[j]).abs() < tol(fd1), "dV1/dxi_{j}: {fd1} vs {}", v1xi[j]);
            prop_assert!((fd2 - v2xi[j]).abs() < tol(fd2), "dV2/dxi_{j}: {fd2} vs {}", v2xi[j]);
            let kappa = c.design().kappa();
            let want = -kappa * (fd2 - fd1);
            prop_assert!((xi_dot[j] - want).abs() < 3e-7 * (1.0 + want.abs()), "xi_dot_{j}");
            prop_assert!((xi_dot_cert[j] - xi_dot[j]).abs() < 1e-12 * (1.0 + want.abs()));
        }
    }

    /// The derived (10a), (10b) are the Hamiltonians along the closed loop (1), (11), (12):
    /// HJI_i = dV_i/dt + L_i(u*, w*), with dV_i/dt a central difference along the flow.
    #[test]
    fn hji_equals_hamiltonian_along_the_flow(n in 1usize..6, seed in any::<u64>()) {
        let mut c = controller(n);
        let (x, xi) = random_point(n, seed, 0.8);
        let cert: Certificate = c.certify(&x, &xi).unwrap();
        let (u, w, xi_dot) = (c.u().to_vec(), c.w().to_vec(), c.xi_dot().to_vec());
        let a12: f64 = (0..n).map(|k| c.v1_x()[n + k] * c.v2_x()[n + k]).sum();
        // ẋ = [q̇; u + w]
        let mut x_dot = vec![0.0; 2 * n];
        for k in 0..n {
            x_dot[k] = x[n + k];
            x_dot[n + k] = u[k] + w[k];
        }
        let h = 1e-5;
        let shift = |s: f64| -> (Vec<f64>, Vec<f64>) {
            (
                x.iter().zip(&x_dot).map(|(a, b)| a + s * b).collect(),
                xi.iter().zip(&xi_dot).map(|(a, b)| a + s * b).collect(),
            )
        };
        let (xp, xip) = shift(h);
        let (xm, xim) = shift(-h);
        let (vp, vm) = (c.values(&xp, &xip).unwrap(), c.values(&xm, &xim).unwrap());
        let dv1 = (vp.0 - vm.0) / (2.0 * h);
        let dv2 = (vp.1 - vm.1) / (2.0 * h);
        let uu: f64 = u.iter().map(|v| v * v).sum();
        let ww: f64 = w.iter().map(|v| v * v).sum();
        let g2 = c.design().gamma().powi(2);
        let l1 = 0.5 * (-cert.h1_sq - uu + g2 * ww);
        let l2 = 0.5 * (cert.h2_sq + uu);
        // Measured: 3.2e-11 of the scale over 400 cases; tolerance 1e-9.
        let tol = 1e-9 * (1.0 + dv1.abs() + dv2.abs() + l1.abs() + l2.abs());
        prop_assert!((cert.hji1 - (dv1 + l1)).abs() < tol, "HJI1 {} vs {}", cert.hji1, dv1 + l1);
        prop_assert!((cert.hji2 - (dv2 + l2)).abs() < tol, "HJI2 {} vs {}", cert.hji2, dv2 + l2);
        // The printed form differs exactly by its cross terms. Measured 2.1e-15; tolerance 1e-13.
        prop_assert!((cert.hji1_printed - cert.hji1 - 0.5 * a12).abs() < 1e-13 * (1.0 + a12.abs()));
        prop_assert!((cert.hji2_printed - cert.hji2 - (1.0 / g2 - 0.5) * a12).abs() < 1e-13 * (1.0 + a12.abs()));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// At ξ = x the extension terms of (9) vanish: `V_i = ½ xᵀ P_i(x) x`, `∂V_i/∂x = xᵀ P_i(x)`,
    /// and the strategies (12) are the state feedbacks `u* = −[P212 P222] x`,
    /// `w* = −γ⁻² [P112 P122] x` of the dense `P̄` at x (large states included: the weights grow
    /// with x). At x = ξ = 0 everything is zero. Measured: below 1e-15 relative; tolerance 1e-13.
    #[test]
    fn at_xi_equal_x_the_strategies_are_the_state_feedback(
        n in 1usize..5,
        seed in any::<u64>(),
        scale in prop_oneof![Just(0.0), 0.01..3.0f64],
    ) {
        let mut c = controller(n);
        let (x, _) = random_point(n, seed, scale);
        let cert = c.certify(&x, &x).unwrap();
        let (u, w, v1x, v2x) = (c.u().to_vec(), c.w().to_vec(), c.v1_x().to_vec(), c.v2_x().to_vec());
        let p = c.pbar_at(&x);
        let xv = nalgebra::DVector::from_column_slice(&x);
        let (p1x, p2x) = (&p.p1 * &xv, &p.p2 * &xv);
        let g2 = c.design().gamma().powi(2);
        let tol = 1e-13 * (1.0 + p1x.amax() + p2x.amax());
        for j in 0..2 * n {
            prop_assert!((v1x[j] - p1x[j]).abs() <= tol, "V1x[{j}]");
            prop_assert!((v2x[j] - p2x[j]).abs() <= tol, "V2x[{j}]");
        }
        for j in 0..n {
            prop_assert!((u[j] + p2x[n + j]).abs() <= tol, "u[{j}]: {} vs {}", u[j], -p2x[n + j]);
            prop_assert!((w[j] + p1x[n + j] / g2).abs() <= tol, "w[{j}]");
        }
        prop_assert!((cert.v1 - 0.5 * xv.dot(&p1x)).abs() <= tol * (1.0 + xv.amax()));
        prop_assert!((cert.v2 - 0.5 * xv.dot(&p2x)).abs() <= tol * (1.0 + xv.amax()));
        if scale == 0.0 {
            prop_assert!(u.iter().chain(&w).chain(c.xi_dot()).all(|v| *v == 0.0));
            prop_assert_eq!((cert.hji1, cert.hji2, cert.v1, cert.v2), (0.0, 0.0, 0.0, 0.0));
        } else {
            prop_assert!(cert.v1 < 0.0 && cert.v2 > 0.0);
        }
    }
}

/// A weight that violates Assumption 2 at the evaluated state is an error, not a silent result.
#[test]
fn assumption_two_violation_is_reported() {
    let n = 2;
    let mut w = SmoothWeights::example(n);
    w.c12[1] = 3.0; // 9 > b1 b2 = 6.75
    let mut c = GameController::new(paper_design(n), w).unwrap();
    let (x, xi) = random_point(n, 1, 0.1);
    let e = c.evaluate(&x, &xi).unwrap_err();
    assert!(
        matches!(
            e,
            H2HinfError::AssumptionTwo {
                player: 1,
                joint: 2,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn wrong_state_length_is_reported() {
    let mut c = controller(2);
    let e = c.evaluate(&[0.0; 3], &[0.0; 4]).unwrap_err();
    assert!(
        matches!(
            e,
            H2HinfError::DimensionMismatch {
                expected: 4,
                found: 3,
                ..
            }
        ),
        "{e}"
    );
}

/// The certificate of the point just evaluated reuses the evaluation: bit for bit what a fresh
/// controller computes, and recomputed when the weights change in between.
#[test]
fn certificate_after_evaluation_equals_a_fresh_one() {
    let n = 3;
    let (x, xi) = random_point(n, 11, 0.5);
    let mut c = controller(n);
    c.evaluate(&x, &xi).unwrap();
    let reused = c.certify(&x, &xi).unwrap();
    let fresh = controller(n).certify(&x, &xi).unwrap();
    assert_eq!(reused, fresh);
    // A different ξ at the same x is not taken for the last one.
    let mut xi2 = xi.clone();
    xi2[1] += 1e-3;
    assert_eq!(
        c.certify(&x, &xi2).unwrap(),
        controller(n).certify(&x, &xi2).unwrap()
    );
    // Changing the weights between the two calls forgets the evaluation.
    c.evaluate(&x, &xi).unwrap();
    c.weights_mut().a1[0] *= 2.0;
    let mut changed = controller(n);
    changed.weights_mut().a1[0] *= 2.0;
    let after = c.certify(&x, &xi).unwrap();
    assert_eq!(after, changed.certify(&x, &xi).unwrap());
    assert_ne!(after, fresh);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// Away from ξ = x, (9) with its extension terms, against dense algebra: `V1 = ½ xᵀP1(ξ)x −
    /// ½ (x−ξ)ᵀR1(x−ξ)`, `V2 = ½ xᵀP2(ξ)x + ½ (x−ξ)ᵀR2(x−ξ)`, `∂V1/∂x = P1(ξ)x − R1(x−ξ)`,
    /// `∂V2/∂x = P2(ξ)x + R2(x−ξ)`, with `P̄` from [`GameController::pbar_at`] and R from the
    /// design (Kronecker and dense). Measured: below 4e-16 relative; tolerance 1e-13.
    #[test]
    fn value_functions_away_from_xi_are_eq9_with_r(n in 1usize..6, seed in any::<u64>()) {
        let mut c = controller(n);
        prop_assert_eq!(c.n(), n);
        let (x, xi) = random_point(n, seed, 1.0);
        let (v1, v2) = c.values(&x, &xi).unwrap();
        let (v1x, v2x) = (c.v1_x().to_vec(), c.v2_x().to_vec());
        let p = c.pbar_at(&xi);
        let xv = nalgebra::DVector::from_column_slice(&x);
        let dx = &xv - nalgebra::DVector::from_column_slice(&xi);
        let (r1, r2) = (c.design().r1().clone(), c.design().r2().clone());
        let g1 = &p.p1 * &xv - &r1 * &dx;
        let g2 = &p.p2 * &xv + &r2 * &dx;
        let want1 = 0.5 * xv.dot(&(&p.p1 * &xv)) - 0.5 * dx.dot(&(&r1 * &dx));
        let want2 = 0.5 * xv.dot(&(&p.p2 * &xv)) + 0.5 * dx.dot(&(&r2 * &dx));
        let scale = 1.0 + g1.amax() + g2.amax() + want1.abs() + want2.abs();
        prop_assert!(dx.amax() > 1e-3 && (r1.amax() > 0.0 || r2.amax() > 0.0));
        prop_assert!((v1 - want1).abs() < 1e-13 * scale, "V1 {} vs {}", v1, want1);
        prop_assert!((v2 - want2).abs() < 1e-13 * scale, "V2 {} vs {}", v2, want2);
        for j in 0..2 * n {
            prop_assert!((v1x[j] - g1[j]).abs() < 1e-13 * scale, "dV1/dx_{}", j);
            prop_assert!((v2x[j] - g2[j]).abs() < 1e-13 * scale, "dV2/dx_{}", j);
        }
    }
}

/// A weight block that is not positive semidefinite or not finite (either player, either
/// diagonal, or the 2 × 2 determinant) is refused by name at evaluation.
#[test]
fn weights_that_are_not_psd_or_not_finite_are_refused() {
    let n = 2;
    let base = controller(n).weights_at(&[0.1; 4]);
    type Edit = fn(&mut WeightBlocks);
    let edits: [(&str, Edit); 6] = [
        ("q1 q11 < 0", |w| w.q1.q11[1] = -1.0),
        ("q2 q22 < 0", |w| w.q2.q22[0] = -1.0),
        ("q1 det < 0", |w| {
            w.q1.q11[0] = 1e-3;
            w.q1.q22[0] = 1e-3;
            w.q1.q12[0] = 1.0;
        }),
        ("q1 q11 NaN", |w| w.q1.q11[0] = f64::NAN),
        ("q2 q11 inf", |w| w.q2.q11[1] = f64::INFINITY),
        ("q1 q22 NaN", |w| w.q1.q22[1] = f64::NAN),
    ];
    // The unedited blocks are accepted.
    let mut ok = GameController::new(
        common::dense_r_design(n),
        h2hinf::ConstantWeights(base.clone()),
    )
    .unwrap();
    let (x, xi) = random_point(n, 3, 0.1);
    ok.evaluate(&x, &xi).unwrap();
    for (what, edit) in edits {
        let mut w = base.clone();
        edit(&mut w);
        let mut c =
            GameController::new(common::dense_r_design(n), h2hinf::ConstantWeights(w)).unwrap();
        let e = c.evaluate(&x, &xi).unwrap_err();
        assert!(
            matches!(
                e,
                H2HinfError::WeightNotPsd { .. } | H2HinfError::AssumptionTwo { .. }
            ),
            "{what}: {e}"
        );
    }
}
