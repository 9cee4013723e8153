//! The equations of motion (37) against their definitions and identities (MODEL.md checks 1–2).

use aiauv_model::dynamics::{link_drag, quat_to_matrix};
use aiauv_model::{Dynamics, Effects, Hydro, Link, Vehicle};
use nalgebra::{DMatrix, DVector, SymmetricEigen, Vector3, Vector6};
use proptest::prelude::*;

use test_support::lcg;

#[derive(Debug, Clone)]
struct State {
    quat: [f64; 4],
    q: Vec<f64>,
    zeta: Vec<f64>,
}

fn random_state(seed: u64) -> State {
    let mut r = lcg(seed);
    let quat = aiauv_model::quaternion::normalised(&[r(), r(), r(), r()]);
    State {
        quat,
        q: (0..8).map(|_| 1.5 * r()).collect(),
        zeta: (0..14).map(|_| r()).collect(),
    }
}

/// A joint angle: the physical limits ±π/2 themselves, zero, or anything within ±1.5 rad beyond.
fn joint_angle() -> impl Strategy<Value = f64> {
    use std::f64::consts::FRAC_PI_2;
    prop_oneof![
        1 => Just(FRAC_PI_2),
        1 => Just(-FRAC_PI_2),
        1 => Just(0.0),
        6 => -1.5..1.5f64,
    ]
}

