//! The composed weights (46), `Q211_i = α_i + β^l_i g^l_i(q_i) + β^c_i g^c(q) + β^o_i g^o(q)`,
//! with every β non-zero: the values against the barriers computed here from hand forward
//! kinematics, and the pull-back against finite differences, at states near the poles.

use aiauv_control::{MarginValues, fixtures};
use aiauv_model::geometry::Shape;
use aiauv_model::{JointAxis, LinkShape, ObstacleBarrier, PAPER_JOINT_AXES, PAPER_LINK_LENGTHS};
use h2hinf::{StateWeights, WeightBlocks};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

fn rot(axis: JointAxis, a: f64) -> Matrix3<f64> {
    let (s, c) = (a.sin(), a.cos());
    match axis {
        JointAxis::Z => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        JointAxis::Y => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
    }
}

/// Link centres in the base frame, by hand: frame i+1 = translate L_i along x_i, rotate by q_i.
fn centres(q: &[f64]) -> Vec<Vector3<f64>> {
    let (mut p, mut r) = (Vector3::zeros(), Matrix3::identity());
    let mut out = Vec::new();
    for i in 0..9 {
        let l = PAPER_LINK_LENGTHS[i];
        out.push(p + r * Vector3::new(0.5 * l, 0.0, 0.0));
        if i < 8 {
            p += r * Vector3::new(l, 0.0, 0.0);
            r *= rot(PAPER_JOINT_AXES[i], q[i]);
        }
    }
    out
}

/// The obstacle of these tests: a ball beside the folded vehicle, in the world; the base is
/// shifted and turned.
const BALL: ([f64; 3], f64) = ([0.4, 0.9, 0.35], 0.05);

fn base() -> (Vector3<f64>, Matrix3<f64>) {
    (
        Vector3::new(0.05, -0.1, 0.02),
        rot(JointAxis::Z, 0.2) * rot(JointAxis::Y, -0.1),
    )
}

/// The paper's weights with every β ≠ 0 and distinct per joint, and one obstacle (weight 1.5)
/// watched by links 3, 5, 7, 9.
fn weights() -> aiauv_control::BarrierWeights {
    let mut w = fixtures::weights(1.0);
    w.model_mut().alpha = (0..8).map(|i| 0.5 + 0.05 * i as f64).collect();
    w.model_mut().beta_l = (0..8).map(|i| 0.1 + 0.02 * i as f64).collect();
    w.model_mut().beta_c = (0..8).map(|i| 0.01 + 0.003 * i as f64).collect();
    w.model_mut().obstacles = ObstacleBarrier {
        weights: vec![1.5],
        beta_o: (0..8).map(|i| 0.002 + 0.001 * i as f64).collect(),
        links: vec![2, 4, 6, 8],
        shape: LinkShape::Sphere,
        radii: vec![0.085; 9],
    };
    let (p, r) = base();
    w.context.base_p = p;
    w.context.base_r = r;
    w.context.obstacles = vec![Shape::Sphere {
        centre: Vector3::from(BALL.0),
        radius: BALL.1,
    }];
    w
}

/// (46) by hand: (47) `1/(q² − q_lim²)²`, (50) over the paper's pairs with sphere radii `l_i`
/// (half lengths), and the obstacle term `Σ w / clearance²`.
fn q211_by_hand(w: &aiauv_control::BarrierWeights, q: &[f64]) -> Vec<f64> {
    let c = centres(q);
    let gc: f64 = [(1, 5), (1, 7), (1, 9), (3, 7), (3, 9), (5, 9)]
        .iter()
        .map(|&(a, b)| {
            let (i, j) = (a - 1, b - 1);
            let rho = 0.5 * (PAPER_LINK_LENGTHS[i] + PAPER_LINK_LENGTHS[j]);
            let m = (c[j] - c[i]).norm_squared() - rho * rho;
            1.0 / (m * m)
        })
        .sum();
    let (p, r) = base();
    let go: f64 = [2, 4, 6, 8]
        .iter()
        .map(|&j| {
            let clear = (p + r * c[j] - Vector3::from(BALL.0)).norm()
                - 0.5 * PAPER_LINK_LENGTHS[j]
                - BALL.1;
            1.5 / (clear * clear)
        })
        .sum();
    (0..8)
        .map(|i| {
            let m = q[i] * q[i] - w.model.q_lim[i] * w.model.q_lim[i];
            w.model.alpha[i]
                + w.model.beta_l[i] / (m * m)
                + w.model.beta_c[i] * gc
                + w.model.obstacles.beta_o[i] * go
        })
        .collect()
}

