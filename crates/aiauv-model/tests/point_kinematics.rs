//! Velocity and acceleration of a point fixed on a link (what second-order barrier conditions
//! need) against finite differences of the forward kinematics (48).

use aiauv_model::Chain;
use nalgebra::Vector3;

/// The point with coordinates `r` in link `j`'s frame, in the base frame, at `q`.
fn point(chain: &Chain, q: &[f64], j: usize, r: &Vector3<f64>) -> Vector3<f64> {
    let mut pose = chain.new_pose();
    chain.pose_into(q, &mut pose);
    pose.origins[j] + pose.rotations[j] * r
}

#[test]
fn point_velocity_and_bias_match_finite_differences() {
    let chain = Chain::paper();
    let n = chain.joints();
    let mut pose = chain.new_pose();
    let mut worst = [0.0_f64; 3];
    for s in 0..40 {
        let f = |i: usize, a: f64| ((s * 7 + i * 3) as f64 * a).sin();
        let q: Vec<f64> = (0..n).map(|i| 1.2 * f(i, 0.71)).collect();
        let qdot: Vec<f64> = (0..n).map(|i| 0.8 * f(i, 1.37)).collect();
        let j = 1 + s % (chain.links() - 1);
        let r = Vector3::new(
            0.3 * chain.lengths()[j] * (1.0 + f(0, 2.1)),
            0.05 * f(1, 0.3),
            0.04,
        );
        chain.pose_into(&q, &mut pose);
        let p = pose.origins[j] + pose.rotations[j] * r;
        let along = |h: f64| {
            let qh: Vec<f64> = (0..n).map(|i| q[i] + h * qdot[i]).collect();
            point(&chain, &qh, j, &r)
        };
        // Central differences along q(t) = q + t q̇ (q̈ = 0), Richardson-extrapolated from h and
        // h/2: truncation O(h⁴), rounding ~ε/h² for the second difference.
        let d = |h: f64| {
            let (pp, pm) = (along(h), along(-h));
            ((pp - pm) / (2.0 * h), (pp - 2.0 * p + pm) / (h * h))
        };
        let ((v1, a1), (v2, a2)) = (d(4e-3), d(2e-3));
        let (v_fd, a_fd) = ((4.0 * v2 - v1) / 3.0, (4.0 * a2 - a1) / 3.0);
        let v = pose.point_velocity(j, &p, &qdot);
        let a = pose.point_bias(j, &p, &qdot);
        worst[0] = worst[0].max((v - v_fd).norm());
        worst[1] = worst[1].max((a - a_fd).norm());
        // The Jacobian columns, one joint at a time.
        for k in 0..n {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            let col = pose.point_jacobian_column(j, &p, k);
            assert!((col - pose.point_velocity(j, &p, &e)).norm() < 1e-15);
            let qh = |hh: f64| {
                let mut z = q.clone();
                z[k] += hh;
                point(&chain, &z, j, &r)
            };
            let fd = (qh(1e-6) - qh(-1e-6)) / 2e-6;
            worst[2] = worst[2].max((col - fd).norm());
        }
    }
    eprintln!("worst {worst:?}");
    // Measured: velocity 3.3e-7, bias 6.8e-7 (the h² truncation at h = 1e-3), Jacobian 1.4e-10.
    assert!(
        worst[0] < 3e-6 && worst[1] < 7e-6 && worst[2] < 2e-9,
        "{worst:?}"
    );
}

/// The forward kinematics against the frames composed by hand with full 3×3 rotation products:
/// the same numbers (an exact zero may differ in sign only).
#[test]
fn pose_matches_full_rotation_products() {
    use aiauv_model::JointAxis;
    use nalgebra::Matrix3;
    let chain = Chain::paper();
    let n = chain.joints();
    let mut pose = chain.new_pose();
    for s in 0..50 {
        let mut q: Vec<f64> = (0..n)
            .map(|i| 1.5 * ((s * 5 + i * 11) as f64 * 0.37).sin())
            .collect();
        if s % 5 == 0 {
            q[s % n] = 0.0;
        }
        chain.pose_into(&q, &mut pose);
        let (mut o, mut r) = (Vector3::zeros(), Matrix3::identity());
        for i in 0..chain.links() {
            assert_eq!(pose.origins[i], o, "origin {i} at {q:?}");
            assert_eq!(pose.rotations[i], r, "rotation {i} at {q:?}");
            if i < n {
                let axis = chain.axes()[i];
                let unit = match axis {
                    JointAxis::Y => Vector3::y(),
                    JointAxis::Z => Vector3::z(),
                };
                assert_eq!(pose.joint_axes[i], r * unit, "axis {i} at {q:?}");
                o += r.column(0).into_owned() * chain.lengths()[i];
                r *= axis.rotation(q[i]);
            }
        }
    }
}