/// A random state: unit quaternion, joint angles with the edges, generalised velocity zero or
/// within ±1.
fn state() -> impl Strategy<Value = State> {
    let quat = prop::array::uniform4(-1.0..1.0f64)
        .prop_filter("away from zero", |q| {
            q.iter().map(|v| v * v).sum::<f64>() > 0.01
        })
        .prop_map(|q| aiauv_model::quaternion::normalised(&q));
    let zeta = prop_oneof![
        1 => Just(vec![0.0; 14]),
        4 => prop::collection::vec(-1.0..1.0f64, 14),
    ];
    (quat, prop::collection::vec(joint_angle(), 8), zeta).prop_map(|(quat, q, zeta)| State {
        quat,
        q,
        zeta,
    })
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
    /// Measured over 600 cases (relative to |M|): asymmetry 1.8e-16, pose dependence exactly 0,
    /// CRBA vs Σ JᵀMJ 8.2e-16; tolerances 1e-14, 1e-15, 3e-14.
    #[test]
    fn mass_matrix_is_symmetric_pd_pose_independent_and_matches_jacobians(s in state(), other in state()) {
        let mut d = dynamics(Effects::ALL);
        d.evaluate(&s.quat, &s.q, &s.zeta);
        let m = dense(d.m(), 14);
        prop_assert!((&m - m.transpose()).amax() < 1e-14 * m.amax());
        prop_assert!(SymmetricEigen::new(m.clone()).eigenvalues.min() > 0.0);
        d.evaluate(&other.quat, &s.q, &other.zeta);
        prop_assert!((dense(d.m(), 14) - &m).amax() <= 1e-15 * m.amax());
        let js = d.jacobians(&s.q);
        let mut mj = DMatrix::zeros(14, 14);
        for (j, mi) in js.iter().zip(d.link_inertias()) {
            let mi = DMatrix::from_fn(6, 6, |r, c| mi[(r, c)]);
            mj += j.transpose() * mi * j;
        }
        prop_assert!((&mj - &m).amax() < 3e-14 * m.amax(), "CRBA vs Σ JᵀMJ: {}", (&mj - &m).amax());
    }

    /// Cζ from Newton–Euler equals the closed form Σ J_iᵀ (M_i J̇_i ζ - ad_{ν_i}ᵀ M_i ν_i), with J̇_i
    /// a finite difference of the Jacobians along q̇; and ζᵀ(Ṁ - 2C)ζ = 0 with Ṁ by finite differences.
    /// Measured over 600 cases (central differences, step 1e-6): closed form 9.4e-10, ζᵀṀζ vs
    /// 2ζᵀCζ 2.2e-8 (relative); tolerances 3e-8 and 5e-7.
    #[test]
    fn coriolis_matches_closed_form_and_mdot_minus_2c_is_skew(s in state()) {
        let mut d = dynamics(Effects::ALL);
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
        prop_assert!((&closed - &cz).amax() < 3e-8 * (1.0 + cz.amax()), "C: {}", (&closed - &cz).amax());
        let mp = dense(d.mass_matrix(&qp), 14);
        let mm = dense(d.mass_matrix(&qm), 14);
        let mdot = (mp - mm) / (2.0 * h);
        let lhs = (z.transpose() * &mdot * &z)[(0, 0)];
        let rhs = 2.0 * z.dot(&cz);
        prop_assert!((lhs - rhs).abs() < 5e-7 * (1.0 + lhs.abs()), "ζᵀṀζ = {lhs}, 2ζᵀCζ = {rhs}");
    }

    /// Forward dynamics solves (37): M ζ̇ + Cζ + Dζ + g = τ. Measured over 600 cases: 2.4e-14
    /// relative to |M|; tolerance 1e-12.
    #[test]
    fn forward_dynamics_satisfies_eq37(s in state(), tau in prop::collection::vec(-10.0..10.0f64, 14)) {
        let mut d = dynamics(Effects::ALL);
        d.evaluate(&s.quat, &s.q, &s.zeta);
        let mut acc = vec![0.0; 14];
        d.forward(&tau, &mut acc).unwrap();
        let m = dense(d.m(), 14);
        let res = &m * DVector::from_column_slice(&acc) + DVector::from_column_slice(d.c_zeta())
            + DVector::from_column_slice(d.d_zeta()) + DVector::from_column_slice(d.g()) - DVector::from_column_slice(&tau);
        prop_assert!(res.amax() < 1e-12 * (1.0 + m.amax()), "residual {}", res.amax());
    }

    /// Thruster columns of B(q) are J_pᵀ [t; r × t]. Measured: 8.9e-16; tolerance 3e-14.
    #[test]
    fn thruster_matrix_matches_jacobians(s in state()) {
        let mut d = dynamics(Effects::ALL);
        d.evaluate(&s.quat, &s.q, &s.zeta);
        let mut b = vec![0.0; 14 * 7];
        d.thruster_matrix(&mut b);
        let js = d.jacobians(&s.q);
        for (k, t) in d.vehicle().thrusters.clone().iter().enumerate() {
            let m = t.position.cross(&t.direction);
            let w = DVector::from_column_slice(&[t.direction.x, t.direction.y, t.direction.z, m.x, m.y, m.z]);
            let col = js[t.link].transpose() * w;
            for row in 0..14 {
                prop_assert!((col[row] - b[row * 7 + k]).abs() < 3e-14);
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
    // Link 1 alone (the other links' centres of gravity moved onto their centres of buoyancy):
    // about 6 N·m, MODEL.md's figure.
    let mut one = Vehicle::paper(-0.0425);
    for l in &mut one.links[1..] {
        l.cg = l.cb;
    }
    let mut d1 = Dynamics::new(one).unwrap();
    d1.evaluate(&roll90, &[0.0; 8], &[0.0; 14]);
    let link1 = d1.g()[3];
    assert!((link1 - 14.3 * 9.81 * 0.0425).abs() < 1e-12, "{link1}");
    assert!((link1 - 5.96).abs() < 0.01, "{link1}");
    let mut v = Vehicle::paper(0.0);
    v.effects = Effects::ALL;
    let mut d0 = Dynamics::new(v).unwrap();
    d0.evaluate(&roll90, &[0.3; 8], &[0.0; 14]);
    assert!(d0.g().iter().all(|v| v.abs() < 1e-9));
    // Restoring moment opposes the roll (upright is stable).
    assert!(g[3] > 0.0, "roll +90° must be pushed back: g[3] = {}", g[3]);
}

/// A high-precision reference for the cross-flow strip integral, independent of `link_drag`:
/// `k ∫_0^L (v⊥, s v⊥) |v⊥| ds` with `v⊥(s) = (v + s r, w - s q)`, by adaptive Gauss–Legendre
/// (a panel is accepted when one 10-point rule and the two on its halves agree), split at the
/// station of minimum strip speed, panels summed with Neumaier's compensated summation.
mod drag_reference {
    /// Gauss–Legendre nodes and weights on [-1, 1] by Newton's method on the Legendre
    /// recurrence (accurate to a few ulps; nothing typed in by hand).
    pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
                let mut dp;
                for _ in 0..100 {
                    let (mut p0, mut p1) = (1.0, x);
                    for k in 2..=n {
                        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                        p0 = p1;
                        p1 = p2;
                    }
                    dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                    let dx = p1 / dp;
                    x -= dx;
                    if dx.abs() < 1e-17 {
                        break;
                    }
                }
                // The weight from P'_n at the converged node.
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                (x, 2.0 / ((1.0 - x * x) * dp * dp))
            })
            .collect()
    }

    /// Neumaier-compensated sums of four components.
    #[derive(Default)]
    struct Sum4 {
        s: [f64; 4],
        c: [f64; 4],
    }
    impl Sum4 {
        fn add(&mut self, x: &[f64; 4]) {
            for i in 0..4 {
                let t = self.s[i] + x[i];
                self.c[i] += if self.s[i].abs() >= x[i].abs() {
                    (self.s[i] - t) + x[i]
                } else {
                    (x[i] - t) + self.s[i]
                };
                self.s[i] = t;
            }
        }
        fn get(&self) -> [f64; 4] {
            std::array::from_fn(|i| self.s[i] + self.c[i])
        }
    }

    /// The strip integrand `(|v⊥| v⊥, s |v⊥| v⊥)` (without `k`) as `[y, z, s y, s z]`.
    fn strip(v: f64, w: f64, q: f64, r: f64, s: f64) -> [f64; 4] {
        let (vy, vz) = (v + s * r, w - s * q);
        let sp = vy.hypot(vz);
        [sp * vy, sp * vz, s * sp * vy, s * sp * vz]
    }

    fn rule(gl: &[(f64, f64)], f: &impl Fn(f64) -> [f64; 4], a: f64, b: f64) -> [f64; 4] {
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        let mut acc = Sum4::default();
        for &(x, wt) in gl {
            let y = f(c + h * x);
            acc.add(&y.map(|v| v * wt * h));
        }
        acc.get()
    }

    #[allow(clippy::too_many_arguments)]
    fn adapt(
        gl: &[(f64, f64)],
        f: &impl Fn(f64) -> [f64; 4],
        a: f64,
        b: f64,
        whole: [f64; 4],
        tol: f64,
        depth: u32,
        out: &mut Sum4,
    ) {
        let m = 0.5 * (a + b);
        let (left, right) = (rule(gl, f, a, m), rule(gl, f, m, b));
        let diff = (0..4)
            .map(|i| (left[i] + right[i] - whole[i]).abs())
            .fold(0.0, f64::max);
        if diff <= tol || depth == 0 || m <= a || m >= b {
            out.add(&left);
            out.add(&right);
        } else {
            adapt(gl, f, a, m, left, tol, depth - 1, out);
            adapt(gl, f, m, b, right, tol, depth - 1, out);
        }
    }

    /// `[∫ |v⊥| v⊥_y, ∫ |v⊥| v⊥_z, ∫ s |v⊥| v⊥_y, ∫ s |v⊥| v⊥_z]` over `[0, len]`, each panel
    /// accepted at `tol` times the size of the integral (moments divided by `len`).
    pub fn integral(len: f64, v: f64, w: f64, q: f64, r: f64, tol: f64) -> [f64; 4] {
        let gl = gauss_legendre(10);
        let f = |s: f64| strip(v, w, q, r, s);
        let bb = r * r + q * q;
        let s_star = if bb > 0.0 { -(v * r - w * q) / bb } else { 0.0 };
        let mut cuts = vec![0.0];
        if s_star > 0.0 && s_star < len {
            cuts.push(s_star);
        }
        cuts.push(len);
        // The size of the result, from a first pass.
        let mut first = Sum4::default();
        for p in cuts.windows(2) {
            first.add(&rule(&gl, &f, p[0], p[1]));
        }
        let y = first.get();
        let size = y[0].hypot(y[1]) + y[2].hypot(y[3]) / len;
        let mut out = Sum4::default();
        for p in cuts.windows(2) {
            let whole = rule(&gl, &f, p[0], p[1]);
            adapt(&gl, &f, p[0], p[1], whole, tol * size, 60, &mut out);
        }
        out.get()
    }

    /// The same integral by an independent method: around `s*` substitute `s = s* + e sinh u`
    /// (`e` the distance of the complex zeros of `|v⊥|²` from the real axis), which makes the
    /// integrand smooth, then composite `n`-point Gauss–Legendre in `u` with `panels` panels.
    pub fn integral_sinh(len: f64, v: f64, w: f64, q: f64, r: f64, panels: usize) -> [f64; 4] {
        let gl = gauss_legendre(20);
        let bb = r * r + q * q;
        assert!(bb > 0.0);
        let s_star = -(v * r - w * q) / bb;
        let e = (v * q + w * r).abs() / bb;
        assert!(e > 0.0);
        let (u0, u1) = (((0.0 - s_star) / e).asinh(), ((len - s_star) / e).asinh());
        let g = |u: f64| {
            let s = s_star + e * u.sinh();
            strip(v, w, q, r, s).map(|x| x * e * u.cosh())
        };
        let mut out = Sum4::default();
        // Neighbouring panels share their end points exactly (the Jacobian `e cosh u` is large:
        // an ulp of gap or overlap in u would show).
        let end = |k: usize| u0 + (u1 - u0) * (k as f64 / panels as f64);
        for k in 0..panels {
            out.add(&rule(&gl, &g, end(k), end(k + 1)));
        }
        out.get()
    }
}