/// A state `x = (q̃, q̇)` whose joints are anywhere in ±π/2 or close to the pole `q_lim` of
/// (47), on either side of zero (distance to the pole down to 1e-2 rad: `g^l` up to ~1e4).
fn state() -> impl Strategy<Value = Vec<f64>> {
    let q_lim = fixtures::Q_LIM;
    let joint = prop_oneof![
        3 => -1.5..1.5f64,
        1 => (-2.0..-1.0f64).prop_map(move |e| -q_lim + 10f64.powf(e)),
        1 => (-2.0..-1.0f64).prop_map(move |e| q_lim - 10f64.powf(e)),
        1 => Just(std::f64::consts::FRAC_PI_2),
    ];
    (
        prop::collection::vec(joint, 8),
        prop::collection::vec(-2.0..2.0f64, 8),
    )
        .prop_map(|(q, qd)| {
            let mut x: Vec<f64> = q
                .iter()
                .zip(fixtures::Q_DESIRED)
                .map(|(a, d)| a - d)
                .collect();
            x.extend(qd);
            x
        })
}

/// The configuration must keep the link spheres and the ball apart (where (46) is defined).
fn defined(w: &aiauv_control::BarrierWeights, x: &[f64]) -> bool {
    let q: Vec<f64> = (0..8).map(|i| x[i] + w.q_d[i]).collect();
    let c = centres(&q);
    let pairs_apart =
        [(1, 5), (1, 7), (1, 9), (3, 7), (3, 9), (5, 9)]
            .iter()
            .all(|&(a, b): &(usize, usize)| {
                let rho = 0.5 * (PAPER_LINK_LENGTHS[a - 1] + PAPER_LINK_LENGTHS[b - 1]);
                (c[b - 1] - c[a - 1]).norm() > rho + 0.02
            });
    let (p, r) = base();
    let ball_apart = [2usize, 4, 6, 8].iter().all(|&j| {
        (p + r * c[j] - Vector3::from(BALL.0)).norm() > 0.5 * PAPER_LINK_LENGTHS[j] + BALL.1 + 0.02
    });
    pairs_apart && ball_apart
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// `Q2` of the weights is (46) with every term present and scaled by its own β, and the other
    /// blocks are the constants. Measured: relative 4e-16; tolerance 1e-13.
    #[test]
    fn composed_weights_are_eq46_term_by_term(x in state()) {
        let w = weights();
        prop_assume!(defined(&w, &x));
        let mut out = WeightBlocks::zeros(8);
        let mut cache = w.new_cache();
        w.eval(&x, &mut out, &mut cache);
        let q: Vec<f64> = (0..8).map(|i| x[i] + w.q_d[i]).collect();
        let want = q211_by_hand(&w, &q);
        for i in 0..8 {
            let rel = (out.q2.q11[i] - want[i]).abs() / want[i];
            prop_assert!(rel < 1e-13, "Q211_{}: {} vs {} ({rel:e})", i + 1, out.q2.q11[i], want[i]);
            prop_assert_eq!(out.q2.q12[i], w.model.q212[i]);
            prop_assert_eq!(out.q2.q22[i], w.model.q222[i]);
            prop_assert_eq!(out.q1.q11[i], 1.0);
            prop_assert_eq!(out.q1.q22[i], 1.0);
        }
    }

    /// The pull-back of the composed weights (all three barriers, every β ≠ 0, distinct
    /// cotangents per joint) against fourth-order central differences of `Σ_k c_k Q211_k(x)`,
    /// with a step proportional to the distance to the nearest pole. Measured: relative 2e-9;
    /// tolerance 1e-7. The velocity half of the gradient is exactly zero.
    #[test]
    fn composed_weights_pullback_matches_finite_differences(
        x in state(),
        cot in prop::collection::vec(0.1..2.0f64, 8),
    ) {
        let w = weights();
        prop_assume!(defined(&w, &x));
        let mut out = WeightBlocks::zeros(8);
        let mut cache = w.new_cache();
        w.eval(&x, &mut out, &mut cache);
        let mut c = WeightBlocks::zeros(8);
        c.q2.q11.copy_from_slice(&cot);
        let mut grad = vec![0.0; 16];
        w.pullback(&cache, &c, &mut grad);
        let f = |z: &[f64]| {
            let mut o = WeightBlocks::zeros(8);
            let mut cc = w.new_cache();
            w.eval(z, &mut o, &mut cc);
            (0..8).map(|k| cot[k] * o.q2.q11[k]).sum::<f64>()
        };
        for j in 0..8 {
            let q = x[j] + w.q_d[j];
            let h = 1e-3 * (w.model.q_lim[j] - q.abs()).min(0.1);
            let at = |e: f64| {
                let mut z = x.clone();
                z[j] += e;
                f(&z)
            };
            let fd = (-at(2.0 * h) + 8.0 * at(h) - 8.0 * at(-h) + at(-2.0 * h)) / (12.0 * h);
            let rel = (fd - grad[j]).abs() / (1.0 + fd.abs());
            prop_assert!(rel < 1e-7, "x[{j}]: {fd} vs {} ({rel:e})", grad[j]);
        }
        prop_assert!(grad[8..].iter().all(|g| *g == 0.0));
    }
}

