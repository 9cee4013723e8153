//! One evaluation of the controller allocates nothing (counting global allocator).
mod common;

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

#[test]
fn evaluate_and_certify_allocate_nothing() {
    let n = 8;
    let mut c =
        h2hinf::GameController::new(common::paper_design(n), common::SmoothWeights::example(n))
            .unwrap();
    let x: Vec<f64> = (0..2 * n).map(|i| 0.1 * i as f64).collect();
    let xi: Vec<f64> = (0..2 * n).map(|i| -0.05 * i as f64).collect();
    c.evaluate(&x, &xi).unwrap();
    let allocs = test_support::count(|| {
        for _ in 0..100 {
            c.evaluate(&x, &xi).unwrap();
            c.certify(&x, &xi).unwrap();
        }
    });
    assert_eq!(allocs, 0);
    // Constant weights (the linear-quadratic case) too.
    let w = h2hinf::WeightBlocks {
        q1: h2hinf::BlockDiag::scaled_identity(n, 1.0),
        q2: h2hinf::BlockDiag::scaled_identity(n, 0.5),
    };
    let mut c =
        h2hinf::GameController::new(common::paper_design(n), h2hinf::ConstantWeights(w)).unwrap();
    c.evaluate(&x, &xi).unwrap();
    let allocs = test_support::count(|| {
        for _ in 0..100 {
            c.evaluate(&x, &xi).unwrap();
            c.certify(&x, &xi).unwrap();
        }
    });
    assert_eq!(allocs, 0);
}