/// A random state of one link for the drag tests: link length, `ν` (axial and roll parts
/// irrelevant), built from the minimum strip speed `d`, the station `s*` where it occurs and the
/// rotation rate `|(q, r)|`. The mix covers kinks (`d = 0`), near-kinks (`d` down to 1e-4 m/s), `s*`
/// inside, at the ends of, just outside and far outside the link, pure translation, tiny
/// rotation.
fn random_drag_state(r: &mut impl FnMut() -> f64) -> (f64, Vector6<f64>) {
    let lengths = [0.104, 0.37, 0.584, 0.62, 0.726, 1.0, 0.05, 1.7, 3.0];
    let u01 = |r: &mut dyn FnMut() -> f64| 0.5 * (r() + 1.0);
    let len = lengths[(u01(r) * lengths.len() as f64) as usize % lengths.len()];
    let pick = u01(r);
    let omega = if pick < 0.05 {
        0.0
    } else if pick < 0.1 {
        10f64.powf(-9.0 + 3.0 * u01(r))
    } else {
        10f64.powf(-3.0 + 3.5 * u01(r))
    };
    let th = std::f64::consts::PI * r();
    let (bx, by) = (omega * th.cos(), omega * th.sin());
    let pick = u01(r);
    let s_star = if pick < 0.4 {
        len * u01(r)
    } else if pick < 0.55 {
        // Near an end, either side.
        let end = if r() > 0.0 { len } else { 0.0 };
        end + r() * len * 10f64.powf(-6.0 * u01(r))
    } else if pick < 0.85 {
        len * (-3.0 + 7.0 * u01(r))
    } else {
        len * r().signum() * 10f64.powf(1.0 + 5.0 * u01(r))
    };
    let pick = u01(r);
    let d = if pick < 0.1 {
        0.0
    } else if pick < 0.6 {
        10f64.powf(-4.0 + 2.0 * u01(r))
    } else {
        10f64.powf(-2.0 + 2.5 * u01(r))
    };
    let sign = r().signum();
    let (v, w) = if omega == 0.0 {
        let sp = 10f64.powf(-4.0 + 4.5 * u01(r));
        (sp * th.cos(), sp * th.sin())
    } else {
        // a = c0 - s* b with c0 ⊥ b, |c0| = d.
        let (nx, ny) = (-th.sin(), th.cos());
        (sign * d * nx - s_star * bx, sign * d * ny - s_star * by)
    };
    // b = (r, -q).
    (len, Vector6::new(r(), v, w, r(), -by, bx))
}

