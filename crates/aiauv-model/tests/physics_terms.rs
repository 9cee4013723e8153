//! Every physical term of (37) against a truth computed here, independently of the recursions:
//! the link inertias (rigid cylinder and the added-mass matrix of MODEL.md, entry by entry), the
//! restoring forces (a finite difference of the potential energy, and a per-link sum over hand
//! forward kinematics), and the thrust term of the feedback linearisation (41) (dense linear
//! algebra). States are random and bent, with the edges (joints at ±π/2, zero velocities) among
//! them.

use aiauv_model::dynamics::{link_added_mass, link_rigid_inertia, quat_to_matrix};
use aiauv_model::{Dynamics, FeedbackLinearisation, JointAxis, Link, Vehicle};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

// ---------------------------------------------------------------------------------------------
// Strategies

/// A joint angle: the physical limits ±π/2 themselves, zero, or anything in between.
fn joint_angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(FRAC_PI_2),
        1 => Just(-FRAC_PI_2),
        1 => Just(0.0),
        6 => -FRAC_PI_2..FRAC_PI_2,
    ]
}

/// A unit quaternion (scalar first), from four components of a box (the near-zero ones refused).
fn unit_quaternion() -> impl Strategy<Value = [f64; 4]> {
    prop::array::uniform4(-1.0..1.0f64)
        .prop_filter("away from zero", |q| {
            q.iter().map(|v| v * v).sum::<f64>() > 0.01
        })
        .prop_map(|q| aiauv_model::quaternion::normalised(&q))
}

/// A generalised velocity: zero, or random (up to 1 m/s, 1 rad/s).
fn velocity(dof: usize) -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        1 => Just(vec![0.0; dof]),
        4 => prop::collection::vec(-1.0..1.0f64, dof),
    ]
}

// ---------------------------------------------------------------------------------------------
// Hand truths

/// `[c]×`.
fn skew(c: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -c.z, c.y, c.z, 0.0, -c.x, -c.y, c.x, 0.0)
}

/// The rigid-body inertia of a uniform solid cylinder (axis x, radius r, length L, mass m) about
/// the link frame origin, for twists `(v, ω)` at the origin: momentum `m (v + ω × c)`, angular
/// momentum about the origin `I_o ω + m c × v`.
fn cylinder_inertia(l: &Link) -> Matrix6<f64> {
    let (m, r, len) = (l.mass, l.radius, l.length);
    let ic = Matrix3::from_diagonal(&Vector3::new(
        m * r * r / 2.0,
        m * (3.0 * r * r + len * len) / 12.0,
        m * (3.0 * r * r + len * len) / 12.0,
    ));
    let c = l.cg;
    // Parallel axis: I_o = I_c + m (|c|² I − c cᵀ).
    let io = ic + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&c) * m));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(skew(&c) * m));
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&io);
    out
}

/// MODEL.md's strip-theory added-mass matrix, typed in row by row.
fn model_md_added_mass(len: f64, radius: f64, rho: f64, ca: f64, alpha: f64) -> Matrix6<f64> {
    let (l, l2, l3) = (len, len * len, len * len * len);
    #[rustfmt::skip]
    let m = Matrix6::new(
        alpha * l, 0.0,       0.0,        0.0, 0.0,        0.0,
        0.0,       l,         0.0,        0.0, 0.0,        l2 / 2.0,
        0.0,       0.0,       l,          0.0, -l2 / 2.0,  0.0,
        0.0,       0.0,       0.0,        0.0, 0.0,        0.0,
        0.0,       0.0,       -l2 / 2.0,  0.0, l3 / 3.0,   0.0,
        0.0,       l2 / 2.0,  0.0,        0.0, 0.0,        l3 / 3.0,
    );
    m * (rho * PI * radius * radius * ca)
}

/// Rotation by `a` about a joint axis, written out here.
fn rot(axis: JointAxis, a: f64) -> Matrix3<f64> {
    let (s, c) = (a.sin(), a.cos());
    match axis {
        JointAxis::Z => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        JointAxis::Y => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
    }
}

