//! The matrix `C(q, ζ)` of (37) ([`Dynamics::coriolis_matrix`]): `C ζ` is the Newton–Euler
//! `c_zeta()`, `Ṁ − 2C` is skew-symmetric as a matrix, `C` is linear in `ζ` and in the link
//! inertias, and it equals an independent construction from the link Jacobians.
//!
//! All at random bent states of the paper's vehicle with every effect on (added mass in `M_i`).
//! Errors are measured relative to the largest entry of the matrix or vector compared against;
//! each tolerance is the measured worst over the cases here times a stated factor.

use aiauv_model::spatial::ad;
use aiauv_model::{Dynamics, Effects, Vehicle};
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

use test_support::lcg;

struct State {
    quat: [f64; 4],
    q: Vec<f64>,
    zeta: Vec<f64>,
}

/// Joint angles up to ±1.5 rad, velocities up to ±1 (scaled by `speed`).
fn random_state(r: &mut impl FnMut() -> f64, n: usize, speed: f64) -> State {
    let quat = aiauv_model::quaternion::normalised(&[r(), r(), r(), r()]);
    State {
        quat,
        q: (0..n).map(|_| 1.5 * r()).collect(),
        zeta: (0..6 + n).map(|_| speed * r()).collect(),
    }
}

fn paper() -> Dynamics {
    let mut v = Vehicle::paper(-0.0425);
    v.effects = Effects::ALL;
    Dynamics::new(v).unwrap()
}

/// A 4-link vehicle of the same kind with unequal links (as in tests/dynamics.rs).
fn small() -> Dynamics {
    let mut v = Vehicle::paper(-0.02);
    v.links.truncate(4);
    v.links[3].length = 0.5;
    v.axes = vec![
        aiauv_model::JointAxis::Y,
        aiauv_model::JointAxis::Z,
        aiauv_model::JointAxis::Y,
    ];
    v.thrusters.truncate(2);
    Dynamics::new(v).unwrap()
}

fn coriolis(d: &mut Dynamics, q: &[f64], zeta: &[f64]) -> DMatrix<f64> {
    let dof = d.dof();
    let mut c = vec![0.0; dof * dof];
    d.coriolis_matrix(q, zeta, &mut c);
    DMatrix::from_row_slice(dof, dof, &c)
}

fn mass(d: &mut Dynamics, q: &[f64]) -> DMatrix<f64> {
    let dof = d.dof();
    DMatrix::from_row_slice(dof, dof, d.mass_matrix(q))
}

/// `Ṁ = dM(q + t q̇)/dt` at t = 0 by a central difference with step `h`.
fn mdot_central(d: &mut Dynamics, q: &[f64], qd: &[f64], h: f64) -> DMatrix<f64> {
    let at = |t: f64| -> Vec<f64> { q.iter().zip(qd).map(|(a, b)| a + t * b).collect() };
    (mass(d, &at(h)) - mass(d, &at(-h))) / (2.0 * h)
}

/// The 6×6 matrix of `ad_ν` from `spatial::ad` applied to the unit twists (not `ad_matrix`).
fn ad_columns(nu: &Vector6<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(6, 6);
    for c in 0..6 {
        let mut e = Vector6::zeros();
        e[c] = 1.0;
        m.set_column(c, &DVector::from_column_slice(ad(nu, &e).as_slice()));
    }
    m
}

fn dm6(m: &Matrix6<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |r, c| m[(r, c)])
}

/// `J̇_i` from the closed-form column derivatives of the link Jacobians (no recursion, no finite
/// differences): column `c` of `J_i` is a joint (or base) twist `ξ_c` expressed in frame `i`,
/// constant in the frame it belongs to, so `ξ̇_c = [ξ_c, ν_rel] = ad_{ξ_c} ν_rel` with `ν_rel`
/// the twist of frame `i` relative to that frame: `Σ_{joint columns c' > c} ξ_{c'} q̇_{c'}` (for
/// the six base columns, all joint columns).
fn jdot_lie(js: &[DMatrix<f64>], zeta: &[f64]) -> Vec<DMatrix<f64>> {
    let dof = zeta.len();
    js.iter()
        .map(|j| {
            let col = |c: usize| Vector6::from_fn(|r, _| j[(r, c)]);
            let mut out = DMatrix::zeros(6, dof);
            for c in 0..dof {
                let mut rel = Vector6::zeros();
                for c2 in (c + 1).max(6)..dof {
                    rel += col(c2) * zeta[c2];
                }
                let d = ad(&col(c), &rel);
                out.set_column(c, &DVector::from_column_slice(d.as_slice()));
            }
            out
        })
        .collect()
}