/// A link of the given length with a 0.085 m radius.
fn drag_link(length: f64) -> Link {
    Link {
        length,
        radius: 0.085,
        mass: 9.8,
        volume: 0.0098,
        cg: Vector3::zeros(),
        cb: Vector3::zeros(),
    }
}

/// Relative error of the cross-flow wrench `(f_y, f_z, m_y, m_z)` of `link_drag` against the
/// reference, on the norm `|(f_y, f_z)| + |(m_y, m_z)| / L` (moments in force units).
fn cross_flow_error(len: f64, got: &Vector6<f64>, want: &[f64; 4], k: f64) -> (f64, f64) {
    // Reference components as link_drag reports them: f_y, f_z, m_y = -∫ s f_z, m_z = ∫ s f_y.
    let w = [k * want[0], k * want[1], -k * want[3], k * want[2]];
    let g = [got[1], got[2], got[4], got[5]];
    let norm = w[0].hypot(w[1]) + w[2].hypot(w[3]) / len;
    let err = (g[0] - w[0]).hypot(g[1] - w[1]) + (g[2] - w[2]).hypot(g[3] - w[3]) / len;
    (err, norm)
}

/// The reference is accurate enough to judge a 1e-12 method. Measured over these 2000 states:
/// at the tolerance the other tests use (1e-15) it agrees with itself at 1e-17 (where only
/// rounding stops the refinement) to 7.7e-16 of the wrench; with the independent
/// sinh-substituted quadrature to 1.0e-14 (that method's own limit: the ends of its u-range,
/// |u| up to ≈ 15, carry rounding of ≈ 15 ulp). Outside the test, 400 of these states were
/// integrated with mpmath at 34 digits: the reference was within 5.3e-16 of the wrench.
#[test]
fn drag_reference_is_self_consistent() {
    let mut r = lcg(1234);
    let (mut worst_tight, mut worst_sinh) = (0.0f64, 0.0f64);
    for _ in 0..2000 {
        let (len, nu) = random_drag_state(&mut r);
        let (v, w, q, rr) = (nu[1], nu[2], nu[4], nu[5]);
        let a = drag_reference::integral(len, v, w, q, rr, 1e-15);
        let b = drag_reference::integral(len, v, w, q, rr, 1e-17);
        let norm = |x: &[f64; 4]| x[0].hypot(x[1]) + x[2].hypot(x[3]) / len;
        let diff = |x: &[f64; 4], y: &[f64; 4]| {
            (x[0] - y[0]).hypot(x[1] - y[1]) + (x[2] - y[2]).hypot(x[3] - y[3]) / len
        };
        let n = norm(&b).max(1e-300);
        worst_tight = worst_tight.max(diff(&a, &b) / n);
        // The substitution s = s* + e sinh u itself loses digits when s* or e is far beyond the
        // link (cancellation in s) or e is tiny (long u-range), so the cross-check is made
        // where the near-kink matters.
        let bb = q * q + rr * rr;
        let (s_star, e) = (-(v * rr - w * q) / bb, (v * q + w * rr).abs() / bb);
        if bb > 0.0 && e > 1e-6 * len && s_star.abs() < 10.0 * len && e < 10.0 * len {
            let c = drag_reference::integral_sinh(len, v, w, q, rr, 64);
            worst_sinh = worst_sinh.max(diff(&c, &b) / n);
        }
    }
    eprintln!("reference: 1e-15 vs 1e-17 {worst_tight:e}, adaptive vs sinh {worst_sinh:e}");
    assert!(worst_tight < 5e-15, "{worst_tight:e}");
    assert!(worst_sinh < 1e-13, "{worst_sinh:e}");
}

