//! The sampled-data loop against the continuous one on the paper's case 2 (30 s, the scenario's
//! 3 001 output samples in every run): the adaptive integrator restarted at every call, and
//! fixed RK4 steps a period (`simulation.held_integrator = "rk4"`).
//!
//! `nice -n 10 cargo bench -p aiauv-sim --bench sampled`

use aiauv_sim::{
    HeldIntegratorKind, Prepared, Scenario, XiMode, prepare, simulate, simulate_sampled,
};

fn main() {
    divan::main();
}

fn case2(rate: Option<f64>, held: HeldIntegratorKind) -> (Prepared, Vec<f64>) {
    let mut s = Scenario::paper_case2();
    s.simulation.controller_rate = rate;
    s.simulation.held_integrator = held;
    let p = prepare(&s).unwrap();
    let XiMode::Search { from: xi, .. } = p.xi.clone() else {
        unreachable!()
    };
    (p, xi)
}

/// The continuous loop (ξ and the plant in one error-controlled ODE).
#[divan::bench(sample_count = 10)]
fn case2_continuous(b: divan::Bencher) {
    let (p, xi) = case2(None, HeldIntegratorKind::Adaptive);
    b.bench_local(|| divan::black_box(simulate(&p, &xi)));
}

/// Sampled-data, the run's Dormand–Prince restarted at every call (the default).
#[divan::bench(sample_count = 10, args = [200.0, 1000.0])]
fn case2_sampled_adaptive(b: divan::Bencher, rate: f64) {
    let (p, xi) = case2(Some(rate), HeldIntegratorKind::Adaptive);
    b.bench_local(|| divan::black_box(simulate_sampled(&p, &xi, rate)));
}

/// Sampled-data, fixed RK4 steps a period (as many as `held_tolerance` asks).
#[divan::bench(sample_count = 10, args = [200.0, 1000.0])]
fn case2_sampled_rk4(b: divan::Bencher, rate: f64) {
    let (p, xi) = case2(Some(rate), HeldIntegratorKind::Rk4);
    b.bench_local(|| divan::black_box(simulate_sampled(&p, &xi, rate)));
}