/// Absolute frames `(p_i, R_i)` of every link: `R_{i+1} = R_i Rot(q_i)`,
/// `p_{i+1} = p_i + R_i (L_i, 0, 0)` (MODEL.md, the paper's (48)).
fn frames(
    v: &Vehicle,
    p: Vector3<f64>,
    r: Matrix3<f64>,
    q: &[f64],
) -> Vec<(Vector3<f64>, Matrix3<f64>)> {
    let mut out = vec![(p, r)];
    for i in 0..v.axes.len() {
        let (pi, ri) = out[i];
        out.push((
            pi + ri * Vector3::new(v.links[i].length, 0.0, 0.0),
            ri * rot(v.axes[i], q[i]),
        ));
    }
    out
}

/// Potential energy of weight and buoyancy, z up, gravity along −z: `Σ g (m_i z_G,i − ρ V_i z_B,i)`.
fn potential(v: &Vehicle, p: Vector3<f64>, r: Matrix3<f64>, q: &[f64]) -> f64 {
    let h = v.hydro;
    frames(v, p, r, q)
        .iter()
        .zip(&v.links)
        .map(|((pi, ri), l)| {
            let zg = (pi + ri * l.cg).z;
            let zb = (pi + ri * l.cb).z;
            h.gravity * (l.mass * zg - h.rho * l.volume * zb)
        })
        .sum()
}

/// Rodrigues' formula for `exp([θ]×)`.
fn exp_so3(th: Vector3<f64>) -> Matrix3<f64> {
    let a = th.norm();
    if a == 0.0 {
        return Matrix3::identity();
    }
    let k = skew(&(th / a));
    Matrix3::identity() + k * a.sin() + k * k * (1.0 - a.cos())
}

/// `g(q, Q)` as the gradient of the potential with respect to the generalised coordinates: the
/// base moved by `p + R ε` and turned by `R exp([θ]×)` (the base twist is in the base frame),
/// the joints directly. Fourth-order central differences.
fn restoring_by_finite_differences(v: &Vehicle, r: Matrix3<f64>, q: &[f64]) -> Vec<f64> {
    let dof = 6 + q.len();
    let p0 = Vector3::new(0.3, -0.2, 1.5);
    let u = |k: usize, e: f64| -> f64 {
        let mut d = vec![0.0; dof];
        d[k] = e;
        let p = p0 + r * Vector3::new(d[0], d[1], d[2]);
        let rr = r * exp_so3(Vector3::new(d[3], d[4], d[5]));
        let qq: Vec<f64> = q.iter().zip(&d[6..]).map(|(a, b)| a + b).collect();
        potential(v, p, rr, &qq)
    };
    let h = 1e-3;
    (0..dof)
        .map(|k| (-u(k, 2.0 * h) + 8.0 * u(k, h) - 8.0 * u(k, -h) + u(k, -2.0 * h)) / (12.0 * h))
        .collect()
}

/// `g = Σ_i J_iᵀ [(B_i − W_i) e_i; (B_i r_b,i − W_i r_g,i) × e_i]`, `e_i = R_iᵀ e_down` with the
/// link's own absolute orientation `R_i` from [`frames`] (MODEL.md), `J_i` from the definition.
fn restoring_per_link(d: &mut Dynamics, r: Matrix3<f64>, q: &[f64]) -> DVector<f64> {
    let v = d.vehicle().clone();
    let h = v.hydro;
    let js = d.jacobians(q);
    let mut g = DVector::zeros(6 + q.len());
    for ((j, (_, ri)), l) in js
        .iter()
        .zip(frames(&v, Vector3::zeros(), r, q))
        .zip(&v.links)
    {
        let e = ri.transpose() * Vector3::new(0.0, 0.0, -1.0);
        let (w, b) = (l.mass * h.gravity, h.rho * l.volume * h.gravity);
        let f = e * (b - w);
        let t = (l.cb * b - l.cg * w).cross(&e);
        g += j.transpose() * DVector::from_column_slice(&[f.x, f.y, f.z, t.x, t.y, t.z]);
    }
    g
}