/// Cross-flow drag of `link_drag` against the high-precision reference over many random states:
/// kinks, near-kinks (minimum strip speed down to 1e-4 m/s), `s*` inside and outside the link,
/// pure translation, links of 0.05 m to 3 m. The error is measured on the cross-flow wrench,
/// `|Δ(f_y, f_z)| + |Δ(m_y, m_z)| / L` relative to `|(f_y, f_z)| + |(m_y, m_z)| / L`.
///
/// Measured worst: 3.9e-15 over these 20 000 states, 7.3e-15 over 10⁶ (`DRAG_CASES=1000000`),
/// both in the closed-form branch at (near-)kinks close to the middle of the link, where the
/// force nearly cancels: there half-ulp perturbations of the inputs alone move the wrench by
/// ≈ 2e-15 (checked with mpmath), so this is the conditioning of the integral. In the
/// quadrature branch (zeros of |v⊥|² far from the link): 8.6e-16 (9.3e-16 over 10⁶). The
/// tolerance, 1e-13, is ≈ 14–25× the worst. (The 2×8-point Gauss–Legendre split at
/// s* this replaced: worst 5.5e-6 over the same states, 1.0e-6 at v⊥ = (0.18 − 0.4 s, 0.02) on
/// link 1.)
#[test]
fn drag_quadrature_matches_high_precision_integration() {
    let h = Hydro {
        cdl: 0.0,
        cd1: 0.0,
        cd4: 0.0,
        ..Hydro::default()
    };
    let k = h.rho * 0.085 * h.cdc;
    let mut r = lcg(99);
    // Worst relative error: overall, and where the closed form / the quadrature branch is used.
    let mut worst = (0.0f64, Vector6::zeros(), 0.0);
    let (mut worst_near, mut worst_far) = (0.0f64, 0.0f64);
    let n_cases: usize = std::env::var("DRAG_CASES").map_or(20_000, |v| v.parse().unwrap());
    let mut check = |len: f64, nu: Vector6<f64>| {
        let l = drag_link(len);
        let got = link_drag(&l, &h, &nu);
        let want = drag_reference::integral(len, nu[1], nu[2], nu[4], nu[5], 1e-15);
        let (err, norm) = cross_flow_error(len, &got, &want, k);
        let rel = err / norm.max(1e-300);
        if rel > worst.0 {
            worst = (rel, nu, len);
        }
        // The branch criterion of link_drag: zeros of |v⊥|² within 3 half-lengths' ellipse.
        let (f0, f1) = (
            nu[1].hypot(nu[2]),
            (nu[1] + len * nu[5]).hypot(nu[2] - len * nu[4]),
        );
        if f0 + f1 < 3.0 * len * nu[4].hypot(nu[5]) {
            worst_near = worst_near.max(rel);
        } else {
            worst_far = worst_far.max(rel);
        }
    };
    for _ in 0..n_cases {
        let (len, nu) = random_drag_state(&mut r);
        check(len, nu);
    }
    // Hand-made cases: generic; an exact kink (dyadic numbers: v⊥(0.375) = 0 exactly); v⊥ = 0
    // at s = 0.363; the near-kink of MODEL.md's note (0.02 m/s at s* = 0.45 on link 1); kinks at
    // the two ends; pure rotation about the back end; pure translation.
    let cases = [
        (0.726, Vector6::new(0.0, 0.3, -0.2, 0.0, 0.1, 0.2)),
        (0.75, Vector6::new(0.0, 0.1875, 0.09375, 0.0, 0.25, -0.5)),
        (0.726, Vector6::new(0.0, 0.2, 0.0, 0.0, 0.0, -0.551)),
        (0.62, Vector6::new(0.0, 0.18, 0.02, 0.0, 0.0, -0.4)),
        (0.5, Vector6::new(0.0, 0.25, 0.0, 0.0, 0.0, -0.5)),
        (0.5, Vector6::new(0.0, 0.0, 0.0, 0.0, 0.4, -0.3)),
        (0.37, Vector6::new(0.0, 0.3, -0.1, 0.0, 0.0, 0.0)),
    ];
    for (len, nu) in cases {
        check(len, nu);
    }
    eprintln!(
        "worst relative cross-flow error {:e} (closed form {worst_near:e}, quadrature \
         {worst_far:e}) at L = {}, nu = {:?}",
        worst.0,
        worst.2,
        worst.1.as_slice()
    );
    assert!(worst.0 < 1e-13, "worst {:e}", worst.0);
    // Zero velocity gives exactly zero.
    assert_eq!(
        link_drag(&drag_link(0.5), &h, &Vector6::zeros()),
        Vector6::zeros()
    );
}

