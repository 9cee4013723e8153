//! Benchmarks: one controller evaluation (n = 8, the paper's weights) and one full case-1 run.
//!
//! `cargo bench -p aiauv-sim --bench case1`

use aiauv_sim::{Scenario, XiMode, prepare, run, simulate, simulate_sampled};

fn main() {
    divan::main();
}

/// `u*`, `w*`, `ξ̇` at one state: barrier weights at ξ (kinematics, collision function and its
/// gradient), Lemma 1 per joint, and the pull-back for ξ̇.
#[divan::bench]
fn controller_evaluate_n8(b: divan::Bencher) {
    let mut p = prepare(&Scenario::paper_case1()).unwrap();
    let x = p.x0();
    let XiMode::Search { from: xi, .. } = p.xi.clone() else {
        unreachable!()
    };
    // Two alternating points: the controller reuses an evaluation at the same point, and
    // this measures a new one each time.
    let mut xi2 = xi.clone();
    xi2[0] += 1e-9;
    let mut k = 0usize;
    b.bench_local(|| {
        k += 1;
        let z = if k.is_multiple_of(2) { &xi } else { &xi2 };
        p.game
            .evaluate(divan::black_box(&x), divan::black_box(z))
            .unwrap();
        divan::black_box(p.game.u()[0])
    });
}

/// The certificate (both inequalities (10), both forms) at one state.
#[divan::bench]
fn controller_certify_n8(b: divan::Bencher) {
    let mut p = prepare(&Scenario::paper_case1()).unwrap();
    let x = p.x0();
    let XiMode::Search { from: xi, .. } = p.xi.clone() else {
        unreachable!()
    };
    let mut xi2 = xi.clone();
    xi2[0] += 1e-9;
    let mut k = 0usize;
    b.bench_local(|| {
        k += 1;
        let z = if k.is_multiple_of(2) { &xi } else { &xi2 };
        divan::black_box(
            p.game
                .certify(divan::black_box(&x), divan::black_box(z))
                .unwrap(),
        )
    });
}

/// Case 1, 30 s simulated at the default (converged) tolerances, no output sampling beyond the
/// final time: the integration itself.
#[divan::bench(sample_count = 30)]
fn case1_integration_only(b: divan::Bencher) {
    let mut s = Scenario::paper_case1();
    s.simulation.dt_out = s.simulation.t_end;
    let p = prepare(&s).unwrap();
    let XiMode::Search { from: xi, .. } = p.xi.clone() else {
        unreachable!()
    };
    b.bench_local(|| divan::black_box(simulate(&p, &xi)));
}

/// Case 2 on the AIAUV (estimates 0.5 M, 0.5 C, 0.5 D), 30 s at the default tolerances, end to end.
#[divan::bench(sample_count = 20)]
fn case2_full_run(b: divan::Bencher) {
    let s = Scenario::paper_case2();
    b.bench_local(|| divan::black_box(run(&s).unwrap()));
}

/// Case 2 end to end recording the state alone (`simulation.columns = "state"`): 3001 samples
/// off the dense output, against `case2_integration_only`.
#[divan::bench(sample_count = 20)]
fn case2_full_run_state_columns(b: divan::Bencher) {
    let mut s = Scenario::paper_case2();
    s.simulation.columns = aiauv_sim::ColumnSet::State;
    b.bench_local(|| divan::black_box(run(&s).unwrap()));
}

/// Case 1 end to end recording the state alone, against `case1_integration_only`.
#[divan::bench(sample_count = 30)]
fn case1_full_run_state_columns(b: divan::Bencher) {
    let mut s = Scenario::paper_case1();
    s.simulation.columns = aiauv_sim::ColumnSet::State;
    b.bench_local(|| divan::black_box(run(&s).unwrap()));
}

/// Case 2 integration only (no sampling beyond the final time).
#[divan::bench(sample_count = 20)]
fn case2_integration_only(b: divan::Bencher) {
    let mut s = Scenario::paper_case2();
    s.simulation.dt_out = s.simulation.t_end;
    let p = prepare(&s).unwrap();
    let XiMode::Search { from: xi, .. } = p.xi.clone() else {
        unreachable!()
    };
    b.bench_local(|| divan::black_box(simulate(&p, &xi)));
}

/// Case 1 end to end as the CLI runs it: validation, ξ(0) search, integration, 3001 samples with
/// the certificate at each, summary.
#[divan::bench(sample_count = 30)]
fn case1_full_run(b: divan::Bencher) {
    let s = Scenario::paper_case1();
    b.bench_local(|| divan::black_box(run(&s).unwrap()));
}

/// Case 2 sampled-data at 1 kHz (30 000 controller calls, the plant integrated between them).
#[divan::bench(sample_count = 10)]
fn case2_sampled_1khz(b: divan::Bencher) {
    let p = prepare(&Scenario::paper_case2()).unwrap();
    let XiMode::Search { from: xi, .. } = p.xi.clone() else {
        unreachable!()
    };
    b.bench_local(|| divan::black_box(simulate_sampled(&p, &xi, 1000.0)));
}
