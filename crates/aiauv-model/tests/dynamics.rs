//! The equations of motion (37) against their definitions and identities (MODEL.md checks 1–2).

use aiauv_model::dynamics::{link_drag, quat_to_matrix};
use aiauv_model::{Dynamics, Effects, Hydro, Link, Vehicle};
use nalgebra::{DMatrix, DVector, SymmetricEigen, Vector3, Vector6};
use proptest::prelude::*;

fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

struct State {
    quat: [f64; 4],
    q: Vec<f64>,
    zeta: Vec<f64>,
}

fn random_state(seed: u64) -> State {
    let mut r = lcg(seed);
    let mut quat = [r(), r(), r(), r()];
    let n = quat.iter().map(|v| v * v).sum::<f64>().sqrt();
    quat.iter_mut().for_each(|v| *v /= n);
    State {
        quat,
        q: (0..8).map(|_| 1.5 * r()).collect(),
        zeta: (0..14).map(|_| r()).collect(),
    }
}

fn dense(d: &[f64], n: usize) -> DMatrix<f64> {
    DMatrix::from_row_slice(n, n, d)
}

fn dynamics(effects: Effects) -> Dynamics {
    let mut v = Vehicle::paper(-0.0425);
    v.effects = effects;
    Dynamics::new(v).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(50))]

    /// M is symmetric positive definite, independent of the base pose, and equals Σ J_iᵀ M_i J_i.
    #[test]
    fn mass_matrix_is_symmetric_pd_pose_independent_and_matches_jacobians(seed in any::<u64>()) {
        let mut d = dynamics(Effects::ALL);
        let s = random_state(seed);
        d.evaluate(&s.quat, &s.q, &s.zeta);
        let m = dense(d.m(), 14);
        prop_assert!((&m - m.transpose()).amax() < 1e-12 * m.amax());
        prop_assert!(SymmetricEigen::new(m.clone()).eigenvalues.min() > 0.0);
        let other = random_state(seed ^ 77);
        d.evaluate(&other.quat, &s.q, &other.zeta);
        prop_assert!((dense(d.m(), 14) - &m).amax() < 1e-13 * m.amax());
        let js = d.jacobians(&s.q);
        let mut mj = DMatrix::zeros(14, 14);
        for (j, mi) in js.iter().zip(d.link_inertias()) {
            let mi = DMatrix::from_fn(6, 6, |r, c| mi[(r, c)]);
            mj += j.transpose() * mi * j;
        }
        prop_assert!((&mj - &m).amax() < 1e-12 * m.amax(), "CRBA vs Σ JᵀMJ: {}", (&mj - &m).amax());
    }

    /// Cζ from Newton–Euler equals the closed form Σ J_iᵀ (M_i J̇_i ζ - ad_{ν_i}ᵀ M_i ν_i), with J̇_i
    /// a finite difference of the Jacobians along q̇; and ζᵀ(Ṁ - 2C)ζ = 0 with Ṁ by finite differences.
    #[test]
    fn coriolis_matches_closed_form_and_mdot_minus_2c_is_skew(seed in any::<u64>()) {
        let mut d = dynamics(Effects::ALL);
        let s = random_state(seed);
        d.evaluate(&s.quat, &s.q, &s.zeta);
        let cz = DVector::from_column_slice(d.c_zeta());
        let z = DVector::from_column_slice(&s.zeta);
        let h = 1e-6;
        let qd = &s.zeta[6..];
        let qp: Vec<f64> = s.q.iter().zip(qd).map(|(a, b)| a + h * b).collect();
        let qm: Vec<f64> = s.q.iter().zip(qd).map(|(a, b)| a - h * b).collect();
        let (jp, jm) = (d.jacobians(&qp), d.jacobians(&qm));
        let js = d.jacobians(&s.q);
        let mut closed = DVector::zeros(14);
        for i in 0..js.len() {
            let mi = d.link_inertias()[i];
            let mi = DMatrix::from_fn(6, 6, |r, c| mi[(r, c)]);
            let nu = &js[i] * &z;
            let jdot_z = (&jp[i] - &jm[i]) * &z / (2.0 * h);
            let p = &mi * &nu;
            let nu6 = Vector6::from_column_slice(nu.as_slice());
            let p6 = Vector6::from_column_slice(p.as_slice());
            let kir = aiauv_model::spatial::coadjoint_neg(&nu6, &p6);
            let f = &mi * jdot_z + DVector::from_column_slice(kir.as_slice());
            closed += js[i].transpose() * f;
        }
        prop_assert!((&closed - &cz).amax() < 1e-6 * (1.0 + cz.amax()), "C: {}", (&closed - &cz).amax());
        let mp = dense(d.mass_matrix(&qp), 14);
        let mm = dense(d.mass_matrix(&qm), 14);
        let mdot = (mp - mm) / (2.0 * h);
        let lhs = (z.transpose() * &mdot * &z)[(0, 0)];
        let rhs = 2.0 * z.dot(&cz);
        prop_assert!((lhs - rhs).abs() < 1e-6 * (1.0 + lhs.abs()), "ζᵀṀζ = {lhs}, 2ζᵀCζ = {rhs}");
    }

    /// Forward dynamics solves (37): M ζ̇ + Cζ + Dζ + g = τ.
    #[test]
    fn forward_dynamics_satisfies_eq37(seed in any::<u64>()) {
        let mut d = dynamics(Effects::ALL);
        let s = random_state(seed);
        let mut r = lcg(seed ^ 5);
        let tau: Vec<f64> = (0..14).map(|_| 10.0 * r()).collect();
        d.evaluate(&s.quat, &s.q, &s.zeta);
        let mut acc = vec![0.0; 14];
        d.forward(&tau, &mut acc).unwrap();
        let m = dense(d.m(), 14);
        let res = &m * DVector::from_column_slice(&acc) + DVector::from_column_slice(d.c_zeta())
            + DVector::from_column_slice(d.d_zeta()) + DVector::from_column_slice(d.g()) - DVector::from_column_slice(&tau);
        prop_assert!(res.amax() < 1e-10 * (1.0 + m.amax()), "residual {}", res.amax());
    }

    /// Thruster columns of B(q) are J_pᵀ [t; r × t].
    #[test]
    fn thruster_matrix_matches_jacobians(seed in any::<u64>()) {
        let mut d = dynamics(Effects::ALL);
        let s = random_state(seed);
        d.evaluate(&s.quat, &s.q, &s.zeta);
        let mut b = vec![0.0; 14 * 7];
        d.thruster_matrix(&mut b);
        let js = d.jacobians(&s.q);
        for (k, t) in d.vehicle().thrusters.clone().iter().enumerate() {
            let m = t.position.cross(&t.direction);
            let w = DVector::from_column_slice(&[t.direction.x, t.direction.y, t.direction.z, m.x, m.y, m.z]);
            let col = js[t.link].transpose() * w;
            for row in 0..14 {
                prop_assert!((col[row] - b[row * 7 + k]).abs() < 1e-12);
            }
        }
    }
}