/// The paper's vehicle made not neutrally buoyant and with its centres of buoyancy off the axis,
/// so that weight and buoyancy act separately (forces on the base, not only moments).
fn unbalanced_vehicle() -> Vehicle {
    let mut v = Vehicle::paper(-0.0425);
    for (i, l) in v.links.iter_mut().enumerate() {
        l.volume *= 1.0 + 0.07 * (i as f64 - 4.0);
        l.cb = Vector3::new(0.4 * l.length, 0.01 * (i as f64 - 3.0), 0.005);
        l.cg.y = -0.003 * i as f64;
    }
    v.validate().unwrap();
    v
}

// ---------------------------------------------------------------------------------------------
// Link inertias

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The added mass of a link is MODEL.md's matrix entry by entry (the sway–yaw and heave–pitch
    /// couplings ±L²/2, the axial ratio α, the roll zero) for any length, radius, density and
    /// coefficients. Measured: exactly equal (the tolerance only allows for reordered products).
    #[test]
    fn added_mass_is_model_md_entry_by_entry(
        len in 0.05..3.0f64,
        radius in 0.01..0.3f64,
        rho in 900.0..1100.0f64,
        ca in 0.5..1.5f64,
        alpha in 0.05..1.0f64,
    ) {
        let l = Link { length: len, radius, mass: 1.0, volume: 1e-3, cg: Vector3::zeros(), cb: Vector3::zeros() };
        let got = link_added_mass(&l, rho, ca, alpha);
        let want = model_md_added_mass(len, radius, rho, ca, alpha);
        let scale = want.amax();
        for r in 0..6 {
            for c in 0..6 {
                prop_assert!(
                    (got[(r, c)] - want[(r, c)]).abs() <= 1e-14 * scale,
                    "entry ({r}, {c}): {} vs {}", got[(r, c)], want[(r, c)]
                );
            }
        }
    }
}

/// The paper's links: rigid inertia of the uniform cylinder about the back end (parallel axis,
/// `z_g = −r/2`), and `Dynamics`' link inertias equal that plus MODEL.md's added mass with
/// `C_a = 1`, `α = 0.2`, `ρ = 1000`. Measured: relative 1e-16.
#[test]
fn paper_link_inertias_are_cylinder_plus_strip_added_mass() {
    let v = Vehicle::paper(-0.0425);
    let d = Dynamics::new(v.clone()).unwrap();
    for (i, l) in v.links.iter().enumerate() {
        let rigid = cylinder_inertia(l);
        assert!(
            (link_rigid_inertia(l) - rigid).amax() <= 1e-14 * rigid.amax(),
            "rigid inertia of link {}",
            i + 1
        );
        let added = model_md_added_mass(l.length, 0.085, 1000.0, 1.0, 0.2);
        let total = rigid + added;
        let got = d.link_inertias()[i];
        assert!(
            (got - total).amax() <= 1e-14 * total.amax(),
            "link {}: {:.6}",
            i + 1,
            got - total
        );
    }
    // MODEL.md's totals: 74.9 kg transverse added mass against 81.3 kg dry.
    let transverse: f64 = v
        .links
        .iter()
        .map(|l| 1000.0 * PI * 0.085 * 0.085 * l.length)
        .sum();
    assert!((transverse - 74.9).abs() < 0.05, "{transverse}");
    // Without added mass the link inertias are the rigid ones; a scale multiplies both.
    let mut rigid_only = v.clone();
    rigid_only.effects.added_mass = false;
    let d = Dynamics::with_scales(rigid_only, 0.5, 1.0).unwrap();
    for (i, l) in v.links.iter().enumerate() {
        assert!((d.link_inertias()[i] - cylinder_inertia(l) * 0.5).amax() < 1e-14);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// At bent states, `M(q)` equals `Σ J_iᵀ (M_RB,i + M_A,i) J_i` with both inertias computed
    /// here. Measured: relative 6.4e-16; tolerance 3e-14.
    #[test]
    fn mass_matrix_at_bent_states_uses_the_closed_form_inertias(
        q in prop::collection::vec(joint_angle(), 8),
        quat in unit_quaternion(),
    ) {
        let v = Vehicle::paper(-0.0425);
        let mut d = Dynamics::new(v.clone()).unwrap();
        d.evaluate(&quat, &q, &[0.0; 14]);
        let m = DMatrix::from_row_slice(14, 14, d.m());
        let js = d.jacobians(&q);
        let mut want = DMatrix::zeros(14, 14);
        for (j, l) in js.iter().zip(&v.links) {
            let mi = cylinder_inertia(l) + model_md_added_mass(l.length, l.radius, 1000.0, 1.0, 0.2);
            want += j.transpose() * DMatrix::from_fn(6, 6, |r, c| mi[(r, c)]) * j;
        }
        let err = (&m - &want).amax() / want.amax();
        prop_assert!(err < 3e-14, "{err:e}");
    }
}

// ---------------------------------------------------------------------------------------------
// Gravity and buoyancy

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// `g(q, Q)` is the gradient of the potential energy of weight and buoyancy at random bent
    /// states and base attitudes, for the paper's (neutrally buoyant) vehicle and for one whose
    /// buoyancy and weight differ link by link. Every link feels gravity in its own absolute
    /// orientation: taking the base's for all of them moves the joint entries by newton-metres.
    /// Measured: 1.4e-11 of the largest entry (the difference formula's error, step 1e-3,
    /// fourth order); tolerance 1e-9.
    #[test]
    fn restoring_forces_are_the_gradient_of_the_potential(
        q in prop::collection::vec(joint_angle(), 8),
        quat in unit_quaternion(),
        zeta in velocity(14),
        unbalanced in any::<bool>(),
    ) {
        let v = if unbalanced { unbalanced_vehicle() } else { Vehicle::paper(-0.0425) };
        let mut d = Dynamics::new(v.clone()).unwrap();
        d.evaluate(&quat, &q, &zeta);
        let r = quat_to_matrix(&quat);
        let want = restoring_by_finite_differences(&v, r, &q);
        let scale = want.iter().fold(1.0f64, |a, b| a.max(b.abs()));
        for (k, (g, w)) in d.g().iter().zip(&want).enumerate() {
            prop_assert!((g - w).abs() < 1e-9 * scale, "entry {k}: {g} vs {w} (scale {scale})");
        }
        // The same through each link's Jacobian and hand-computed orientation. Measured 7e-16.
        let per_link = restoring_per_link(&mut d, r, &q);
        let err = (DVector::from_column_slice(d.g()) - per_link).amax();
        prop_assert!(err < 5e-14 * scale, "per link: {err:e}");
    }
}