/// The same numbers bit for bit.
fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// `eval_values` writes the weights of `eval` bit for bit, with the pose and `q` of the state
    /// in the cache; the margins that reuse that pose are those computed from scratch, bit for
    /// bit, at the cache's configuration and at another one (where the pose is evaluated).
    #[test]
    fn values_only_weights_and_reused_kinematics_are_bit_identical(x in state(), y in state()) {
        let w = weights();
        prop_assume!(defined(&w, &x) && defined(&w, &y));
        let (mut full, mut values) = (WeightBlocks::zeros(8), WeightBlocks::zeros(8));
        let (mut c_full, mut c_values) = (w.new_cache(), w.new_cache());
        w.eval(&x, &mut full, &mut c_full);
        w.eval_values(&x, &mut values, &mut c_values);
        for (a, b) in [(&full.q1, &values.q1), (&full.q2, &values.q2)] {
            prop_assert_eq!(bits(&a.q11), bits(&b.q11));
            prop_assert_eq!(bits(&a.q12), bits(&b.q12));
            prop_assert_eq!(bits(&a.q22), bits(&b.q22));
        }
        prop_assert_eq!(bits(&c_full.q), bits(&c_values.q));
        prop_assert_eq!(&c_full.pose, &c_values.pose);
        prop_assert_eq!(c_full.gc.to_bits(), c_values.gc.to_bits());
        prop_assert_eq!(c_full.go.to_bits(), c_values.go.to_bits());
        let (mut scratch, mut reused) = (MarginValues::new(&w), MarginValues::new(&w));
        let mut q = vec![0.0; 8];
        let mut pose = w.model.chain.new_pose();
        let mut clear = vec![0.0; w.model.collision.pairs().len()];
        for z in [&x, &y] {
            scratch.compute(&w, &z[..8]);
            reused.compute_reusing(&w, &z[..8], &c_values);
            prop_assert_eq!(bits(&scratch.pair_pole), bits(&reused.pair_pole));
            prop_assert_eq!(bits(&scratch.pair_clearance), bits(&reused.pair_clearance));
            prop_assert_eq!(bits(&scratch.obstacle_clearance), bits(&reused.obstacle_clearance));
            prop_assert_eq!(scratch.pose(), reused.pose());
            MarginValues::pair_clearances_reusing(&w, &z[..8], &c_values, (&mut q, &mut pose), &mut clear);
            prop_assert_eq!(bits(&scratch.pair_clearance), bits(&clear));
        }
    }
}