/// The cross-flow wrench is homogeneous of degree 2 in `ν`: scaling by powers of two from
/// 2⁻⁴⁵⁰ to 2⁴⁵⁰ (where cubes of the raw velocities would under- or overflow, though the wrench
/// does not) scales it by the square and stays finite (measured: exactly, the computation being
/// normalised by the size of the velocities).
#[test]
fn drag_is_homogeneous_at_extreme_scales() {
    let h = Hydro {
        cdl: 0.0,
        cd1: 0.0,
        cd4: 0.0,
        ..Hydro::default()
    };
    let mut r = lcg(7);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let (len, nu) = random_drag_state(&mut r);
        let l = drag_link(len);
        let base = link_drag(&l, &h, &nu);
        let norm = base.norm();
        for p in [-450, -300, -40, 40, 300, 450] {
            let c = 2f64.powi(p);
            let got = link_drag(&l, &h, &(nu * c));
            assert!(got.iter().all(|v| v.is_finite()));
            // Compare at the original scale (c² may over- or underflow).
            let back = got / c / c;
            worst = worst.max((back - base).norm() / norm.max(1e-300));
        }
    }
    eprintln!("homogeneity: worst {worst:e}");
    assert!(worst < 1e-14, "{worst:e}");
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
        let (angle, len) = (r() * 3.0, r());
        let j = aiauv_model::spatial::JointTransform::new(axis, angle, len);
        let g = j.to_transform();
        // Frame i+1: translate L along x, then rotate by the joint angle about the axis.
        let (s, c) = angle.sin_cos();
        let want = match axis {
            aiauv_model::JointAxis::Z => {
                nalgebra::Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
            }
            aiauv_model::JointAxis::Y => {
                nalgebra::Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
            }
        };
        assert!((g.r - want).amax() < 1e-15, "{axis:?}: {}", g.r);
        assert_eq!(g.p, Vector3::new(len, 0.0, 0.0));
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