/// A few poses by hand (paper vehicle, neutrally buoyant, `z_g = −r/2`): straight and rolled by
/// 90°, the restoring moment is `Σ m_i g r/2` about x and nothing else acts; level with joint 1
/// (about z) at 90°, every centre of gravity stays below its centre of buoyancy and nothing acts;
/// level with joint 2 (about y) at 90°, links 3–9 point down and joint 2 feels
/// `∂U/∂q_2 = −Σ_{i≥3} m_i g z_g` (their `z_g` offsets now horizontal).
#[test]
fn restoring_forces_in_hand_checked_poses() {
    let v = Vehicle::paper(-0.0425);
    let mut d = Dynamics::new(v.clone()).unwrap();
    let s = std::f64::consts::FRAC_1_SQRT_2;
    d.evaluate(&[s, s, 0.0, 0.0], &[0.0; 8], &[0.0; 14]);
    let moment = 81.3 * 9.81 * 0.0425;
    assert!((d.g()[3] - moment).abs() < 1e-12 * moment, "{}", d.g()[3]);
    assert!(
        d.g()
            .iter()
            .enumerate()
            .all(|(k, g)| k == 3 || g.abs() < 1e-12)
    );

    // Level vehicle with joint 1 at 90° (yaw of links 2–9): every centre of gravity stays level
    // with its centre of buoyancy below it, so nothing acts.
    let mut q = [0.0; 8];
    q[0] = FRAC_PI_2;
    d.evaluate(&[1.0, 0.0, 0.0, 0.0], &q, &[0.0; 14]);
    assert!(d.g().iter().all(|g| g.abs() < 1e-12), "{:?}", d.g());

    // Joint 2 at 90°: the offset (0, 0, z_g) of links 3–9 is turned to (z_g sin q₂, 0, z_g cos q₂),
    // so U = Σ m g z_g cos q₂ + const and ∂U/∂q₂ = −Σ m g z_g at q₂ = π/2.
    let mut q = [0.0; 8];
    q[1] = FRAC_PI_2;
    d.evaluate(&[1.0, 0.0, 0.0, 0.0], &q, &[0.0; 14]);
    let outer: f64 = v.links[2..].iter().map(|l| l.mass).sum();
    let want = -outer * 9.81 * (-0.0425);
    assert!(
        (d.g()[7] - want).abs() < 1e-12 * want.abs(),
        "{} vs {want}",
        d.g()[7]
    );
    let fd = restoring_by_finite_differences(&v, Matrix3::identity(), &q);
    assert!((fd[7] - want).abs() < 1e-9, "{} vs {want}", fd[7]);
}

