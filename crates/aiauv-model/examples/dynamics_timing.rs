//! Times our rigid mass matrix and forward dynamics, and the full hydrodynamic forward dynamics,
//! with the same loop as `scripts/pinocchio_bench.cpp` (200 000 calls, median of 11 rounds), and
//! prints JSON. `scripts/bench_vs_pinocchio.sh` runs the two alternately.

use aiauv_model::{Dynamics, Effects, Vehicle};
use std::hint::black_box;
use std::time::Instant;

fn median_ns(mut f: impl FnMut()) -> f64 {
    let reps = 200_000;
    let mut rounds: Vec<f64> = (0..11)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..reps {
                f();
            }
            t0.elapsed().as_nanos() as f64 / reps as f64
        })
        .collect();
    rounds.sort_by(f64::total_cmp);
    rounds[rounds.len() / 2]
}

fn main() {
    let quat = [0.9, 0.1, -0.3, 0.2];
    let q = [0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6, -0.1];
    let zeta = [
        0.1, -0.2, 0.3, 0.05, -0.1, 0.2, 0.3, -0.3, 0.2, 0.1, -0.2, 0.4, 0.1, -0.1,
    ];
    let tau = [
        1.0, -2.0, 0.5, 0.3, -0.4, 0.2, 1.0, -1.0, 0.5, 0.2, -0.3, 0.7, 0.1, -0.2,
    ];
    let make = |fx: Effects| {
        let mut v = Vehicle::paper(-0.0425);
        v.effects = fx;
        Dynamics::new(v).expect("valid")
    };
    let mut rigid = make(Effects::RIGID);
    let mut full = make(Effects::ALL);
    let mut acc = [0.0; 14];
    let crba = median_ns(|| {
        black_box(rigid.mass_matrix(black_box(&q))[0]);
    });
    let fd = median_ns(|| {
        rigid.evaluate(&quat, black_box(&q), black_box(&zeta));
        rigid.forward(&tau, &mut acc).expect("SPD");
        black_box(acc[0]);
    });
    let hydro = median_ns(|| {
        full.evaluate(&quat, black_box(&q), black_box(&zeta));
        full.forward(&tau, &mut acc).expect("SPD");
        black_box(acc[0]);
    });
    println!(
        "{{\"mass_matrix_ns\": {crba:.1}, \"forward_rigid_ns\": {fd:.1}, \"forward_hydrodynamic_ns\": {hydro:.1}}}"
    );
}
