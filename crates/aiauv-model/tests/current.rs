//! The vehicle in an ocean current (docs/current.md) against independent truths: still water is
//! today's evaluation; a body held in a steady current feels the drag of the relative velocity;
//! a free neutrally buoyant vehicle ends drifting with the water; a constant current is a
//! Galilean shift of the initial velocity; a neutrally buoyant body of the water's density
//! follows an accelerating current (the Froude–Krylov and added-mass terms together); the
//! Gauss–Markov draw has the process's variance and autocorrelation.

use aiauv_model::current::{Current, GaussMarkov};
use aiauv_model::dynamics::{link_drag, quat_to_matrix};
use aiauv_model::{CurrentAt, Dynamics, Effects, Vehicle};
use nalgebra::{DVector, Matrix3, Vector3, Vector6};

const N: usize = 8;
const DOF: usize = 14;
/// `[p (3), Q (4), q (8), ζ (14)]`.
const DIM: usize = 7 + N + DOF;

fn lcg(seed: u64) -> impl FnMut() -> f64 {
    // This file's own mixing of the seed into the state (its draws kept).
    test_support::lcg_from_state(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
}

fn unit_quat(r: &mut impl FnMut() -> f64) -> [f64; 4] {
    aiauv_model::quaternion::normalised(&[r(), r(), r(), r()])
}

/// `ẏ` of the free vehicle under joint torques `tau_q`, in the current `current(t, y)`.
fn rhs(
    d: &mut Dynamics,
    t: f64,
    y: &[f64],
    tau_q: &[f64; N],
    current: &impl Fn(f64, &[f64]) -> CurrentAt,
    dy: &mut [f64],
) {
    let qt = &y[3..7];
    let quat = aiauv_model::quaternion::normalised(qt);
    let zeta = &y[7 + N..];
    let r = quat_to_matrix(&quat);
    let pd = r * Vector3::new(zeta[0], zeta[1], zeta[2]);
    dy[..3].copy_from_slice(pd.as_slice());
    let (w, x, yy, z) = (quat[0], quat[1], quat[2], quat[3]);
    let (ox, oy, oz) = (zeta[3], zeta[4], zeta[5]);
    dy[3] = 0.5 * (-x * ox - yy * oy - z * oz);
    dy[4] = 0.5 * (w * ox + yy * oz - z * oy);
    dy[5] = 0.5 * (w * oy + z * ox - x * oz);
    dy[6] = 0.5 * (w * oz + x * oy - yy * ox);
    dy[7..7 + N].copy_from_slice(&zeta[6..]);
    let at = current(t, y);
    d.evaluate_in_current(&quat, &y[7..7 + N], zeta, &at);
    let mut tau = [0.0; DOF];
    tau[6..].copy_from_slice(tau_q);
    d.forward(&tau, &mut dy[7 + N..]).unwrap();
}

/// Classical RK4 over `[0, t_end]` with step `h`; torques `tau(t)`.
fn rk4(
    d: &mut Dynamics,
    y0: &[f64],
    t_end: f64,
    h: f64,
    tau: &impl Fn(f64) -> [f64; N],
    current: &impl Fn(f64, &[f64]) -> CurrentAt,
) -> Vec<f64> {
    let steps = (t_end / h).round() as usize;
    let mut y = y0.to_vec();
    let (mut k1, mut k2, mut k3, mut k4) = ([0.0; DIM], [0.0; DIM], [0.0; DIM], [0.0; DIM]);
    let mut s = [0.0; DIM];
    for k in 0..steps {
        let t = k as f64 * h;
        rhs(d, t, &y, &tau(t), current, &mut k1);
        (0..DIM).for_each(|i| s[i] = y[i] + 0.5 * h * k1[i]);
        rhs(d, t + 0.5 * h, &s, &tau(t + 0.5 * h), current, &mut k2);
        (0..DIM).for_each(|i| s[i] = y[i] + 0.5 * h * k2[i]);
        rhs(d, t + 0.5 * h, &s, &tau(t + 0.5 * h), current, &mut k3);
        (0..DIM).for_each(|i| s[i] = y[i] + h * k3[i]);
        rhs(d, t + h, &s, &tau(t + h), current, &mut k4);
        (0..DIM).for_each(|i| y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    y
}

/// The state at rest, straight, level, at the origin.
fn at_rest() -> Vec<f64> {
    let mut y = vec![0.0; DIM];
    y[3] = 1.0;
    y
}

/// The largest relative twist `|ν_i − (R_iᵀ v_c, 0)|` over the links at state `y` (from the
/// link twists and orientations of an evaluation in still water: the kinematics only).
fn largest_relative_twist(d: &mut Dynamics, y: &[f64], vc: &Vector3<f64>) -> f64 {
    let qt = &y[3..7];
    let quat = aiauv_model::quaternion::normalised(qt);
    d.evaluate(&quat, &y[7..7 + N], &y[7 + N..]);
    (0..N + 1)
        .map(|i| {
            let c = d.link_orientations()[i].transpose() * vc;
            (d.twists()[i] - Vector6::new(c.x, c.y, c.z, 0.0, 0.0, 0.0)).amax()
        })
        .fold(0.0, f64::max)
}

#[test]
fn still_water_takes_todays_evaluation() {
    let mut r = lcg(1);
    let (mut a, mut b) = (
        Dynamics::new(Vehicle::paper(-0.0425)).unwrap(),
        Dynamics::new(Vehicle::paper(-0.0425)).unwrap(),
    );
    for _ in 0..20 {
        let quat = unit_quat(&mut r);
        let q: Vec<f64> = (0..N).map(|_| r()).collect();
        let zeta: Vec<f64> = (0..DOF).map(|_| r()).collect();
        let tau: Vec<f64> = (0..DOF).map(|_| 10.0 * r()).collect();
        // b was in a current before: nothing of it may remain.
        let c = CurrentAt::uniform(Vector3::new(0.3, 0.1, 0.0), Vector3::new(0.0, 0.2, 0.0));
        b.evaluate_in_current(&quat, &q, &zeta, &c);
        a.evaluate(&quat, &q, &zeta);
        b.evaluate_in_current(&quat, &q, &zeta, &CurrentAt::default());
        assert!(b.current_force().is_none());
        assert_eq!(a.c_zeta(), b.c_zeta());
        assert_eq!(a.d_zeta(), b.d_zeta());
        assert_eq!(a.g(), b.g());
        assert_eq!(a.m(), b.m());
        let (mut x, mut y) = ([0.0; DOF], [0.0; DOF]);
        a.forward(&tau, &mut x).unwrap();
        b.forward(&tau, &mut y).unwrap();
        assert_eq!(x, y);
    }
}

/// Held fixed (ζ = 0) in a steady current, each link feels `d_i(−R_iᵀ v_c, 0)`: the existing
/// drag function at minus the current, assembled here through the Jacobians from their
/// definition and the link orientations of the chain's own forward kinematics. Besides the
/// drag the water exerts only the Munk moment of the added mass (`−ad_{ν_r}ᵀ M_A ν_r`), and no
/// force of acceleration. Measured: drag within 4e-16 of the largest entry, Munk within 2e-16
/// (tolerance 1e-13 for both).
#[test]
fn a_body_held_in_a_steady_current_feels_the_drag_of_the_relative_velocity() {
    let v = Vehicle::paper(-0.0425);
    let chain = v.chain();
    let mut d = Dynamics::new(v.clone()).unwrap();
    let mut pose = chain.new_pose();
    let mut r = lcg(2);
    let (mut worst_d, mut worst_c) = (0.0_f64, 0.0_f64);
    for _ in 0..50 {
        let quat = unit_quat(&mut r);
        let q: Vec<f64> = (0..N).map(|_| 1.2 * r()).collect();
        let vc = Vector3::new(r(), r(), r()) * 0.5;
        d.evaluate_in_current(
            &quat,
            &q,
            &[0.0; DOF],
            &CurrentAt::uniform(vc, Vector3::zeros()),
        );
        chain.pose_into(&q, &mut pose);
        let r0 = quat_to_matrix(&quat);
        let jac = d.jacobians(&q);
        let (mut want_d, mut want_c) = (DVector::zeros(DOF), DVector::zeros(DOF));
        for (i, l) in v.links.iter().enumerate() {
            let ri: Matrix3<f64> = r0 * pose.rotations[i];
            let c = ri.transpose() * vc;
            let nu_r = Vector6::new(-c.x, -c.y, -c.z, 0.0, 0.0, 0.0);
            let fd = link_drag(l, &v.hydro, &nu_r);
            let ma = aiauv_model::dynamics::link_added_mass(l, 1000.0, 1.0, 0.2);
            let fc = aiauv_model::spatial::coadjoint_neg(&nu_r, &(ma * nu_r));
            want_d += jac[i].transpose() * DVector::from_column_slice(fd.as_slice());
            want_c += jac[i].transpose() * DVector::from_column_slice(fc.as_slice());
        }
        let scale = want_d.amax().max(want_c.amax());
        let got_d = DVector::from_column_slice(d.d_zeta());
        let got_c = DVector::from_column_slice(d.c_zeta());
        worst_d = worst_d.max((got_d - want_d).amax() / scale);
        worst_c = worst_c.max((got_c - want_c).amax() / scale);
        assert!(d.current_force().unwrap().iter().all(|f| *f == 0.0));
    }
    assert!(worst_d < 1e-13, "drag off by {worst_d:e}");
    assert!(worst_c < 1e-13, "Munk moment off by {worst_c:e}");
}

/// The drag in a current at twist ζ is the still-water drag at ζ shifted by minus the current
/// (a pure translation `(R_0ᵀ v_c, 0)` of the base is the same translation `(R_iᵀ v_c, 0)` of
/// every link), for any motion of the vehicle. Measured 3e-16 relative; tolerance 1e-13.
#[test]
fn drag_in_a_current_is_drag_at_the_shifted_velocity() {
    let mut d = Dynamics::new(Vehicle::paper(-0.0425)).unwrap();
    let mut r = lcg(3);
    let mut worst = 0.0_f64;
    for _ in 0..50 {
        let quat = unit_quat(&mut r);
        let q: Vec<f64> = (0..N).map(|_| 1.2 * r()).collect();
        let zeta: Vec<f64> = (0..DOF).map(|_| r()).collect();
        let vc = Vector3::new(r(), r(), r()) * 0.5;
        d.evaluate_in_current(&quat, &q, &zeta, &CurrentAt::uniform(vc, Vector3::zeros()));
        let got = d.d_zeta().to_vec();
        let c = quat_to_matrix(&quat).transpose() * vc;
        let mut shifted = zeta.clone();
        (0..3).for_each(|k| shifted[k] -= c[k]);
        d.evaluate(&quat, &q, &shifted);
        let scale = d.d_zeta().iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for k in 0..DOF {
            worst = worst.max((got[k] - d.d_zeta()[k]).abs() / scale);
        }
    }
    assert!(worst < 1e-13, "{worst:e}");
}

/// Released at rest, straight, in a uniform constant current of 0.2 m/s (across and along the
/// vehicle, and down), joints free (zero torque), every effect on: the water drags the vehicle
/// along until it drifts with it. The slowest mode is the axial one (linear drag
/// `β = 0.1`), so the run is long. Measured at t = 600 s (RK4, h = 0.02 s): largest relative
/// link twist 4.7e-15 m/s from 0.14, the base's world velocity within 3.7e-15 m/s of the
/// current (rounding: the drift is an equilibrium the integration keeps exactly).
#[test]
fn a_free_neutrally_buoyant_vehicle_ends_moving_with_the_current() {
    let mut d = Dynamics::new(Vehicle::paper(-0.0425)).unwrap();
    let vc = Vector3::new(0.12, 0.14, -0.08);
    let current = move |_t: f64, _y: &[f64]| CurrentAt::uniform(vc, Vector3::zeros());
    let y0 = at_rest();
    let start = largest_relative_twist(&mut d, &y0, &vc);
    let y = rk4(&mut d, &y0, 600.0, 0.02, &|_| [0.0; N], &current);
    let end = largest_relative_twist(&mut d, &y, &vc);
    let n = (y[3..7].iter().map(|v| v * v).sum::<f64>()).sqrt();
    let quat = [y[3] / n, y[4] / n, y[5] / n, y[6] / n];
    let base = quat_to_matrix(&quat) * Vector3::new(y[7 + N], y[8 + N], y[9 + N]);
    eprintln!(
        "relative twist {start:e} -> {end:e}; base drift error {:e}",
        (base - vc).amax()
    );
    assert!(start > 0.1);
    assert!(end < 1e-12, "{end:e}");
    assert!((base - vc).amax() < 1e-12);
}

/// A uniform constant current `v_c` is a Galilean shift: the vehicle started with the base twist
/// `ζ_0 + (R_0ᵀ v_c, 0)` in the current moves as the one started with `ζ_0` in still water,
/// seen from a frame drifting with the water (`p − v_c t`, the same attitude and joints, twist
/// less `(R_0ᵀ v_c, 0)`), with every effect on and the joints driven. The two runs are two
/// different discretisations of one motion, so they agree to the integration error: halving
/// the step divides their distance by ≈ 2⁴ (measured 9.0e-5 → 5.7e-6 at h = 0.005 → 0.0025 over
/// 5 s, ratio 15.96: the light distal links with free joints make the motion fast), where a
/// model that is not Galilean invariant would leave a distance that does not shrink with the
/// step.
#[test]
fn a_constant_current_is_a_galilean_shift_of_the_initial_velocity() {
    let mut d = Dynamics::new(Vehicle::paper(-0.0425)).unwrap();
    let vc = Vector3::new(0.25, -0.1, 0.05);
    let mut r = lcg(4);
    let mut y0 = at_rest();
    let quat = unit_quat(&mut r);
    y0[3..7].copy_from_slice(&quat);
    for k in 0..N {
        y0[7 + k] = 0.5 * r();
    }
    for k in 0..DOF {
        y0[7 + N + k] = 0.2 * r();
    }
    let mut y0c = y0.clone();
    let c0 = quat_to_matrix(&quat).transpose() * vc;
    (0..3).for_each(|k| y0c[7 + N + k] += c0[k]);
    let tau = |t: f64| std::array::from_fn(|k| 5.0 * (0.7 * t + k as f64).sin());
    let still = |_t: f64, _y: &[f64]| CurrentAt::default();
    let current = move |_t: f64, _y: &[f64]| CurrentAt::uniform(vc, Vector3::zeros());
    let t_end = 5.0;
    let distance = |d: &mut Dynamics, h: f64| {
        let a = rk4(d, &y0, t_end, h, &tau, &still);
        let b = rk4(d, &y0c, t_end, h, &tau, &current);
        let n = (b[3..7].iter().map(|v| v * v).sum::<f64>()).sqrt();
        let quat = [b[3] / n, b[4] / n, b[5] / n, b[6] / n];
        let c = quat_to_matrix(&quat).transpose() * vc;
        let mut e = 0.0_f64;
        for k in 0..DIM {
            let shift = match k {
                0..3 => vc[k] * t_end,
                k if (7 + N..10 + N).contains(&k) => c[k - 7 - N],
                _ => 0.0,
            };
            e = e.max((b[k] - shift - a[k]).abs());
        }
        e
    };
    let (coarse, fine) = (distance(&mut d, 0.005), distance(&mut d, 0.0025));
    eprintln!(
        "Galilean distance {coarse:e} -> {fine:e}, ratio {}",
        coarse / fine
    );
    assert!(fine < 1e-5, "{fine:e}");
    assert!((12.0..20.0).contains(&(coarse / fine)), "{}", coarse / fine);
}

/// A body of the water's density whose centres of mass and buoyancy coincide (z_g = 0) follows
/// an accelerating uniform current exactly: with `v = v_c(t)` the relative twist stays 0, and
/// the Froude–Krylov force `ρ V Dv_c/Dt` at the centre of buoyancy is exactly the rigid body's
/// `M_RB ν̇`. Drag off (with it on nothing changes: the relative velocity is 0). Released with
/// the water, in a current that swings and accelerates on all three axes for 10 s, the vehicle
/// drifts with it to the integration error (measured 1.1e-11 m/s at h = 0.01); without the
/// Froude–Krylov term (the water's acceleration set to zero, the added-mass term alone) it
/// lags by 0.63 m/s.
#[test]
fn a_neutrally_buoyant_body_follows_an_accelerating_current() {
    let mut v = Vehicle::paper(0.0);
    v.effects = Effects {
        drag: false,
        ..Effects::ALL
    };
    let mut d = Dynamics::new(v).unwrap();
    let w = 0.8;
    let field = move |t: f64| {
        (
            Vector3::new(0.3 * (w * t).sin(), 0.2 * (1.0 - (w * t).cos()), 0.02 * t),
            Vector3::new(0.3 * w * (w * t).cos(), 0.2 * w * (w * t).sin(), 0.02),
        )
    };
    let with_fk = move |t: f64, _y: &[f64]| {
        let (v, a) = field(t);
        CurrentAt::uniform(v, a)
    };
    let without_fk = move |t: f64, _y: &[f64]| {
        let (v, a) = field(t);
        CurrentAt {
            acceleration: Vector3::zeros(),
            ..CurrentAt::uniform(v, a)
        }
    };
    let t_end = 10.0;
    let (vc, _) = field(t_end);
    let y = rk4(&mut d, &at_rest(), t_end, 0.01, &|_| [0.0; N], &with_fk);
    let follows = largest_relative_twist(&mut d, &y, &vc);
    let y = rk4(&mut d, &at_rest(), t_end, 0.01, &|_| [0.0; N], &without_fk);
    let lags = largest_relative_twist(&mut d, &y, &vc);
    eprintln!("relative twist with FK {follows:e}, without {lags:e}");
    assert!(follows < 1e-9, "{follows:e}");
    assert!(lags > 1e-2, "{lags:e}");
}

/// The Gauss–Markov draw over 20 000 seeds: at each of 4 nodes the sample variance is σ²
/// within 4 standard errors (σ² √(2/N): 4 %), and the autocorrelation at lags of 0.5, 1 and 2
/// time constants is `e^{−lag/T}` within 4 standard errors (√((1 + ρ²)/N) ≤ 1e-2: ±0.04); the
/// axes are uncorrelated (±4/√N). The draw is exact on the grid, so these hold for any step.
#[test]
fn the_gauss_markov_draw_has_the_variance_and_autocorrelation_of_the_process() {
    let (sigma, t_c, h) = ([0.05, 0.02, 0.01], 10.0, 1.0);
    let seeds = 20_000;
    let lags = [5usize, 10, 20];
    let nodes = [0usize, 3, 17, 40];
    let mut sq = [[0.0; 4]; 3];
    let mut prod = [[0.0; 3]; 3];
    let mut cross = 0.0;
    for seed in 0..seeds {
        let g = GaussMarkov::generate(sigma, t_c, h, 60.0, seed).unwrap();
        let x = g.nodes();
        for a in 0..3 {
            for (j, &k) in nodes.iter().enumerate() {
                sq[a][j] += x[k][a] * x[k][a];
            }
            for (j, &m) in lags.iter().enumerate() {
                prod[a][j] += x[3][a] * x[3 + m][a];
            }
        }
        cross += x[7][0] * x[7][1] / (sigma[0] * sigma[1]);
    }
    let nf = seeds as f64;
    for a in 0..3 {
        let s2 = sigma[a] * sigma[a];
        for j in 0..nodes.len() {
            let var = sq[a][j] / nf / s2;
            assert!(
                (var - 1.0).abs() < 4.0 * (2.0 / nf).sqrt(),
                "axis {a} node {j}: {var}"
            );
        }
        for (j, &m) in lags.iter().enumerate() {
            let rho = (-(m as f64) * h / t_c).exp();
            let got = prod[a][j] / nf / s2;
            let se = ((1.0 + rho * rho) / nf).sqrt();
            assert!(
                (got - rho).abs() < 4.0 * se,
                "axis {a} lag {m}: {got} vs {rho}"
            );
        }
    }
    assert!((cross / nf).abs() < 4.0 / nf.sqrt(), "{}", cross / nf);
}

/// The interpolant goes through the nodes, its rate is the derivative of its value (central
/// difference, measured 4e-10 relative), and both are continuous across the nodes (C¹: the
/// right-hand side of the equations of motion has no jump there). A seed gives the same draw
/// bit for bit; another seed another draw; a zero σ leaves its axis exactly still.
#[test]
fn the_current_is_smooth_deterministic_and_through_its_nodes() {
    let g = GaussMarkov::generate([0.05, 0.03, 0.0], 20.0, 1.0, 50.0, 11).unwrap();
    assert_eq!(
        g,
        GaussMarkov::generate([0.05, 0.03, 0.0], 20.0, 1.0, 50.0, 11).unwrap()
    );
    assert_ne!(
        g.nodes(),
        GaussMarkov::generate([0.05, 0.03, 0.0], 20.0, 1.0, 50.0, 12)
            .unwrap()
            .nodes()
    );
    let scale = 0.05 / 20.0;
    for k in 1..50 {
        let t = k as f64;
        let (v, _) = g.eval(t);
        for a in 0..3 {
            assert!((v[a] - g.nodes()[k][a]).abs() <= 1e-17, "node {k}");
        }
        let e = 1e-9;
        let (l, la) = g.eval(t - e);
        let (r, ra) = g.eval(t + e);
        for a in 0..3 {
            // Across the node the value moves by 2ε v̇ and the rate by 2ε v̈ (v̈ ~ σ/h²).
            assert!((r[a] - l[a] - 2.0 * e * la[a]).abs() < 1e-12 * scale);
            // (a piecewise-linear v would jump by ~σ/h = 20 scale here)
            assert!(
                (la[a] - ra[a]).abs() < 1e-6 * scale,
                "rate jumps at node {k}"
            );
        }
        let tm = t + 0.37;
        let h = 1e-5;
        let (_, rate) = g.eval(tm);
        let (p, m) = (g.eval(tm + h).0, g.eval(tm - h).0);
        for a in 0..3 {
            let fd = (p[a] - m[a]) / (2.0 * h);
            assert!((fd - rate[a]).abs() < 1e-6 * scale, "{fd} vs {}", rate[a]);
        }
        assert_eq!(g.eval(tm).0[2], 0.0);
    }
}

/// The depth profile and the Gauss–Markov part add up at the base's height: `at` against
/// its definition, and the rate seen while rising is the finite difference of the current
/// along the path `z(t) = z_0 + ż t`.
#[test]
fn the_current_along_a_path_is_its_total_derivative() {
    let c = Current {
        reference_z: -2.0,
        gradient: [0.01, -0.03],
        gauss_markov: Some(GaussMarkov::generate([0.05, 0.05, 0.02], 30.0, 1.5, 40.0, 5).unwrap()),
        ..Current::constant(Vector3::new(0.2, 0.1, 0.01))
    };
    let (z0, zd) = (-7.0, 0.4);
    let at = |t: f64| c.at(t, z0 + zd * t, zd);
    let h = 1e-5;
    for k in 0..30 {
        // Off the nodes (at a node the central difference sees the jump of v̈: an error ε/4 · Δv̈).
        let t = 0.9 * k as f64 + 0.37;
        let fd = (at(t + h).velocity - at(t - h).velocity) / (2.0 * h);
        assert!((fd - at(t).rate).amax() < 1e-9, "{fd} vs {}", at(t).rate);
        let gm = c.gauss_markov.as_ref().unwrap().eval(t);
        let dz = z0 + zd * t + 2.0;
        let want = Vector3::new(0.2 + 0.01 * dz, 0.1 - 0.03 * dz, 0.01) + Vector3::from(gm.0);
        assert!((at(t).velocity - want).amax() < 1e-15);
        // The water's own acceleration: ∂v/∂t plus its vertical velocity through the shear.
        let want = Vector3::from(gm.1) + Vector3::new(0.01, -0.03, 0.0) * want.z;
        assert!((at(t).acceleration - want).amax() < 1e-15);
    }
}

#[test]
fn bad_gauss_markov_parameters_name_the_field() {
    let e = GaussMarkov::generate([0.05, -0.1, 0.0], 10.0, 1.0, 10.0, 1).unwrap_err();
    assert!(
        e.to_string().contains("current.gauss_markov.sigma[1]"),
        "{e}"
    );
    let e = GaussMarkov::generate([0.05; 3], 0.0, 1.0, 10.0, 1).unwrap_err();
    assert!(e.to_string().contains("time_constant"), "{e}");
    let e = GaussMarkov::generate([0.05; 3], 10.0, 1e-9, 10.0, 1).unwrap_err();
    assert!(e.to_string().contains("current.gauss_markov.step"), "{e}");
}