/// `C = Σ J_iᵀ (M_i J̇_i + (M_i A_i − A_iᵀ M_i) J_i)` and `Ṁ = Σ (J̇_iᵀ M_i J_i + J_iᵀ M_i J̇_i)`
/// from `jacobians()`, [`jdot_lie`] and [`ad_columns`]: none of the recursions of
/// `coriolis_matrix`.
fn independent(d: &mut Dynamics, q: &[f64], zeta: &[f64]) -> (DMatrix<f64>, DMatrix<f64>) {
    let dof = d.dof();
    let js = d.jacobians(q);
    let jds = jdot_lie(&js, zeta);
    let z = DVector::from_column_slice(zeta);
    let mut c = DMatrix::zeros(dof, dof);
    let mut mdot = DMatrix::zeros(dof, dof);
    for ((j, jd), mi) in js.iter().zip(&jds).zip(d.link_inertias()) {
        let mi = dm6(mi);
        let nu = j * &z;
        let a = ad_columns(&Vector6::from_column_slice(nu.as_slice()));
        c += j.transpose() * (&mi * jd + (&mi * &a - a.transpose() * &mi) * j);
        mdot += jd.transpose() * &mi * j + j.transpose() * &mi * jd;
    }
    (c, mdot)
}

fn amax(m: &DMatrix<f64>) -> f64 {
    m.amax()
}

/// (a) `C(q, ζ) ζ` equals the Newton–Euler `c_zeta()` of `evaluate`.
///
/// Measured worst `|Cζ − c_zeta|_∞ / |c_zeta|_∞`: 2.3e-15 (paper vehicle, 300 states at unit and
/// ×5 speeds), 1.8e-15 (4-link vehicle); tolerance 5e-14.
#[test]
fn c_times_zeta_is_c_zeta() {
    let mut r = lcg(1);
    let mut worst = 0.0f64;
    for (mut d, n) in [(paper(), 8), (small(), 3)] {
        let mut worst_v = 0.0f64;
        for k in 0..300 {
            let s = random_state(&mut r, n, if k % 2 == 0 { 1.0 } else { 5.0 });
            d.evaluate(&s.quat, &s.q, &s.zeta);
            let cz = DVector::from_column_slice(d.c_zeta());
            let c = coriolis(&mut d, &s.q, &s.zeta);
            let got = &c * DVector::from_column_slice(&s.zeta);
            worst_v = worst_v.max((got - &cz).amax() / cz.amax());
        }
        eprintln!("(a) dof {}: worst {worst_v:e}", d.dof());
        worst = worst.max(worst_v);
    }
    assert!(worst < 5e-14, "{worst:e}");
}

/// (b) `Ṁ − 2C` is skew-symmetric, with `Ṁ` a central finite difference of `mass_matrix` along
/// `q̇`. The finite difference is Richardson-extrapolated, `Ṁ_R(h) = (4 Ṁ_h − Ṁ_2h)/3` with
/// h = 1e-3 (error O(h⁴)); its error is estimated per state as `|Ṁ_R(h) − Ṁ_R(h/2)|_∞`, and the
/// symmetric part of `Ṁ_R(h) − 2C` may only show that much.
///
/// Measured over 200 states (paper vehicle): symmetric part at most 1.4e-11 of `|Ṁ|_∞`, the
/// finite-difference error estimate at most 1.4e-11, their ratio per state at most 1.9; the skew
/// part is of the size of `Ṁ` (the test is not trivially zero). Tolerance: 20 × the state's
/// estimate + 1e-12 `|Ṁ|_∞`. (`C' = Σ J_iᵀ (M_i J̇_i − ad_{ν_i}ᵀ M_i J_i)`, which has the same
/// `C'ζ`, fails here with a symmetric part of ≈ 2e2.)
#[test]
fn mdot_minus_2c_is_skew_symmetric() {
    let mut d = paper();
    let mut r = lcg(2);
    let (mut worst_sym, mut worst_est, mut worst_ratio) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..200 {
        let s = random_state(&mut r, 8, 1.0);
        let qd = &s.zeta[6..];
        let c = coriolis(&mut d, &s.q, &s.zeta);
        let h = 1e-3;
        let (m1, m2, m4) = (
            mdot_central(&mut d, &s.q, qd, h / 2.0),
            mdot_central(&mut d, &s.q, qd, h),
            mdot_central(&mut d, &s.q, qd, 2.0 * h),
        );
        let rich_h = (&m2 * 4.0 - &m4) / 3.0;
        let rich_half = (&m1 * 4.0 - &m2) / 3.0;
        let scale = amax(&rich_half);
        let est = amax(&(&rich_h - &rich_half));
        let x = &rich_h - &c * 2.0;
        let sym = amax(&(&x + x.transpose())) / 2.0;
        let skew = amax(&(&x - x.transpose())) / 2.0;
        assert!(skew > 0.1 * scale, "skew part {skew:e} vs |Ṁ| {scale:e}");
        assert!(
            sym <= 20.0 * est + 1e-12 * scale,
            "symmetric part {sym:e}, finite-difference error ≈ {est:e}"
        );
        worst_sym = worst_sym.max(sym / scale);
        worst_est = worst_est.max(est / scale);
        worst_ratio = worst_ratio.max(sym / est);
    }
    eprintln!("(b) sym {worst_sym:e}, FD estimate {worst_est:e}, max ratio {worst_ratio}");
}

