//! Lemma 1: the algebraic P̄ solution satisfies the matrix equations (16) and is definite.
mod common;

use common::{blocks, kron_i};
use h2hinf::{BlockDiag, DensePBar, Design, GAMMA_BOUND, H2HinfError, WeightBlocks};
use nalgebra::{DMatrix, SymmetricEigen};
use proptest::prelude::*;

fn min_eig(m: &DMatrix<f64>) -> f64 {
    SymmetricEigen::new(m.clone()).eigenvalues.min()
}

fn design(n: usize, gamma: f64, b1: f64, b2: f64) -> Design {
    Design::new(
        n,
        gamma,
        b1,
        b2,
        1.0,
        kron_i([[1.1, -1.0], [-1.0, 1.1]], n),
        kron_i([[1.2, -1.0], [-1.0, 1.2]], n),
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Random admissible diagonal weights (Q_i ≥ 0 per joint, Assumption 2): the residuals of
    /// (16a), (16b) vanish, P2 > 0, -P1 > 0, Σ1, Σ2 ≥ 0.
    #[test]
    fn pbar_satisfies_eq16_residuals(
        n in 1usize..9,
        gamma in (GAMMA_BOUND + 0.02)..5.0,
        b1 in 0.1f64..10.0,
        b2 in 0.1f64..10.0,
        seed in any::<u64>(),
    ) {
        let d = design(n, gamma, b1, b2);
        let mut r = test_support::lcg(seed);
        // q11, q22 in [0, 50] (barrier weights are large), |q12| < sqrt(b1 b2) and q12² ≤ q11 q22.
        let mut draw = |_: usize, _: usize| 25.0 * (1.0 + r());
        let mut q1 = blocks(n, &mut draw);
        let mut q2 = blocks(n, &mut draw);
        let mut r2 = test_support::lcg(seed ^ 0xabc);
        for q in [&mut q1, &mut q2] {
            for k in 0..n {
                let cap = (b1 * b2).sqrt().min((q.q11[k] * q.q22[k]).sqrt());
                q.q12[k] = 0.99 * cap * r2();
            }
        }
        let w = WeightBlocks { q1, q2 };
        let p = DensePBar::new(&d, &w);
        let (r16a, r16b) = p.residuals_eq16(&d, &w);
        let scale = 1.0 + p.p1.amax().powi(2) + p.p2.amax().powi(2) + w.q1.to_dense().amax() + w.q2.to_dense().amax();
        // Measured: 3.2e-16 of the scale over 3000 cases (the algebraic solution is exact to
        // rounding); tolerance 1e-14.
        prop_assert!(r16a.amax() / scale < 1e-14, "(16a) residual {} (scale {})", r16a.amax(), scale);
        prop_assert!(r16b.amax() / scale < 1e-14, "(16b) residual {} (scale {})", r16b.amax(), scale);
        prop_assert!(min_eig(&p.p2) > 0.0, "P2 not positive definite");
        prop_assert!(min_eig(&(-&p.p1)) > 0.0, "-P1 not positive definite");
        prop_assert!(min_eig(&p.sigma1) >= -1e-12 * scale, "Σ1 min eig {}", min_eig(&p.sigma1));
        prop_assert!(min_eig(&p.sigma2) >= -1e-12 * scale, "Σ2 min eig {}", min_eig(&p.sigma2));
        prop_assert!(p.p1.relative_eq(&p.p1.transpose(), 1e-14, 1e-14));
        prop_assert!(p.p2.relative_eq(&p.p2.transpose(), 1e-14, 1e-14));
    }
}

/// The residual test above would catch a wrong P̄: perturb one block and the residual appears.
#[test]
fn eq16_residual_detects_a_perturbed_solution() {
    let n = 3;
    let d = design(n, 1.2, 4.5, 1.5);
    let w = WeightBlocks {
        q1: BlockDiag::scaled_identity(n, 1.0),
        q2: BlockDiag::scaled_identity(n, 0.5),
    };
    let mut p = DensePBar::new(&d, &w);
    p.p2[(1, 1)] *= 1.0 + 1e-6;
    let (_, r16b) = p.residuals_eq16(&d, &w);
    assert!(r16b.amax() > 1e-7);
}

/// Eq. (23) gives the k inside the interval (22) where 2k - 1 - k²/γ² = 1 - 2k/γ² = 1/a.
#[test]
fn k_solves_eq20_balance_and_lies_in_eq22() {
    for gamma in [1.16, 1.2, 1.5, 3.0, 10.0] {
        let d = design(2, gamma, 1.0, 1.0);
        let (k, g2) = (d.k(), gamma * gamma);
        assert!((2.0 * k - 1.0 - k * k / g2 - (1.0 - 2.0 * k / g2)).abs() < 1e-14);
        assert!((1.0 / d.a() - (1.0 - 2.0 * k / g2)).abs() < 1e-14);
        assert!(
            k > g2 - gamma * (g2 - 1.0).sqrt() && k < g2 / 2.0,
            "k = {k} outside (22)"
        );
        assert!(k < 1.0);
    }
}

fn r_pair(n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    (
        kron_i([[1.1, -1.0], [-1.0, 1.1]], n),
        kron_i([[1.2, -1.0], [-1.0, 1.2]], n),
    )
}

#[test]
fn gamma_at_or_below_bound_is_refused() {
    let (r1, r2) = r_pair(2);
    for gamma in [1.1, GAMMA_BOUND, 0.0, -2.0, f64::NAN] {
        let e = Design::new(2, gamma, 4.5, 1.5, 1.0, r1.clone(), r2.clone()).unwrap_err();
        assert!(matches!(e, H2HinfError::GammaTooSmall { .. }), "{e}");
        assert!(e.to_string().contains("2/sqrt(3)"));
    }
}

#[test]
fn nonpositive_scalars_are_refused() {
    let (r1, r2) = r_pair(1);
    let cases = [
        ("b1", 0.0, 1.5, 1.0),
        ("b2", 4.5, -1.0, 1.0),
        ("kappa", 4.5, 1.5, 0.0),
    ];
    for (name, b1, b2, kappa) in cases {
        let e = Design::new(1, 1.2, b1, b2, kappa, r1.clone(), r2.clone()).unwrap_err();
        assert_eq!(
            e,
            H2HinfError::NotPositive {
                name,
                value: [b1, b2, kappa].into_iter().find(|v| *v <= 0.0).unwrap()
            }
        );
    }
}

#[test]
fn each_theorem1_condition_on_r_is_checked() {
    let m = |r: [[f64; 2]; 2]| kron_i(r, 2);
    let ok1 = m([[1.1, -1.0], [-1.0, 1.1]]);
    let ok2 = m([[1.2, -1.0], [-1.0, 1.2]]);
    let which =
        |r1: DMatrix<f64>, r2: DMatrix<f64>| match Design::new(2, 1.2, 4.5, 1.5, 1.0, r1, r2) {
            Err(H2HinfError::NotPositiveDefinite { which, .. }) => which,
            Err(H2HinfError::NotSymmetric { which, .. }) => which,
            other => panic!("unexpected {other:?}"),
        };
    // R1 indefinite.
    assert_eq!(which(m([[1.0, -1.0], [-1.0, 0.9]]), ok2.clone()), "R1");
    // R2 indefinite.
    assert_eq!(which(ok1.clone(), m([[1.0, -1.0], [-1.0, 0.5]])), "R2");
    // R2 < R1 (the OCR reading "1 2 1" as R2 = [[1, 2], [1, 2]] is not even symmetric).
    assert_eq!(which(ok2.clone(), ok1.clone()), "R2 - R1");
    assert_eq!(which(ok1.clone(), m([[1.0, 2.0], [1.0, 2.0]])), "R2");
    // R1 (R1+R2) + (R1+R2) R1 indefinite while R1, R2, R2-R1 are positive definite:
    // non-commuting R1 = diag(1, eps), R2 - R1 = small rotation-shaped PD.
    let r1 = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.01]);
    let r2 = DMatrix::from_row_slice(
        2,
        2,
        &[1.0 + 10.0, 10.0 * 1.0, 10.0 * 1.0, 0.01 + 10.0 + 0.05],
    );
    let e = Design::new(1, 1.2, 4.5, 1.5, 1.0, r1, r2).unwrap_err();
    assert!(
        matches!(e, H2HinfError::NotPositiveDefinite { which, .. } if which.starts_with("R1 (R1 + R2)")),
        "{e}"
    );
    // Wrong size.
    let e = Design::new(3, 1.2, 4.5, 1.5, 1.0, ok1.clone(), ok2.clone()).unwrap_err();
    assert!(
        matches!(
            e,
            H2HinfError::DimensionMismatch {
                expected: 6,
                found: 4,
                ..
            }
        ),
        "{e}"
    );
    // Asymmetric.
    let mut a = ok1.clone();
    a[(0, 1)] += 0.1;
    assert_eq!(which(a, ok2), "R1");
}

