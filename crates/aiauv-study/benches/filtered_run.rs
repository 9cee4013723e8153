//! The control step along a real run: every call of the robust safety filter with the
//! thrusters as inputs (case 2's estimates told within μ, δ ∈ [1.5, 2.5], braking rows, hard
//! torque limits) in sampled-data runs of `compare`'s scenes at 100 Hz, timed one by one:
//! median, 99th percentile and maximum over all the calls (the maximum is what a real-time loop
//! must budget for). Then what the slow calls did: of the calls above 100 µs and of the slowest
//! 1 %, how many were first calls, took more ξ substeps than the run's median call, solved the
//! filter's program more than once, or ran the QP past its median iterations (all its solves,
//! warm attempts given up included) — with the largest of each, so that a spike is named by its
//! cause.
//!
//! Every run is repeated [`REPEATS`] times (the work is deterministic: the same calls each
//! time). Beside the wall-clock maximum, which on a shared machine includes preemption and the
//! hypervisor's stalls, each call's *least* time over the repeats is its cost without
//! interference (interference only adds); the maximum of those is the worst-case cost of the
//! code. The last two configurations bound the work of a call — the ξ step at 5 substeps (the
//! typed outcome `XiTruncated` keeps the partial step), then also the QP at
//! [`QP_BUDGET`] iterations (`filter.max_qp_iterations`: a call out of it holds the last
//! inputs, `FilterReport::held`) — and count the calls that used the bound.
//!
//! Each configuration also shows its calls grouped by the ξ substeps they took, with each group's
//! median least time: the median call's cost is that of its group, one game evaluation a
//! substep above the calls that took one.
//!
//! `cargo bench -p aiauv-study --bench filtered_run` (for the real-time figures, on an otherwise
//! idle core: `chrt -f 50 taskset -c 1 target/release/deps/filtered_run-*`).

use aiauv_sim::{FilterSpec, UncertaintySpec, prepare, simulate_sampled};
use aiauv_study::compare::{AvoidMethod, compare_template};
use aiauv_study::scenes::random_scene;

/// The most ξ substeps a call may take (the fall-back keeps the partial step).
const SUBSTEPS: usize = 50;
/// The QP budget of the bounded configuration (iterations of all of a call's solves).
const QP_BUDGET: usize = 24;
/// Repeats of every run.
const REPEATS: usize = 3;

/// One call: its time (s), whether it was a run's first, and its work
/// (ξ substeps, solves, QP iterations, rows built).
type Call = (f64, bool, [usize; 4]);

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let k = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[k]
}