/// (c) `C` is linear in `ζ`: `C(aζ) = a C(ζ)`, `C(ζ₁ + ζ₂) = C(ζ₁) + C(ζ₂)`; and in the link
/// inertias: `with_scales(0.5, ·)` gives `0.5 C`. Measured worst over 200 states (relative to
/// `|C|_∞`): 8.9e-16 (homogeneity), 1.2e-15 (additivity), 0 (inertia scale, a power of two);
/// tolerance 2e-14.
#[test]
fn c_is_linear_in_zeta_and_in_the_inertias() {
    let mut d = paper();
    let mut v = Vehicle::paper(-0.0425);
    v.effects = Effects::ALL;
    let mut half = Dynamics::with_scales(v, 0.5, 1.0).unwrap();
    let mut r = lcg(3);
    let (mut w_hom, mut w_add, mut w_scale) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..200 {
        let s = random_state(&mut r, 8, 1.0);
        let z2: Vec<f64> = (0..14).map(|_| r()).collect();
        let c1 = coriolis(&mut d, &s.q, &s.zeta);
        let n = amax(&c1);
        for a in [-1.7, 3.0, 0.25] {
            let za: Vec<f64> = s.zeta.iter().map(|v| a * v).collect();
            let ca = coriolis(&mut d, &s.q, &za);
            w_hom = w_hom.max(amax(&(ca - &c1 * a)) / (n * f64::abs(a)));
        }
        let c2 = coriolis(&mut d, &s.q, &z2);
        let zs: Vec<f64> = s.zeta.iter().zip(&z2).map(|(a, b)| a + b).collect();
        let cs = coriolis(&mut d, &s.q, &zs);
        w_add = w_add.max(amax(&(cs - &c1 - &c2)) / amax(&(&c1 + &c2)).max(n));
        let ch = coriolis(&mut half, &s.q, &s.zeta);
        w_scale = w_scale.max(amax(&(ch - &c1 * 0.5)) / n);
    }
    eprintln!("(c) homogeneity {w_hom:e}, additivity {w_add:e}, inertia scale {w_scale:e}");
    assert!(w_hom < 2e-14, "{w_hom:e}");
    assert!(w_add < 2e-14, "{w_add:e}");
    assert!(w_scale < 2e-14, "{w_scale:e}");
}

/// (d) `C` equals the independent construction from `jacobians()` with `J̇_i` from the Lie-bracket
/// column derivatives (checked here against `bias_accelerations()`, `J̇_i ζ` of the Newton–Euler
/// recursion), which also gives `Ṁ` without finite differences: with it `Ṁ − 2C` is
/// skew-symmetric to rounding, and that `Ṁ` matches the Richardson finite difference.
///
/// Measured worst over 200 states per vehicle (relative to `|C|_∞`, `|J̇ζ|_∞`, `|C|_∞`, `|Ṁ|_∞`):
/// `C` 7.1e-16, `J̇ζ` 1.9e-15, symmetric part of `Ṁ_lie − 2C` 7.1e-16, `Ṁ_lie` vs the
/// Richardson finite difference 1.8e-11 (the finite difference's error, see (b)). Tolerances
/// 2e-14, 5e-14, 2e-14, 1e-9.
#[test]
fn c_matches_an_independent_construction() {
    let mut r = lcg(4);
    let (mut w_c, mut w_b, mut w_sym, mut w_fd) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (mut d, n) in [(paper(), 8), (small(), 3)] {
        for _ in 0..200 {
            let s = random_state(&mut r, n, 1.0);
            d.evaluate(&s.quat, &s.q, &s.zeta);
            let bias: Vec<Vector6<f64>> = d.bias_accelerations().to_vec();
            let c = coriolis(&mut d, &s.q, &s.zeta);
            let (c_ind, mdot) = independent(&mut d, &s.q, &s.zeta);
            w_c = w_c.max(amax(&(&c - &c_ind)) / amax(&c));
            let js = d.jacobians(&s.q);
            let z = DVector::from_column_slice(&s.zeta);
            for (jd, b) in jdot_lie(&js, &s.zeta).iter().zip(&bias) {
                let got = jd * &z;
                let b = DVector::from_column_slice(b.as_slice());
                w_b = w_b.max((got - &b).amax() / b.amax().max(1e-300));
            }
            let x = &mdot - &c * 2.0;
            w_sym = w_sym.max(amax(&(&x + x.transpose())) / 2.0 / amax(&c));
            let qd = &s.zeta[6..];
            let h = 1e-3;
            let fd = (mdot_central(&mut d, &s.q, qd, h) * 4.0
                - mdot_central(&mut d, &s.q, qd, 2.0 * h))
                / 3.0;
            w_fd = w_fd.max(amax(&(&fd - &mdot)) / amax(&mdot));
        }
    }
    eprintln!("(d) C {w_c:e}, J̇ζ {w_b:e}, sym(Ṁ_lie − 2C) {w_sym:e}, Ṁ_lie vs FD {w_fd:e}");
    assert!(w_c < 2e-14, "{w_c:e}");
    assert!(w_b < 5e-14, "{w_b:e}");
    assert!(w_sym < 2e-14, "{w_sym:e}");
    assert!(w_fd < 1e-9, "{w_fd:e}");
}
