//! Mass matrix and forward dynamics of the paper's vehicle (14 degrees of freedom).
//!
//! `cargo bench -p aiauv-model --bench dynamics`; `scripts/bench_vs_pinocchio.sh` runs this and
//! Pinocchio's CRBA/ABA in C++ on the same rigid tree and prints the ratios.

use aiauv_model::{Dynamics, Effects, Vehicle};

fn main() {
    divan::main();
}

const QUAT: [f64; 4] = [0.9, 0.1, -0.3, 0.2];
const Q: [f64; 8] = [0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6, -0.1];
const ZETA: [f64; 14] = [
    0.1, -0.2, 0.3, 0.05, -0.1, 0.2, 0.3, -0.3, 0.2, 0.1, -0.2, 0.4, 0.1, -0.1,
];
const TAU: [f64; 14] = [
    1.0, -2.0, 0.5, 0.3, -0.4, 0.2, 1.0, -1.0, 0.5, 0.2, -0.3, 0.7, 0.1, -0.2,
];

fn dynamics(effects: Effects) -> Dynamics {
    let mut v = Vehicle::paper(-0.0425);
    v.effects = effects;
    Dynamics::new(v).unwrap()
}

/// Rigid mass matrix (composite rigid bodies), the counterpart of Pinocchio's CRBA.
#[divan::bench]
fn mass_matrix_rigid(b: divan::Bencher) {
    let mut d = dynamics(Effects::RIGID);
    b.bench_local(|| divan::black_box(d.mass_matrix(divan::black_box(&Q))[0]));
}

/// Rigid forward dynamics (CRBA + Newton–Euler + Cholesky), the counterpart of Pinocchio's ABA.
#[divan::bench]
fn forward_dynamics_rigid(b: divan::Bencher) {
    let mut d = dynamics(Effects::RIGID);
    let mut acc = [0.0; 14];
    b.bench_local(|| {
        d.evaluate(&QUAT, divan::black_box(&Q), divan::black_box(&ZETA));
        d.forward(&TAU, &mut acc).unwrap();
        divan::black_box(acc[0])
    });
}

/// Full hydrodynamic forward dynamics: added mass, Kirchhoff terms, strip-theory drag, restoring.
#[divan::bench]
fn forward_dynamics_hydrodynamic(b: divan::Bencher) {
    let mut d = dynamics(Effects::ALL);
    let mut acc = [0.0; 14];
    b.bench_local(|| {
        d.evaluate(&QUAT, divan::black_box(&Q), divan::black_box(&ZETA));
        d.forward(&TAU, &mut acc).unwrap();
        divan::black_box(acc[0])
    });
}

/// The same in an ocean current (relative-velocity hydrodynamics, the accelerating water's force),
/// the current evaluated at this instant from its depth profile and Gauss–Markov part.
#[divan::bench]
fn forward_dynamics_in_a_current(b: divan::Bencher) {
    use aiauv_model::current::{Current, GaussMarkov};
    let mut d = dynamics(Effects::ALL);
    let current = Current {
        gradient: [0.01, 0.0],
        gauss_markov: Some(GaussMarkov::generate([0.05, 0.05, 0.01], 10.0, 0.5, 100.0, 1).unwrap()),
        ..Current::constant(nalgebra::Vector3::new(0.2, 0.0, 0.0))
    };
    let mut acc = [0.0; 14];
    b.bench_local(|| {
        let at = current.at(divan::black_box(12.3), -3.0, 0.05);
        d.evaluate_in_current(&QUAT, divan::black_box(&Q), divan::black_box(&ZETA), &at);
        d.forward(&TAU, &mut acc).unwrap();
        divan::black_box(acc[0])
    });
}

/// Twists of one link for the drag bench: generic states, a kink inside the link, a near-kink
/// (minimum strip speed 0.02 m/s at s* = 0.45), pure translation, pure rotation.
const DRAG_TWISTS: [[f64; 6]; 6] = [
    [0.1, -0.2, 0.3, 0.05, -0.1, 0.2],
    [0.3, 0.4, -0.1, 0.2, 0.6, -0.3],
    [0.0, 0.2, 0.0, 0.0, 0.0, -0.4],
    [0.0, 0.18, 0.02, 0.0, 0.0, -0.4],
    [0.2, -0.3, 0.1, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.1, 0.4, 0.0],
];

/// The drag wrench of link 1 (strip-theory cross flow + axial, roll and linear terms), per call
/// averaged over [`DRAG_TWISTS`].
#[divan::bench]
fn link_drag(b: divan::Bencher) {
    let v = Vehicle::paper(-0.0425);
    let twists = DRAG_TWISTS.map(|t| nalgebra::Vector6::from_row_slice(&t));
    b.counter(divan::counter::ItemsCount::new(twists.len()))
        .bench_local(|| {
            let mut acc = 0.0;
            for nu in &twists {
                acc +=
                    aiauv_model::dynamics::link_drag(&v.links[0], &v.hydro, divan::black_box(nu))
                        [5];
            }
            divan::black_box(acc)
        });
}

/// The matrix C(q, ζ) (hydrodynamic vehicle: added mass in the link inertias).
#[divan::bench]
fn coriolis_matrix(b: divan::Bencher) {
    let mut d = dynamics(Effects::ALL);
    let mut c = [0.0; 14 * 14];
    b.bench_local(|| {
        d.coriolis_matrix(divan::black_box(&Q), divan::black_box(&ZETA), &mut c);
        divan::black_box(c[0])
    });
}