fn main() {
    let filter = FilterSpec {
        clearance: 0.005,
        uncertainty: UncertaintySpec {
            inertia: [1.5, 2.5],
            drag: [1.5, 2.5],
            thrust: 0.0,
        },
        braking: Some(0.5),
        ..FilterSpec::default()
    };
    let template = compare_template();
    // The last two: the same robust runs with the ξ step capped at 5 substeps, then the QP at
    // its budget too, to show what the caps bound.
    for (method, substeps, budget) in [
        (AvoidMethod::FilterThrusters, SUBSTEPS, None),
        (AvoidMethod::RobustThrusters, SUBSTEPS, None),
        (AvoidMethod::RobustObserverThrusters, SUBSTEPS, None),
        (AvoidMethod::RobustThrusters, 5, None),
        (AvoidMethod::RobustThrusters, 5, Some(QP_BUDGET)),
    ] {
        let mut all = Vec::new();
        let mut first = Vec::new();
        // (seconds, first call, [ξ substeps, solves, QP iterations, rows built]) of every call.
        let mut calls: Vec<Call> = Vec::new();
        // Each call's least time over the repeats.
        let mut least: Vec<f64> = Vec::new();
        let (mut held, mut truncated, mut stopped) = (0, 0, 0);
        for index in 0..6 {
            let scene = random_scene(&template, 2027, index).expect("a scene");
            let mut s = method.apply(&scene, &filter);
            s.simulation.controller_rate = Some(100.0);
            s.simulation.fallback = Some(2.0);
            s.simulation.xi_substeps = Some(substeps);
            if let Some(f) = s.filter.as_mut() {
                f.max_qp_iterations = budget;
            }
            let xi0 =
                s.xi.search_from
                    .clone()
                    .expect("compare's scenes search from ξ_0");
            s.xi.initial = Some(xi0.clone());
            s.xi.search_from = None;
            let prep = prepare(&s).expect("a valid scene");
            let out = simulate_sampled(&prep, &xi0, 100.0);
            let mut fastest = out.call_seconds.clone();
            for _ in 1..REPEATS {
                let again = simulate_sampled(&prep, &xi0, 100.0);
                assert_eq!(again.call_work, out.call_work, "the same work every time");
                for (a, b) in fastest.iter_mut().zip(&again.call_seconds) {
                    *a = a.min(*b);
                }
            }
            least.extend_from_slice(&fastest);
            let d = out.degraded.expect("a sampled-data run");
            held += d.filter_held;
            truncated += d.xi_truncated;
            stopped += usize::from(out.failure.is_some());
            first.push(out.call_seconds[0]);
            all.extend_from_slice(&out.call_seconds);
            for (k, (t, w)) in out.call_seconds.iter().zip(&out.call_work).enumerate() {
                calls.push((*t, k == 0, *w));
            }
        }
        all.sort_by(f64::total_cmp);
        let least_by_call = least.clone();
        least.sort_by(f64::total_cmp);
        let qp = budget.map_or("QP unbounded".to_string(), |b| format!("QP ≤ {b}"));
        println!(
            "{:<26} ξ ≤ {substeps:>2} substeps, {qp}, {} calls: median {:.1} µs, p99 {:.1} µs, max {:.1} µs \
             (first calls: {:.0}–{:.0} µs); least of {REPEATS}: median {:.1} µs, p99 {:.1} µs, max {:.1} µs; \
             ξ truncated {truncated}, inputs held {held}, runs stopped early {stopped} of 6",
            method.name(),
            all.len(),
            1e6 * percentile(&all, 0.5),
            1e6 * percentile(&all, 0.99),
            1e6 * all[all.len() - 1],
            1e6 * first.iter().copied().fold(f64::INFINITY, f64::min),
            1e6 * first.iter().copied().fold(0.0, f64::max),
            1e6 * percentile(&least, 0.5),
            1e6 * percentile(&least, 0.99),
            1e6 * least[least.len() - 1],
        );
        by_substeps(&calls, &least_by_call);
        spikes(&calls, 100e-6, "above 100 µs");
        let p99 = percentile(&all, 0.99);
        spikes(&calls, p99, "the slowest 1 %");
    }
}

/// A call's cost against its ξ step's work: the share of the calls that took 1, 2, … ξ substeps
/// and the median least time of each group (what one more game evaluation costs; the median
/// call is the group the median falls in).
fn by_substeps(calls: &[Call], least: &[f64]) {
    let mut groups = std::collections::BTreeMap::<usize, Vec<f64>>::new();
    for (c, t) in calls.iter().zip(least) {
        groups.entry(c.2[0].min(6)).or_default().push(*t);
    }
    let line: Vec<String> = groups
        .iter_mut()
        .map(|(k, v)| {
            v.sort_by(f64::total_cmp);
            let more = if *k == 6 { "≥" } else { "" };
            format!(
                "{more}{k}: {:.0} % at {:.1} µs",
                100.0 * v.len() as f64 / calls.len() as f64,
                1e6 * v[v.len() / 2]
            )
        })
        .collect();
    println!(
        "  by ξ substeps (share of calls, median least time): {}",
        line.join(", ")
    );
}

/// What the calls slower than `limit` did, against the median call's work.
fn spikes(calls: &[Call], limit: f64, what: &str) {
    let median = |k: usize| {
        let mut v: Vec<usize> = calls.iter().map(|c| c.2[k]).collect();
        v.sort_unstable();
        v[v.len() / 2]
    };
    let (xi, solves, iters) = (median(0), median(1), median(2));
    let slow: Vec<&Call> = calls.iter().filter(|c| c.0 > limit).collect();
    let count = |f: &dyn Fn(&Call) -> bool| slow.iter().filter(|c| f(c)).count();
    let most = |k: usize| slow.iter().map(|c| c.2[k]).max().unwrap_or(0);
    println!(
        "  {what}: {} calls — first calls {}, ξ substeps > median {xi}: {} (most {}), \
         program solved more than {solves}×: {} (most {}), QP iterations > median {iters}: {} \
         (most {}); none of these: {}",
        slow.len(),
        count(&|c| c.1),
        count(&|c| c.2[0] > xi),
        most(0),
        count(&|c| c.2[1] > solves),
        most(1),
        count(&|c| c.2[2] > iters),
        most(2),
        count(&|c| !c.1 && c.2[0] <= xi && c.2[1] <= solves && c.2[2] <= iters),
    );
}