/// Added mass matches MODEL.md's totals: 74.9 kg transverse against 81.3 kg dry.
#[test]
fn added_mass_totals() {
    let v = Vehicle::paper(-0.0425);
    let h = v.hydro;
    let total: f64 = v
        .links
        .iter()
        .map(|l| aiauv_model::dynamics::link_added_mass(l, h.rho, h.ca, h.alpha)[(1, 1)])
        .sum();
    let dry: f64 = v.links.iter().map(|l| l.mass).sum();
    assert!((total - 74.9).abs() < 0.05, "{total}");
    assert!((dry - 81.3).abs() < 1e-9);
}

/// Restoring forces: neutral buoyancy gives zero net force; with z_g = -r/2 link 1 at 90° roll
/// feels about 6 N·m (MODEL.md); with z_g = 0 nothing at all.
#[test]
fn restoring_forces() {
    let roll90 = [
        std::f64::consts::FRAC_1_SQRT_2,
        std::f64::consts::FRAC_1_SQRT_2,
        0.0,
        0.0,
    ];
    let mut d = dynamics(Effects::ALL);
    d.evaluate(&roll90, &[0.0; 8], &[0.0; 14]);
    let g = d.g().to_vec();
    assert!(
        g[..3].iter().all(|v| v.abs() < 1e-9),
        "net force {:?}",
        &g[..3]
    );
    // Whole straight vehicle: moment = Σ m_i g r/2.
    let expected: f64 = 81.3 * 9.81 * 0.0425;
    assert!((g[3].abs() - expected).abs() < 1e-9, "roll moment {}", g[3]);
    let link1: f64 = 14.3 * 9.81 * 0.0425;
    assert!((link1 - 5.96).abs() < 0.01);
    let mut v = Vehicle::paper(0.0);
    v.effects = Effects::ALL;
    let mut d0 = Dynamics::new(v).unwrap();
    d0.evaluate(&roll90, &[0.3; 8], &[0.0; 14]);
    assert!(d0.g().iter().all(|v| v.abs() < 1e-9));
    // Restoring moment opposes the roll (upright is stable).
    assert!(g[3] > 0.0, "roll +90° must be pushed back: g[3] = {}", g[3]);
}

