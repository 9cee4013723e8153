//! The free-floating plant along simulations: energy balance, momentum conservation, and the
//! geometric phase (MODEL.md checks 3–5).

use aiauv_model::{Dynamics, Effects, Vehicle};
use aiauv_sim::ode::{Method, Stepper};
use aiauv_sim::plant::{Actuation, Plant};
use nalgebra::Vector3;

/// Smooth joint torques, different per joint.
struct Wiggle(f64);
impl Actuation for Wiggle {
    fn inputs(&mut self, t: f64, _y: &[f64], _d: &Dynamics, tq: &mut [f64], tt: &mut [f64]) {
        for (i, v) in tq.iter_mut().enumerate() {
            *v = self.0 * (1.3 * t + 0.7 * i as f64).sin();
        }
        tt.iter_mut().for_each(|v| *v = 0.0);
    }
}

/// Computed torque that makes q follow q0 + Δ σ(t / T) exactly (σ a smooth 0→1 ramp).
struct Track {
    dq: Vec<f64>,
    period: f64,
    qdd: Vec<f64>,
    base: [f64; 6],
}
impl Track {
    fn sigma_dd(&self, t: f64) -> f64 {
        // σ(s) = s - sin(2πs)/(2π), σ'' = 2π sin(2πs) / T²
        let s = (t / self.period).clamp(0.0, 1.0);
        if t >= self.period {
            return 0.0;
        }
        2.0 * std::f64::consts::PI * (2.0 * std::f64::consts::PI * s).sin()
            / (self.period * self.period)
    }
}
impl Actuation for Track {
    fn inputs(&mut self, t: f64, _y: &[f64], d: &Dynamics, tq: &mut [f64], tt: &mut [f64]) {
        let a = self.sigma_dd(t);
        for i in 0..self.qdd.len() {
            self.qdd[i] = self.dq[i] * a;
        }
        d.joint_torques_for(&self.qdd, tq, &mut self.base).unwrap();
        tt.iter_mut().for_each(|v| *v = 0.0);
    }
}

fn integrate<A: Actuation>(
    plant: &mut Plant<A>,
    y0: &[f64],
    t_end: f64,
    tol: f64,
    mut each: impl FnMut(&Stepper, &mut Plant<A>),
) -> Vec<f64> {
    let mut s = Stepper::new(
        Method::Dopri5 {
            rtol: tol,
            atol: tol,
        },
        0.0,
        y0,
        1e-3,
    );
    while s.t() < t_end {
        s.step(plant, t_end).unwrap();
        each(&s, plant);
    }
    s.y().to_vec()
}

fn vehicle(effects: Effects) -> Vehicle {
    let mut v = Vehicle::paper(-0.0425);
    v.effects = effects;
    v
}

/// d/dt(½ζᵀMζ) = ζᵀ(τ - Dζ - g): the kinetic energy gained equals the work of torques, drag and
/// restoring forces, everything on.
#[test]
fn energy_balance_along_a_simulation() {
    let d = Dynamics::new(vehicle(Effects::ALL)).unwrap();
    // The energy is evaluated by a model of its own, apart from the plant's.
    let mut probe = d.clone();
    let mut plant = Plant::new(d, Wiggle(3.0));
    let l = plant.layout();
    let y0 = l.at_rest(&[0.2, -0.1, 0.5, 0.1, 0.4, -0.2, 0.3, 0.1]);
    let y = integrate(&mut plant, &y0, 6.0, 1e-11, |_, _| {});
    let mut ke = |y: &[f64]| {
        let zi = l.zeta();
        probe.evaluate(&y[3..7], &y[7..7 + l.n], &y[zi..zi + 6 + l.n]);
        probe.kinetic_energy(&y[zi..zi + 6 + l.n])
    };
    let (e0, e1) = (ke(&y0), ke(&y));
    let work = y[l.work()];
    assert!(e1 > 0.1, "the vehicle should be moving: KE = {e1}");
    // Measured: 5.4e-11 relative (the integration tolerance, 1e-11); tolerance 2e-9.
    eprintln!(
        "energy balance: {:e} (relative)",
        (e1 - e0 - work).abs() / (1.0 + e1)
    );
    assert!(
        (e1 - e0 - work).abs() < 2e-9 * (1.0 + e1),
        "ΔKE = {}, work = {work}",
        e1 - e0
    );
}