// ---------------------------------------------------------------------------------------------
// Thrust in the feedback linearisation (41)

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// `τ_q = S (v − [0 I] M̂⁻¹ (B τ_thr − Ĉζ − D̂ζ − g))` of [`FeedbackLinearisation`] with
    /// thrust equals the formula in dense linear algebra, with `B` built here from the link
    /// Jacobians and MODEL.md's thruster table and `S = ((M̂⁻¹)_qq)⁻¹`, for the paper's estimates
    /// `M̂ = ½ M`, `D̂ = ½ D`. With exact estimates the plant then follows `q̈ = v` with the
    /// thrust applied. Measured: 4.5e-14 relative (torques) and 6.9e-13 (accelerations);
    /// tolerances 1e-12 and 2e-11.
    #[test]
    fn feedback_linearisation_with_thrust_matches_dense_reference(
        q in prop::collection::vec(joint_angle(), 8),
        quat in unit_quaternion(),
        zeta in velocity(14),
        v in prop::collection::vec(-3.0..3.0f64, 8),
        thrust in prop::collection::vec(-50.0..50.0f64, 7),
    ) {
        let vehicle = Vehicle::paper(-0.0425);
        let mut est = Dynamics::with_scales(vehicle.clone(), 0.5, 0.5).unwrap();
        est.evaluate(&quat, &q, &zeta);
        est.factorize().unwrap();
        let mut fl = FeedbackLinearisation::new(&est);
        let mut tau_q = vec![0.0; 8];
        fl.torques(&mut est, &v, &thrust, &mut tau_q);

        // B from MODEL.md's table: link, position, direction.
        let table: [(usize, [f64; 3], [f64; 3]); 7] = [
            (3, [0.237, 0.0, 0.0], [0.0, 0.0, 1.0]),
            (3, [0.347, 0.0, 0.0], [0.0, 1.0, 0.0]),
            (5, [0.278, -0.1, 0.0], [1.0, 0.0, 0.0]),
            (5, [0.278, 0.1, 0.0], [1.0, 0.0, 0.0]),
            (5, [0.488, 0.0, 0.0], [0.0, 0.0, 1.0]),
            (7, [0.237, 0.0, 0.0], [0.0, 1.0, 0.0]),
            (7, [0.347, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ];
        let js = est.jacobians(&q);
        let mut b = DMatrix::zeros(14, 7);
        for (k, (link, r, t)) in table.iter().enumerate() {
            let (r, t) = (Vector3::from(*r), Vector3::from(*t));
            let m = r.cross(&t);
            let w = DVector::from_column_slice(&[t.x, t.y, t.z, m.x, m.y, m.z]);
            b.set_column(k, &(js[link - 1].transpose() * w));
        }
        est.evaluate(&quat, &q, &zeta);
        let m_hat = DMatrix::from_row_slice(14, 14, est.m());
        let rhs = &b * DVector::from_column_slice(&thrust)
            - DVector::from_column_slice(est.c_zeta())
            - DVector::from_column_slice(est.d_zeta())
            - DVector::from_column_slice(est.g());
        let minv = m_hat.clone().try_inverse().unwrap();
        let s = minv.view((6, 6), (8, 8)).into_owned().try_inverse().unwrap();
        let want = &s * (DVector::from_column_slice(&v) - (&minv * &rhs).rows(6, 8));
        let scale = want.amax().max(1.0);
        let err = (DVector::from_column_slice(&tau_q) - &want).amax() / scale;
        prop_assert!(err < 1e-12, "torques off by {err:e}");

        // Exact estimates: q̈ = v on the plant with the same thrust.
        let mut plant = Dynamics::new(vehicle).unwrap();
        plant.evaluate(&quat, &q, &zeta);
        plant.factorize().unwrap();
        let mut fl = FeedbackLinearisation::new(&plant);
        fl.torques(&mut plant, &v, &thrust, &mut tau_q);
        let mut tau = &b * DVector::from_column_slice(&thrust);
        for i in 0..8 {
            tau[6 + i] += tau_q[i];
        }
        let mut acc = vec![0.0; 14];
        plant.forward(tau.as_slice(), &mut acc).unwrap();
        for i in 0..8 {
            prop_assert!((acc[6 + i] - v[i]).abs() < 2e-11 * (1.0 + v[i].abs()), "q̈_{} = {} vs {}", i + 1, acc[6 + i], v[i]);
        }
    }
}

/// Check that the restoring-force truth is not blind: on the unbalanced vehicle the net vertical
/// force on the straight, level vehicle is `g Σ (ρ V_i − m_i)` (buoyancy up, in the base's z).
#[test]
fn unbalanced_vehicle_net_force() {
    let v = unbalanced_vehicle();
    let mut d = Dynamics::new(v.clone()).unwrap();
    d.evaluate(&[1.0, 0.0, 0.0, 0.0], &[0.0; 8], &[0.0; 14]);
    let net: f64 = v
        .links
        .iter()
        .map(|l| 9.81 * (1000.0 * l.volume - l.mass))
        .sum();
    // g is on the left-hand side: a net upward buoyancy gives g_z = −(B − W).
    assert!(net.abs() > 1.0);
    assert!(
        (d.g()[2] + net).abs() < 1e-12 * net.abs(),
        "{} vs {}",
        d.g()[2],
        -net
    );
}

// ---------------------------------------------------------------------------------------------
// Drag: the terms besides the cross flow

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// With the cross flow off, a link's drag is MODEL.md's axial and roll quadratic terms plus
    /// the linear terms, entry by entry, for any coefficients; with it on, the wrench is that plus
    /// the cross flow alone (the terms add). Measured: relative 2e-16; tolerance 1e-14.
    #[test]
    fn drag_besides_the_cross_flow_is_model_md_entry_by_entry(
        len in 0.05..3.0f64,
        radius in 0.02..0.2f64,
        nu in prop::array::uniform6(-2.0..2.0f64),
        zero in prop::sample::select(vec![None, Some(0usize), Some(3), Some(5)]),
        cd1 in 0.05..0.5f64, cd4 in 0.05..0.5f64, cdl in 0.05..0.5f64,
        beta in 0.05..0.5f64, gamma in 0.05..0.5f64, v_ref in 0.5..2.0f64,
    ) {
        let mut nu = nalgebra::Vector6::from(nu);
        if let Some(k) = zero {
            nu[k] = 0.0;
        }
        let l = Link { length: len, radius, mass: 1.0, volume: 1e-3, cg: Vector3::zeros(), cb: Vector3::zeros() };
        let h = aiauv_model::Hydro { cd1, cd4, cdl, beta, gamma, v_ref, cdc: 0.0, ..aiauv_model::Hydro::default() };
        let got = aiauv_model::dynamics::link_drag(&l, &h, &nu);
        let (u, v, w, p, q, r) = (nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]);
        let rho = h.rho;
        let kl = rho * radius * len * cdl * v_ref;
        let want = [
            0.5 * rho * PI * radius * radius * cd1 * u.abs() * u + kl * beta * u,
            kl * (v + len * r / 2.0),
            kl * (w - len * q / 2.0),
            0.5 * rho * PI * len * radius.powi(4) * cd4 * p.abs() * p + kl * gamma * radius * radius * p,
            kl * (-len * w / 2.0 + len * len * q / 3.0),
            kl * (len * v / 2.0 + len * len * r / 3.0),
        ];
        let scale = want.iter().fold(1e-300f64, |a, b| a.max(b.abs()));
        for k in 0..6 {
            prop_assert!((got[k] - want[k]).abs() <= 1e-14 * scale, "entry {k}: {} vs {}", got[k], want[k]);
        }
        let with_cross = aiauv_model::Hydro { cdc: 0.5, ..h };
        let cross_only = aiauv_model::Hydro { cd1: 0.0, cd4: 0.0, cdl: 0.0, ..with_cross };
        let sum = aiauv_model::dynamics::link_drag(&l, &with_cross, &nu);
        let parts = got + aiauv_model::dynamics::link_drag(&l, &cross_only, &nu);
        prop_assert!((sum - parts).amax() <= 1e-14 * sum.amax().max(1e-300));
    }
}

