//! The block-diagonal weights: reading a dense weight (and refusing what is not of that form),
//! writing it back, its quadratic form against the dense product, and the constant weights.

use h2hinf::{BlockDiag, ConstantWeights, H2HinfError, StateWeights, WeightBlocks};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn blocks() -> impl Strategy<Value = BlockDiag> {
    (1usize..6).prop_flat_map(|n| {
        (
            prop::collection::vec(-5.0..5.0f64, n),
            prop::collection::vec(-5.0..5.0f64, n),
            prop::collection::vec(-5.0..5.0f64, n),
        )
            .prop_map(|(q11, q12, q22)| BlockDiag { q11, q12, q22 })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// `to_dense` puts each joint's 2 × 2 block at rows and columns (k, n + k) and nothing
    /// elsewhere; `from_dense` reads it back exactly; `xᵀ Q x` equals the dense product (measured:
    /// relative 2e-16; tolerance 1e-14).
    #[test]
    fn dense_round_trip_and_quadratic_form(b in blocks(), x in prop::collection::vec(-3.0..3.0f64, 10)) {
        let n = b.n();
        prop_assert_eq!(n, b.q11.len());
        let d = b.to_dense();
        prop_assert_eq!((d.nrows(), d.ncols()), (2 * n, 2 * n));
        for i in 0..2 * n {
            for j in 0..2 * n {
                let (ki, kj) = (i % n, j % n);
                let want = if ki != kj {
                    0.0
                } else {
                    match (i < n, j < n) {
                        (true, true) => b.q11[ki],
                        (false, false) => b.q22[ki],
                        _ => b.q12[ki],
                    }
                };
                prop_assert_eq!(d[(i, j)], want, "entry ({}, {})", i, j);
            }
        }
        prop_assert_eq!(&BlockDiag::from_dense("Q", &d).unwrap(), &b);
        let xv = DVector::from_column_slice(&x[..2 * n]);
        let want = xv.dot(&(&d * &xv));
        let got = b.quadratic_form(&x[..2 * n]);
        prop_assert!((got - want).abs() <= 1e-14 * (1.0 + xv.norm_squared() * d.amax()), "{got} vs {want}");
        // copy_from copies every block.
        let mut c = BlockDiag::zeros(n);
        prop_assert!(c.q11.iter().chain(&c.q12).chain(&c.q22).all(|v| *v == 0.0));
        c.copy_from(&b);
        prop_assert_eq!(&c, &b);
    }
}

#[test]
fn scaled_identity_is_s_times_the_identity() {
    let b = BlockDiag::scaled_identity(3, 2.5);
    assert_eq!(b.to_dense(), DMatrix::identity(6, 6) * 2.5);
    assert_eq!(b.n(), 3);
}

/// What is not a block-diagonal symmetric weight is refused with the offending entry named.
#[test]
fn dense_weights_of_the_wrong_form_are_refused() {
    // Not square, odd, empty: the rows found, and the even size the columns ask for.
    for (r, c, expected) in [(4, 2, 2), (3, 3, 4), (0, 0, 2), (5, 6, 6)] {
        let e = BlockDiag::from_dense("Q1", &DMatrix::zeros(r, c)).unwrap_err();
        assert!(
            matches!(e, H2HinfError::DimensionMismatch { found, expected: x, .. } if found == r && x == expected),
            "{r}×{c}: {e:?}"
        );
    }
    // Asymmetric: the first asymmetric entry in row order, and by how much.
    let mut q = BlockDiag::scaled_identity(2, 1.0).to_dense();
    q[(0, 2)] = 0.5;
    q[(2, 0)] = 0.25;
    match BlockDiag::from_dense("Q2", &q).unwrap_err() {
        H2HinfError::NotSymmetric {
            which,
            row,
            col,
            asymmetry,
        } => assert_eq!((which, row, col, asymmetry), ("Q2", 0, 2, 0.25)),
        e => panic!("{e:?}"),
    }
    // A symmetric coupling of joints 1 and 2.
    let mut q = BlockDiag::scaled_identity(2, 1.0).to_dense();
    q[(0, 3)] = 0.1;
    q[(3, 0)] = 0.1;
    match BlockDiag::from_dense("Q1", &q).unwrap_err() {
        H2HinfError::NonDiagonalWeight {
            which,
            row,
            col,
            value,
        } => assert_eq!((which, row, col, value), ("Q1", 0, 3, 0.1)),
        e => panic!("{e:?}"),
    }
    // Found in any row: a coupling of joint 2's angle with joint 1's rate, in the last rows.
    let mut q = BlockDiag::scaled_identity(2, 1.0).to_dense();
    q[(1, 2)] = -0.3;
    q[(2, 1)] = -0.3;
    match BlockDiag::from_dense("Q2", &q).unwrap_err() {
        H2HinfError::NonDiagonalWeight { row, col, .. } => assert_eq!((row, col), (1, 2)),
        e => panic!("{e:?}"),
    }
}

/// Constant weights return their blocks at every state and contribute nothing to the gradient.
#[test]
fn constant_weights_are_constant() {
    let w = WeightBlocks {
        q1: BlockDiag {
            q11: vec![1.0, 2.0],
            q12: vec![0.1, -0.2],
            q22: vec![3.0, 4.0],
        },
        q2: BlockDiag {
            q11: vec![5.0, 6.0],
            q12: vec![0.3, 0.0],
            q22: vec![7.0, 8.0],
        },
    };
    let c = ConstantWeights(w.clone());
    assert_eq!(c.n(), 2);
    let mut out = WeightBlocks::zeros(2);
    c.new_cache();
    let mut cache = ();
    for x in [[0.0; 4], [1.0, -2.0, 3.0, 0.5]] {
        c.eval(&x, &mut out, &mut cache);
        assert_eq!(out, w);
    }
    let mut grad = vec![0.25; 4];
    c.pullback(&cache, &w, &mut grad);
    assert_eq!(grad, vec![0.25; 4]);
}