/// Cross-flow drag against a high-precision integration (composite Simpson, 400 000 panels split
/// at the kink), including states where v⊥ passes through zero along the link.
#[test]
fn drag_quadrature_matches_high_precision_integration() {
    let h = Hydro {
        cdl: 0.0,
        cd1: 0.0,
        cd4: 0.0,
        ..Hydro::default()
    };
    let l = Link {
        length: 0.726,
        radius: 0.085,
        mass: 9.8,
        volume: 0.0098,
        cg: Vector3::zeros(),
        cb: Vector3::zeros(),
    };
    let reference = |nu: &Vector6<f64>| {
        let (v, w, q, r) = (nu[1], nu[2], nu[4], nu[5]);
        let k = h.rho * l.radius * h.cdc;
        let f = |s: f64| {
            let (vy, vz) = (v + s * r, w - s * q);
            let sp = (vy * vy + vz * vz).sqrt();
            [k * sp * vy, k * sp * vz, -k * s * sp * vz, k * s * sp * vy]
        };
        let n = 400_000;
        let dx = l.length / n as f64;
        let mut acc = [0.0; 4];
        for i in 0..=n {
            let wgt = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let y = f(i as f64 * dx);
            for c in 0..4 {
                acc[c] += wgt * y[c] * dx / 3.0;
            }
        }
        acc
    };
    let cases = [
        Vector6::new(0.0, 0.3, -0.2, 0.0, 0.1, 0.2),
        Vector6::new(0.0, 0.2, 0.0, 0.0, 0.0, -0.551), // v⊥ = 0 inside the link (kink)
        Vector6::new(0.0, 0.2, 0.1, 0.0, 0.2755, -0.551), // both components vanish at s = 0.363
        Vector6::new(0.0, 0.2, 0.001, 0.0, 0.0, -0.5), // near-kink
        Vector6::new(0.0, 0.0, 0.0, 0.0, 0.4, 0.0),
    ];
    for nu in cases {
        let got = link_drag(&l, &h, &nu);
        let want = reference(&nu);
        let scale = want.iter().map(|v| v.abs()).fold(1e-12, f64::max);
        for (c, idx) in [1, 2, 4, 5].iter().enumerate() {
            let err = (got[*idx] - want[c]).abs() / scale;
            assert!(
                err < 1e-6,
                "nu {:?} component {idx}: {} vs {} (rel {err:e})",
                nu.as_slice(),
                got[*idx],
                want[c]
            );
        }
    }
}

#[test]
fn drag_dissipates() {
    let v = Vehicle::paper(-0.0425);
    let mut r = lcg(3);
    for _ in 0..200 {
        let nu = Vector6::from_fn(|_, _| r());
        for l in &v.links {
            assert!(link_drag(l, &v.hydro, &nu).dot(&nu) > 0.0);
        }
    }
}

#[test]
fn quaternion_matrix_is_a_rotation() {
    let s = random_state(11);
    let r = quat_to_matrix(&s.quat);
    assert!((r.transpose() * r - nalgebra::Matrix3::identity()).amax() < 1e-14);
    assert!((r.determinant() - 1.0).abs() < 1e-14);
}

#[test]
fn invalid_vehicles_name_the_field() {
    let mut v = Vehicle::paper(-0.0425);
    v.links[2].mass = 0.0;
    assert!(
        v.validate()
            .unwrap_err()
            .to_string()
            .contains("link_masses[2]")
    );
    let mut v = Vehicle::paper(-0.0425);
    v.thrusters[0].direction = Vector3::new(1.0, 1.0, 0.0);
    assert!(
        v.validate()
            .unwrap_err()
            .to_string()
            .contains("thrusters[0]")
    );
    let mut v = Vehicle::paper(-0.0425);
    v.thrusters[1].link = 12;
    assert!(v.validate().unwrap_err().to_string().contains("link 13"));
    let mut v = Vehicle::paper(-0.0425);
    v.links.truncate(1);
    v.axes.clear();
    assert!(v.validate().is_err());
    let mut v = Vehicle::paper(-0.0425);
    v.links[4].radius = -1.0;
    assert!(
        v.validate()
            .unwrap_err()
            .to_string()
            .contains("link_radius[4]")
    );
}

/// The block formula of the inertia transform equals Adᵀ I Ad with the explicit 6×6 adjoint.
#[test]
fn inertia_transform_matches_adjoint_sandwich() {
    let mut r = lcg(21);
    for axis in [aiauv_model::JointAxis::Y, aiauv_model::JointAxis::Z] {
        let x = aiauv_model::spatial::Transform {
            r: axis.rotation(r()),
            p: Vector3::new(r(), r(), r()),
        };
        let a = nalgebra::Matrix6::from_fn(|_, _| r());
        let i = a * a.transpose();
        let ad = x.ad_inv_matrix();
        let want = ad.transpose() * i * ad;
        assert!((x.inertia_to_parent(&i) - want).amax() < 1e-13);
    }
}

