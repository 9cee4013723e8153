//! Kinematics (48)–(49) and the barrier functions (47), (50) against independent computations.

use aiauv_model::{Chain, JointAxis, SelfCollision, joint_limit, joint_limit_derivative};
use nalgebra::{Matrix4, Vector4};
use proptest::prelude::*;

/// Eq. (49) literally: the centre of link j in the frame at the centre of link i, from
/// homogeneous transforms (an implementation independent of `Chain::pose_into`).
fn d_ij_homogeneous(chain: &Chain, q: &[f64], i: usize, j: usize) -> f64 {
    let l: Vec<f64> = chain.lengths().iter().map(|v| 0.5 * v).collect();
    let t = |k: usize, trans: f64| {
        let r = chain.axes()[k].rotation(q[k]);
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        m[(0, 3)] = trans;
        m
    };
    // From the centre of link i to the frame of link i+1: translate l_i, then rotate q_i.
    let mut m = t(i, l[i]);
    for k in i + 1..j {
        m *= t(k, 2.0 * l[k]);
    }
    let p = m * Vector4::new(l[j], 0.0, 0.0, 1.0);
    p.dot(&p) - 1.0
}

/// Central differences of g^c with respect to each joint angle.
fn fd_gradient(chain: &Chain, c: &SelfCollision, q: &[f64]) -> Vec<f64> {
    let h = 1e-6;
    let mut pose = chain.new_pose();
    (0..q.len())
        .map(|k| {
            let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
            qp[k] += h;
            qm[k] -= h;
            chain.pose_into(&qp, &mut pose);
            let gp = c.value_grad(&pose, None);
            chain.pose_into(&qm, &mut pose);
            (gp - c.value_grad(&pose, None)) / (2.0 * h)
        })
        .collect()
}

fn random_q(seed: u64, n: usize, amp: f64) -> Vec<f64> {
    let mut s = seed | 1;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            amp * ((s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
        })
        .collect()
}