/// With D = 0, g = 0 and no thrust the total momentum (rigid + added mass) in the inertial frame
/// is conserved: from rest it stays zero while the joints move; from a moving start it is constant.
#[test]
fn momentum_conserved_free_floating() {
    let fx = Effects {
        added_mass: true,
        drag: false,
        restoring: false,
    };
    for moving in [false, true] {
        let d = Dynamics::new(vehicle(fx)).unwrap();
        let mut probe = d.clone();
        let mut plant = Plant::new(d, Wiggle(4.0));
        let l = plant.layout();
        let mut y0 = l.at_rest(&[0.3; 8]);
        if moving {
            for (k, v) in y0[l.zeta()..].iter_mut().take(14).enumerate() {
                *v = 0.2 * ((k as f64) * 0.9).cos();
            }
        }
        let mut momentum = |y: &[f64]| {
            let zi = l.zeta();
            probe.evaluate(&y[3..7], &y[7..15], &y[zi..zi + 14]);
            probe.momentum_world(&Vector3::new(y[0], y[1], y[2]), &y[zi..zi + 14])
        };
        let (p0, l0) = momentum(&y0);
        let mut worst: f64 = 0.0;
        let mut moved: f64 = 0.0;
        let y = integrate(&mut plant, &y0, 5.0, 1e-11, |s, _| {
            moved = moved.max((s.y()[7] - 0.3).abs());
        });
        let (p1, l1) = momentum(&y);
        worst = worst.max((p1 - p0).norm()).max((l1 - l0).norm());
        assert!(moved > 0.1, "joints should move");
        // Measured: 3.1e-9 from rest, 2.3e-10 moving (integration at 1e-11 over 5 s); the
        // tolerance, 1e-8, is kept: a lost Munk moment or added-mass term drifts by O(1).
        eprintln!(
            "momentum drift (moving = {moving}): {:e}",
            worst / (1.0 + p0.norm() + l0.norm())
        );
        assert!(
            worst < 1e-8 * (1.0 + p0.norm() + l0.norm()),
            "moving = {moving}: momentum drift {worst:e}"
        );
        if !moving {
            assert!(p0.norm() == 0.0 && l0.norm() == 0.0);
            // The base moved although the momentum stayed zero.
            assert!(y[0].abs() + y[1].abs() + y[2].abs() > 1e-3);
        }
    }
}

/// Drag and restoring forces off, from rest: the base attitude after a joint manoeuvre depends
/// only on the path in shape space, not on how fast it is followed (geometric phase). Running the
/// same path in 2 s and in 5 s gives the same (and a clearly rotated) attitude.
#[test]
fn final_attitude_depends_on_shape_path_not_timing() {
    let fx = Effects {
        added_mass: true,
        drag: false,
        restoring: false,
    };
    let q0 = vec![0.0; 8];
    let run = |dq: Vec<f64>, period: f64| {
        let d = Dynamics::new(vehicle(fx)).unwrap();
        let track = Track {
            dq: dq.clone(),
            period,
            qdd: vec![0.0; 8],
            base: [0.0; 6],
        };
        let mut plant = Plant::new(d, track);
        let l = plant.layout();
        let y0 = l.at_rest(&q0);
        let y = integrate(&mut plant, &y0, period + 0.5, 1e-11, |_, _| {});
        let qt: Vec<f64> = y[3..7].to_vec();
        let q_end: Vec<f64> = y[7..15].to_vec();
        (qt, q_end)
    };
    let dq = vec![0.8, 0.5, -0.6, 0.4, 0.7, -0.3, 0.5, 0.6];
    let (a, qa) = run(dq.clone(), 2.0);
    let (b, qb) = run(dq.clone(), 5.0);
    for i in 0..8 {
        assert!(
            (qa[i] - dq[i]).abs() < 1e-6 && (qb[i] - dq[i]).abs() < 1e-6,
            "tracking"
        );
    }
    let dist = |x: &[f64], y: &[f64]| {
        let dot: f64 = x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>().abs();
        (1.0 - dot.min(1.0)).sqrt()
    };
    assert!(
        dist(&a, &[1.0, 0.0, 0.0, 0.0]) > 1e-2,
        "the base should have rotated: {a:?}"
    );
    assert!(
        dist(&a, &b) < 1e-6,
        "timing changed the attitude: {a:?} vs {b:?}"
    );
}