// ---------------------------------------------------------------------------------------------
// Energy, momentum, inverse dynamics

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The kinetic energy is `½ Σ ν_iᵀ M_i ν_i` over the links, and the total momentum in the
    /// inertial frame is the sum of the links' momenta, each moved to the world with the link's
    /// own pose (hand forward kinematics): `P = Σ R_i μ_i`, `L = Σ (R_i λ_i + p_i × R_i μ_i)` for
    /// `(μ_i, λ_i) = M_i ν_i`. Measured: relative 1.2e-15 and 1.0e-15; tolerance 1e-13.
    #[test]
    fn kinetic_energy_and_momentum_are_sums_over_the_links(
        q in prop::collection::vec(joint_angle(), 8),
        quat in unit_quaternion(),
        zeta in velocity(14),
        p in prop::array::uniform3(-3.0..3.0f64),
    ) {
        let v = Vehicle::paper(-0.0425);
        let mut d = Dynamics::new(v.clone()).unwrap();
        d.evaluate(&quat, &q, &zeta);
        let nus = d.twists().to_vec();
        let mis = d.link_inertias().to_vec();
        let ke: f64 = nus.iter().zip(&mis).map(|(nu, m)| 0.5 * nu.dot(&(m * nu))).sum();
        let got = d.kinetic_energy(&zeta);
        prop_assert!((got - ke).abs() <= 1e-13 * (1.0 + ke), "{got} vs {ke}");
        let p = Vector3::from(p);
        let (mut pw, mut lw) = (Vector3::zeros(), Vector3::zeros());
        for ((nu, m), (pi, ri)) in nus.iter().zip(&mis).zip(frames(&v, p, quat_to_matrix(&quat), &q)) {
            let mu = m * nu;
            let lin = ri * Vector3::new(mu[0], mu[1], mu[2]);
            pw += lin;
            lw += ri * Vector3::new(mu[3], mu[4], mu[5]) + pi.cross(&lin);
        }
        let (gp, gl) = d.momentum_world(&p, &zeta);
        let scale = 1.0 + pw.norm() + lw.norm();
        prop_assert!((gp - pw).norm() <= 1e-13 * scale, "P {gp} vs {pw}");
        prop_assert!((gl - lw).norm() <= 1e-13 * scale, "L {gl} vs {lw}");
    }

    /// Floating-base inverse dynamics: the joint torques and base acceleration of
    /// `joint_torques_for` give back, through the forward dynamics with every effect on, the joint
    /// accelerations asked for and that base acceleration. Measured: 5.7e-13; tolerance 1e-11.
    #[test]
    fn inverse_dynamics_inverts_the_forward_dynamics(
        q in prop::collection::vec(joint_angle(), 8),
        quat in unit_quaternion(),
        zeta in velocity(14),
        qdd in prop::collection::vec(-3.0..3.0f64, 8),
    ) {
        let mut d = Dynamics::new(Vehicle::paper(-0.0425)).unwrap();
        d.evaluate(&quat, &q, &zeta);
        let (mut tau_q, mut base) = (vec![0.0; 8], vec![0.0; 6]);
        d.joint_torques_for(&qdd, &mut tau_q, &mut base).unwrap();
        let mut tau = vec![0.0; 14];
        tau[6..].copy_from_slice(&tau_q);
        let mut acc = vec![0.0; 14];
        d.forward(&tau, &mut acc).unwrap();
        for k in 0..6 {
            prop_assert!((acc[k] - base[k]).abs() <= 1e-11 * (1.0 + base[k].abs()), "base {k}: {} vs {}", acc[k], base[k]);
        }
        for i in 0..8 {
            prop_assert!((acc[6 + i] - qdd[i]).abs() <= 1e-11 * (1.0 + qdd[i].abs()), "q̈_{}", i + 1);
        }
    }
}