/// A joint angle within ±`amp`, or exactly at ±π/2 or 0 (when within `amp`).
fn joint_angle(amp: f64) -> impl Strategy<Value = f64> {
    use std::f64::consts::FRAC_PI_2;
    let edge = if amp >= FRAC_PI_2 { FRAC_PI_2 } else { 0.0 };
    prop_oneof![
        1 => Just(edge),
        1 => Just(-edge),
        1 => Just(0.0),
        6 => -amp..amp,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    #[test]
    fn squared_distances_match_eq49(q in prop::collection::vec(joint_angle(1.6), 8)) {
        let chain = Chain::paper();
        let mut pose = chain.new_pose();
        chain.pose_into(&q, &mut pose);
        let c = SelfCollision::new(&chain, &SelfCollision::PAPER_PAIRS).unwrap();
        let mut m = [0.0; 6];
        c.margins(&pose, &mut m);
        for (k, p) in c.pairs().iter().enumerate() {
            let d = d_ij_homogeneous(&chain, &q, p.i, p.j);
            prop_assert!((m[k] + c.radius_sq()[k] - d).abs() < 1e-12, "pair {:?}", p);
        }
    }

    /// Measured over 2000 cases: relative 5.5e-9 (central differences, step 1e-6); tolerance 1e-7.
    /// The value against (50) summed from (49): relative 2.3e-15, tolerance 1e-14; each pair's
    /// `∂d_ij/∂q` against central differences of (49): 4.2e-9, tolerance 1e-8.
    #[test]
    fn collision_gradient_matches_finite_difference(q in prop::collection::vec(joint_angle(1.2), 8)) {
        let chain = Chain::paper();
        // Keep away from the poles so the finite difference is meaningful.
        let c = SelfCollision::new(&chain, &SelfCollision::PAPER_PAIRS).unwrap();
        let mut pose = chain.new_pose();
        chain.pose_into(&q, &mut pose);
        let mut m = [0.0; 6];
        c.margins(&pose, &mut m);
        prop_assume!(m.iter().all(|v| *v > 0.02));
        let mut grad = [0.0; 8];
        let g = c.value_grad(&pose, Some(&mut grad));
        prop_assert!((g - c.value_grad(&pose, None)).abs() <= 1e-12 * g);
        // (50) summed from the homogeneous transforms of (49), independent of the pose.
        let g50: f64 = c
            .pairs()
            .iter()
            .zip(c.radius_sq())
            .map(|(p, r2)| (d_ij_homogeneous(&chain, &q, p.i, p.j) - r2).powi(-2))
            .sum();
        prop_assert!((g - g50).abs() <= 1e-14 * g50, "g^c {} against (50) {}", g, g50);
        // Each pair's ∂d_ij/∂q against central differences of (49).
        for (k, p) in c.pairs().iter().enumerate() {
            let mut dd = [0.0; 8];
            c.add_distance_gradient(&pose, k, 1.0, &mut dd);
            for (j, d) in dd.iter().enumerate() {
                let h = 1e-6;
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += h;
                qm[j] -= h;
                let fd = (d_ij_homogeneous(&chain, &qp, p.i, p.j)
                    - d_ij_homogeneous(&chain, &qm, p.i, p.j)) / (2.0 * h);
                prop_assert!((fd - d).abs() < 1e-8, "pair {:?}, joint {}: {} vs {}", p, j + 1, fd, d);
            }
        }
        for (k, fd) in fd_gradient(&chain, &c, &q).into_iter().enumerate() {
            prop_assert!((fd - grad[k]).abs() < 1e-7 * (1.0 + fd.abs()), "joint {}: {} vs {}", k + 1, fd, grad[k]);
        }
    }

    /// (47) is `1/(q² − q_lim²)²` and its derivative `−4q/(q² − q_lim²)³`, against a central
    /// difference with a step proportional to the distance to the pole (down to 1e-3 rad: values
    /// up to 1e5). Measured over 2000 cases: closed form exact to 2e-16, difference 4e-10;
    /// tolerances 1e-14 and 1e-8.
    #[test]
    fn joint_limit_derivative_matches_finite_difference(
        lim in 1.65f64..2.0,
        q in prop_oneof![
            3 => -1.6f64..1.6,
            1 => (-3.0..-1.0f64).prop_map(|e| 1.0 - 10f64.powf(e)),
            1 => (-3.0..-1.0f64).prop_map(|e| -1.0 + 10f64.powf(e)),
        ],
    ) {
        // Near the pole: q as a fraction of lim.
        let q = if q.abs() > 0.9 && q.abs() < 1.0 { q * lim } else { q };
        let m = q * q - lim * lim;
        prop_assert!((joint_limit(q, lim) - 1.0 / (m * m)).abs() <= 1e-14 / (m * m));
        let h = 1e-4 * (lim - q.abs()).min(0.1);
        let f = |x: f64| joint_limit(x, lim);
        let fd = (-f(q + 2.0 * h) + 8.0 * f(q + h) - 8.0 * f(q - h) + f(q - 2.0 * h)) / (12.0 * h);
        let an = joint_limit_derivative(q, lim);
        prop_assert!((an - (-4.0 * q / (m * m * m))).abs() <= 1e-14 * an.abs().max(1e-300));
        prop_assert!((fd - an).abs() < 3e-8 * (1.0 + an.abs()), "{fd} vs {an}");
    }
}

#[test]
fn straight_chain_geometry() {
    let chain = Chain::paper();
    let mut pose = chain.new_pose();
    chain.pose_into(&[0.0; 8], &mut pose);
    // Centres along x at the cumulative lengths plus half the link.
    let mut s = 0.0;
    for (i, l) in chain.lengths().iter().enumerate() {
        assert!((pose.centres[i] - nalgebra::Vector3::new(s + 0.5 * l, 0.0, 0.0)).norm() < 1e-15);
        s += l;
    }
    // Joint 1 about z by 90°: link 2 points along +y.
    let mut q = [0.0; 8];
    q[0] = std::f64::consts::FRAC_PI_2;
    chain.pose_into(&q, &mut pose);
    assert!((pose.rotations[1].column(0) - nalgebra::Vector3::y()).norm() < 1e-15);
    // Joint 2 about y by 90°: link 3 points along -z (right-handed).
    let mut q = [0.0; 8];
    q[1] = std::f64::consts::FRAC_PI_2;
    chain.pose_into(&q, &mut pose);
    assert!((pose.rotations[2].column(0) + nalgebra::Vector3::z()).norm() < 1e-15);
}

#[test]
fn invalid_descriptions_are_refused() {
    assert!(Chain::new(vec![1.0], vec![]).is_err());
    assert!(Chain::new(vec![1.0, 0.0], vec![JointAxis::Y]).is_err());
    assert!(Chain::new(vec![1.0, 1.0], vec![]).is_err());
    assert!(
        JointAxis::parse("vehicle.joint_axes[0]", "x")
            .unwrap_err()
            .to_string()
            .contains("\"x\"")
    );
    let chain = Chain::paper();
    for pair in [(0, 3), (1, 10), (4, 4)] {
        let e = SelfCollision::new(&chain, &[pair]).unwrap_err();
        assert!(e.to_string().contains("1..=9"), "{e}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]

    /// Capsule links: the squared core distance of each pair against brute-force sampling of the
    /// two axis segments, and the gradient of g^c against central differences.
    #[test]
    fn capsule_collision_matches_sampling_and_finite_differences(seed in any::<u64>()) {
        use aiauv_model::LinkShape;
        let chain = Chain::paper();
        let radii = [0.085; 9];
        let c = SelfCollision::with_shape(&chain, &SelfCollision::PAPER_PAIRS, LinkShape::Capsule, &radii).unwrap();
        let q = random_q(seed, 8, 1.2);
        let mut pose = chain.new_pose();
        chain.pose_into(&q, &mut pose);
        let mut m = [0.0; 6];
        c.margins(&pose, &mut m);
        for (k, p) in c.pairs().iter().enumerate() {
            let seg = |j: usize, t: f64| pose.origins[j] + pose.rotations[j].column(0) * (chain.lengths()[j] * t);
            let mut best = f64::INFINITY;
            for a in 0..=300 {
                for b in 0..=300 {
                    best = best.min((seg(p.j, b as f64 / 300.0) - seg(p.i, a as f64 / 300.0)).norm_squared());
                }
            }
            let d = m[k] + c.radius_sq()[k];
            prop_assert!(d <= best + 1e-12 && best - d < 5e-5, "pair {:?}: {} vs sampled {}", p, d, best);
        }
        prop_assume!(m.iter().all(|v| *v > 0.01));
        let mut grad = [0.0; 8];
        c.value_grad(&pose, Some(&mut grad));
        for (k, fd) in fd_gradient(&chain, &c, &q).into_iter().enumerate() {
            prop_assert!((fd - grad[k]).abs() < 1e-5 * (1.0 + fd.abs()), "joint {}: {} vs {}", k + 1, fd, grad[k]);
        }
    }
}

/// Capsules are less conservative than the paper's spheres for the long links.
#[test]
fn capsules_are_less_conservative_than_spheres() {
    use aiauv_model::LinkShape;
    let chain = Chain::paper();
    let s = SelfCollision::new(&chain, &SelfCollision::PAPER_PAIRS).unwrap();
    let c = SelfCollision::with_shape(
        &chain,
        &SelfCollision::PAPER_PAIRS,
        LinkShape::Capsule,
        &[0.085; 9],
    )
    .unwrap();
    let mut pose = chain.new_pose();
    chain.pose_into(&[1.2, 0.3, 1.2, 0.3, 1.2, 0.3, 1.2, 0.3], &mut pose);
    let (mut cs, mut cc) = ([0.0; 6], [0.0; 6]);
    s.clearances(&pose, &mut cs);
    c.clearances(&pose, &mut cc);
    assert!(cs.iter().zip(&cc).all(|(a, b)| b > a), "{cs:?} vs {cc:?}");
    assert!(SelfCollision::with_shape(&chain, &[(1, 5)], LinkShape::Capsule, &[0.085; 3]).is_err());
}

/// Pairs are given 1-based and stored 0-based, each in increasing order, with the sum of the
/// sphere radii (half lengths) of exactly the links it names; each margin and clearance measures
/// those two links (against link centres computed here from the paper's lengths and axes), on an
/// asymmetric list where a neighbouring link would give another value.
#[test]
fn collision_pairs_name_the_links_they_measure() {
    let chain = Chain::paper();
    let pairs = [(1, 5), (9, 2), (4, 6), (3, 8)];
    let c = SelfCollision::new(&chain, &pairs).unwrap();
    let got: Vec<(usize, usize)> = c.pairs().iter().map(|p| (p.i, p.j)).collect();
    assert_eq!(got, vec![(0, 4), (1, 8), (3, 5), (2, 7)]);
    let l = aiauv_model::PAPER_LINK_LENGTHS;
    for (k, &(a, b)) in [(1usize, 5usize), (2, 9), (4, 6), (3, 8)]
        .iter()
        .enumerate()
    {
        let rho = 0.5 * (l[a - 1] + l[b - 1]);
        assert_eq!(c.radius_sq()[k], rho * rho, "pair {a}-{b}");
    }
    let q = [0.4, -0.9, 1.2, 0.3, -0.5, 1.1, -0.2, 0.7];
    // Centres by hand: origin_{i+1} = origin_i + R_i (L_i, 0, 0), R_{i+1} = R_i Rot(q_i).
    let (mut o, mut r) = (nalgebra::Vector3::zeros(), nalgebra::Matrix3::identity());
    let mut centres = Vec::new();
    for i in 0..9 {
        centres.push(o + r * nalgebra::Vector3::new(0.5 * l[i], 0.0, 0.0));
        if i < 8 {
            o += r * nalgebra::Vector3::new(l[i], 0.0, 0.0);
            r *= chain.axes()[i].rotation(q[i]);
        }
    }
    let mut pose = chain.new_pose();
    chain.pose_into(&q, &mut pose);
    let (mut m, mut cl) = ([0.0; 4], [0.0; 4]);
    c.margins(&pose, &mut m);
    c.clearances(&pose, &mut cl);
    for (k, &(a, b)) in [(1usize, 5usize), (2, 9), (4, 6), (3, 8)]
        .iter()
        .enumerate()
    {
        let d = (centres[b - 1] - centres[a - 1]).norm();
        let rho = 0.5 * (l[a - 1] + l[b - 1]);
        assert!((m[k] - (d * d - rho * rho)).abs() < 1e-14, "margin {a}-{b}");
        assert!((cl[k] - (d - rho)).abs() < 1e-14, "clearance {a}-{b}");
    }
    // Refused: link 0, link 10, a link paired with itself.
    for bad in [(0, 3), (2, 10), (4, 4)] {
        assert!(SelfCollision::new(&chain, &[bad]).is_err(), "{bad:?}");
    }
}