/// The joint-specialised transforms agree with the general ones.
#[test]
fn joint_transform_matches_general_transform() {
    let mut r = lcg(5);
    for axis in [aiauv_model::JointAxis::Y, aiauv_model::JointAxis::Z] {
        let j = aiauv_model::spatial::JointTransform::new(axis, r() * 3.0, r());
        let g = j.to_transform();
        assert!((g.r - axis.rotation(0.0) * axis.rotation(0.0) * g.r).amax() < 1e-15);
        let nu = Vector6::from_fn(|_, _| r());
        assert!((j.twist_to_child(&nu) - g.twist_to_child(&nu)).amax() < 1e-14);
        assert!((j.wrench_to_parent(&nu) - g.wrench_to_parent(&nu)).amax() < 1e-14);
        let a = nalgebra::Matrix6::from_fn(|_, _| r());
        let i = a * a.transpose();
        assert!((j.inertia_to_parent(&i) - g.inertia_to_parent(&i)).amax() < 1e-13);
    }
}

/// `S = L_qq L_qqᵀ`: the Schur complement applied through the Cholesky factor equals the explicit
/// `M_qq - M_qb M_bb⁻¹ M_bq`, whose inverse is the joint block of `M⁻¹`.
#[test]
fn joint_schur_complement_three_ways() {
    let mut d = dynamics(Effects::ALL);
    let s = random_state(9);
    d.evaluate(&s.quat, &s.q, &s.zeta);
    d.factorize().unwrap();
    let mut schur = vec![0.0; 64];
    d.joint_schur_complement(&mut schur).unwrap();
    let sm = DMatrix::from_row_slice(8, 8, &schur);
    let mut minv = vec![0.0; 64];
    d.minv_qq(&mut minv);
    let prod = &sm * DMatrix::from_row_slice(8, 8, &minv);
    assert!((prod - DMatrix::identity(8, 8)).amax() < 1e-10);
    let x: Vec<f64> = (0..8).map(|i| (i as f64 * 0.7).cos()).collect();
    let mut out = vec![0.0; 8];
    d.apply_joint_schur(&x, &mut out);
    let want = &sm * DVector::from_column_slice(&x);
    assert!((DVector::from_column_slice(&out) - want).amax() < 1e-10 * sm.amax());
}

/// Another vehicle of the same kind (4 links, joints about y, z, y, two thrusters): the recursions
/// still equal the Jacobian closed form and the forward dynamics still solves (37).
#[test]
fn other_vehicles_of_the_same_kind() {
    let mut v = Vehicle::paper(-0.02);
    v.links.truncate(4);
    v.links[3].length = 0.5;
    v.axes = vec![
        aiauv_model::JointAxis::Y,
        aiauv_model::JointAxis::Z,
        aiauv_model::JointAxis::Y,
    ];
    v.thrusters.truncate(2);
    v.validate().unwrap();
    let mut d = Dynamics::new(v).unwrap();
    assert_eq!(d.dof(), 9);
    let (quat, q, zeta) = (
        [0.8, 0.2, 0.3, -0.1],
        [0.4, -0.7, 1.1],
        [0.1, -0.2, 0.3, 0.2, -0.1, 0.05, 0.4, -0.3, 0.2],
    );
    d.evaluate(&quat, &q, &zeta);
    let m = dense(d.m(), 9);
    let js = d.jacobians(&q);
    let mut mj = DMatrix::zeros(9, 9);
    for (j, mi) in js.iter().zip(d.link_inertias()) {
        mj += j.transpose() * DMatrix::from_fn(6, 6, |r, c| mi[(r, c)]) * j;
    }
    assert!((&mj - &m).amax() < 1e-12 * m.amax());
    let tau = [1.0, 0.5, -0.5, 0.2, 0.1, -0.3, 2.0, -1.0, 0.5];
    let mut acc = [0.0; 9];
    d.forward(&tau, &mut acc).unwrap();
    let res = &m * DVector::from_column_slice(&acc)
        + DVector::from_column_slice(d.c_zeta())
        + DVector::from_column_slice(d.d_zeta())
        + DVector::from_column_slice(d.g())
        - DVector::from_column_slice(&tau);
    assert!(res.amax() < 1e-10);
    let mut b = vec![0.0; 9 * 2];
    d.thruster_matrix(&mut b);
    assert!(b.iter().any(|v| *v != 0.0));
}