/// The weights' Model/Data split: copies share one model; what a call sets (`q_d`, the world)
/// and each copy's cache are its own; changing a shared model copies it first.
#[test]
fn copies_share_the_model_and_keep_what_each_call_sets() {
    let w = weights();
    let mut other = w.clone();
    assert!(std::sync::Arc::ptr_eq(&w.model, &other.model));
    let x: Vec<f64> = (0..16).map(|i| 0.05 * (i as f64 - 7.0)).collect();
    let eval = |w: &aiauv_control::BarrierWeights| {
        let (mut out, mut c) = (WeightBlocks::zeros(8), w.new_cache());
        w.eval(&x, &mut out, &mut c);
        (out.q2.q11.clone(), c.go)
    };
    let (before, alpha0) = (eval(&w), w.model.alpha[0]);
    other.q_d[2] += 0.1;
    other.context.base_p.x += 0.2;
    assert!(std::sync::Arc::ptr_eq(&w.model, &other.model));
    let moved = eval(&other);
    assert_ne!(
        moved.0, before.0,
        "the copy's q_d and base move its weights"
    );
    assert_ne!(
        moved.1, before.1,
        "the copy's world moves its obstacle barrier"
    );
    assert_eq!(eval(&w), before, "the original's call data are its own");
    other.model_mut().alpha[0] += 1.0;
    assert!(!std::sync::Arc::ptr_eq(&w.model, &other.model));
    assert_eq!(w.model.alpha[0], alpha0);
    // α_0 is the first term of Q211_0's sum: one more, up to the sum's rounding.
    let changed = eval(&other).0[0] - moved.0[0];
    assert!(
        (changed - 1.0).abs() < 1e-12,
        "the copy evaluates its changed model: {changed}"
    );
    // A model nobody else holds is changed in place.
    let unshared = std::sync::Arc::as_ptr(&other.model);
    other.model_mut().alpha[1] += 1.0;
    assert_eq!(std::sync::Arc::as_ptr(&other.model), unshared);
    assert_eq!(
        eval(&w),
        before,
        "changing the copy's model leaves the original's"
    );
}

/// The controller's calls set `q_d` and the world, never the model: after its calls it still
/// shares the model of the weights it was built from (a change of the model on the call's path
/// would copy it there).
#[test]
fn the_controllers_calls_leave_the_model_shared() {
    let cfg = fixtures::paper_double_integrator(1e-3);
    let kept = cfg.weights.clone();
    let mut c = aiauv_control::Controller::new(cfg, &[]).unwrap();
    let (q, qdot) = ([0.5; 8], [0.0; 8]);
    for k in 0..5 {
        c.update(
            k as f64 * 1e-3,
            &aiauv_control::Measurement::joints(&q, &qdot),
        )
        .unwrap();
    }
    assert!(std::sync::Arc::ptr_eq(&kept.model, &c.weights().model));
}

/// A cache made before the obstacle-checked links changed is resized by the evaluation, and
/// gives bit for bit what a fresh cache gives.
#[test]
fn a_cache_follows_a_change_of_the_checked_links() {
    let mut w = weights();
    let mut stale = w.new_cache();
    w.model_mut().obstacles.links = vec![1, 2, 4, 6, 8];
    let x: Vec<f64> = (0..16).map(|i| 0.03 * (i as f64 - 6.0)).collect();
    let (mut out, mut fresh_out) = (WeightBlocks::zeros(8), WeightBlocks::zeros(8));
    let mut fresh = w.new_cache();
    w.eval(&x, &mut out, &mut stale);
    w.eval(&x, &mut fresh_out, &mut fresh);
    assert_eq!(stale.cores.len(), 5);
    assert_eq!(stale.go.to_bits(), fresh.go.to_bits());
    assert_eq!(out.q2.q11, fresh_out.q2.q11);
}