/// A near-kink strip state: link length, the station `s*` of minimum strip speed (inside the
/// link, at an end, or just beyond), the minimum speed `d` (0: a kink; down to 1e-9 m/s), the
/// rotation rate and direction; as `(L, ν)`.
fn near_kink_state() -> impl Strategy<Value = (f64, Vector6<f64>)> {
    let len = prop::sample::select(vec![0.104, 0.37, 0.584, 0.62, 0.726, 1.0, 3.0]);
    let frac = prop_oneof![
        3 => 0.0..1.0f64,
        1 => Just(0.0),
        1 => Just(1.0),
        1 => Just(0.5),
        1 => (-1e-3..1e-3f64).prop_map(|e| 1.0 + e),
        1 => (-1e-3..1e-3f64).prop_map(|e| e),
    ];
    let d = prop_oneof![1 => Just(0.0), 3 => (-9.0..-1.0f64).prop_map(|e| 10f64.powf(e))];
    let omega = (-2.0..1.0f64).prop_map(|e| 10f64.powf(e));
    let th = -std::f64::consts::PI..std::f64::consts::PI;
    (len, frac, d, omega, th, any::<bool>()).prop_map(|(len, frac, d, omega, th, flip)| {
        let s_star = frac * len;
        let (bx, by) = (omega * th.cos(), omega * th.sin());
        let sign = if flip { -1.0 } else { 1.0 };
        let (nx, ny) = (-th.sin(), th.cos());
        let (v, w) = (sign * d * nx - s_star * bx, sign * d * ny - s_star * by);
        (len, Vector6::new(0.0, v, w, 0.0, -by, bx))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Cross-flow drag at kinks and near-kinks (the minimum strip speed down to 1e-9 m/s, on the
    /// link, at its ends or just beyond) against the high-precision reference. Tolerance as in
    /// `drag_quadrature_matches_high_precision_integration` (measured 7.3e-15 over 10⁶ states).
    #[test]
    fn drag_at_near_kinks_matches_high_precision_integration(state in near_kink_state()) {
        let (len, nu) = state;
        let h = Hydro { cdl: 0.0, cd1: 0.0, cd4: 0.0, ..Hydro::default() };
        let k = h.rho * 0.085 * h.cdc;
        let got = link_drag(&drag_link(len), &h, &nu);
        let want = drag_reference::integral(len, nu[1], nu[2], nu[4], nu[5], 1e-15);
        let (err, norm) = cross_flow_error(len, &got, &want, k);
        prop_assert!(err <= 1e-13 * norm, "relative {:e} at L = {len}, ν = {:?}", err / norm, nu.as_slice());
    }
}

/// `B(q)` is computed once per evaluation and kept: after an evaluation at another state it is
/// that state's, bit for bit what a fresh model gives there.
#[test]
fn thruster_matrix_follows_the_last_evaluation() {
    let (q1, q2) = ([0.3; 8], [-0.4, 0.2, 0.9, -0.1, 0.5, -0.6, 0.2, 0.7]);
    let (quat, zeta) = ([1.0, 0.0, 0.0, 0.0], [0.0; 14]);
    let mut d = dynamics(Effects::ALL);
    let (mut b1, mut b2, mut fresh) = (vec![0.0; 98], vec![0.0; 98], vec![0.0; 98]);
    d.evaluate(&quat, &q1, &zeta);
    d.thruster_matrix(&mut b1);
    d.evaluate(&quat, &q2, &zeta);
    d.thruster_matrix(&mut b2);
    let mut other = dynamics(Effects::ALL);
    other.evaluate(&quat, &q2, &zeta);
    other.thruster_matrix(&mut fresh);
    assert_eq!(b2, fresh);
    assert_ne!(b1, b2);
    // Asked again, the same.
    d.thruster_matrix(&mut b1);
    assert_eq!(b1, b2);
}

/// The Model/Data split: a clone shares the static description (one `DynamicsModel`) and owns
/// its workspace, so evaluating one instance leaves the other's last evaluation as it was, bit
/// for bit; and dynamics built from the shared model compute what the original does.
#[test]
fn clones_share_the_model_and_keep_their_own_data() {
    // The last evaluation's terms of an instance.
    let terms = |d: &Dynamics| {
        (
            d.m().to_vec(),
            d.c_zeta().to_vec(),
            d.d_zeta().to_vec(),
            d.g().to_vec(),
        )
    };
    let mut a = dynamics(Effects::ALL);
    let s = random_state(11);
    a.evaluate(&s.quat, &s.q, &s.zeta);
    let before = terms(&a);
    let mut b = a.clone();
    assert!(std::sync::Arc::ptr_eq(a.model(), b.model()));
    let t = random_state(12);
    b.evaluate(&t.quat, &t.q, &t.zeta);
    assert_ne!(b.c_zeta(), &before.1[..], "b evaluated a different state");
    assert_eq!(before, terms(&a), "a's data untouched by b's evaluation");
    let mut c = Dynamics::from_model(std::sync::Arc::clone(a.model()));
    c.evaluate(&s.quat, &s.q, &s.zeta);
    assert_eq!(before, terms(&c));
}