#[test]
fn paper_r_reading_meets_theorem1() {
    // CONTROLLER.md §4: R2 = [[1.2, -1], [-1, 1.2]] ⊗ I is the reading of the OCR "1 2 1 / 1 2 1"
    // that meets R2 > R1 and R_i(R1 + R2) + (R1 + R2)R_i > 0.
    let (r1, r2) = r_pair(8);
    assert!(Design::new(8, 1.2, 4.5, 1.5, 1.0, r1, r2).is_ok());
}

#[test]
fn non_diagonal_weights_are_refused() {
    let n = 2;
    let mut q = BlockDiag::scaled_identity(n, 1.0).to_dense();
    q[(0, 3)] = 0.2;
    q[(3, 0)] = 0.2; // couples q̃1 with q̇2
    let e = BlockDiag::from_dense("Q1", &q).unwrap_err();
    assert!(
        matches!(e, H2HinfError::NonDiagonalWeight { row: 0, col: 3, .. }),
        "{e}"
    );
    let mut q = BlockDiag::scaled_identity(n, 1.0).to_dense();
    q[(0, 2)] = 0.2;
    q[(2, 0)] = 0.2; // q̃1–q̇1 coupling is a diagonal entry of Q12: accepted
    let b = BlockDiag::from_dense("Q1", &q).unwrap();
    assert_eq!(b.q12, vec![0.2, 0.0]);
}
