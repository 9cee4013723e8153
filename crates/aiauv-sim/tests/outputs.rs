//! The outputs checked by recomputation: the exact column layout of every built-in scenario, and
//! every value of the [`Summary`] recomputed here from the recorded trajectory (by column name,
//! from the trajectory alone), the link-pair clearances from the recorded joint angles by hand
//! forward kinematics, and the recorded `V1`, `V2` from the controller's `P(ξ)`.

use aiauv_model::{JointAxis, PAPER_JOINT_AXES, PAPER_LINK_LENGTHS};
use aiauv_sim::{
    BUILTINS, LinkShapeSpec, MotionSpec, ObstacleSpec, RunOutput, Scenario, ShapeSpec, Summary,
    Trajectory, prepare, run,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// `prefix1..prefixN`.
fn block(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("{prefix}{i}")).collect()
}

/// The documented layout, written out: what every run records, then per obstacle, on the AIAUV,
/// when tracking, with a filter.
fn expected_header(obstacles: &[&str], aiauv: bool, tracking: bool, filter: bool) -> Vec<String> {
    let mut h = vec!["t".to_string()];
    for p in ["q", "qdot", "u", "w"] {
        h.extend(block(p, 8));
    }
    h.extend(block("xi", 16));
    for (i, j) in [(1, 5), (1, 7), (1, 9), (3, 7), (3, 9), (5, 9)] {
        h.push(format!("clearance_{i}_{j}"));
    }
    for s in [
        "clearance_min",
        "xi_clearance_min",
        "hji1",
        "hji2",
        "hji1_printed",
        "hji2_printed",
        "v1",
        "v2",
        "h1_sq",
    ] {
        h.push(s.into());
    }
    for o in obstacles {
        h.push(format!("obstacle_{o}"));
        h.push(format!("obstacle_{o}_link"));
    }
    if aiauv {
        h.extend(block("tau", 8));
        for s in [
            "base_x", "base_y", "base_z", "quat_w", "quat_x", "quat_y", "quat_z", "roll", "pitch",
            "yaw",
        ] {
            h.push(s.into());
        }
    }
    if tracking {
        h.extend(block("q_desired", 8));
    }
    if filter {
        h.extend(block("u_applied", 8));
        for s in [
            "filter_du",
            "filter_active_rows",
            "filter_slack_contact",
            "filter_slack_limit",
            "filter_slack_torque",
        ] {
            h.push(s.into());
        }
    }
    h
}

/// A header with station-keeping's thrust and drift columns, and the tip task's.
fn intervention_header(mut h: Vec<String>, tip: bool) -> Vec<String> {
    h.extend(block("thrust", 7));
    h.extend(["base_drift", "base_attitude_error"].map(String::from));
    if tip {
        h.extend(
            [
                "tip_target_x",
                "tip_target_y",
                "tip_target_z",
                "tip_error",
                "tip_goal_error",
            ]
            .map(String::from),
        );
    }
    h
}

/// The trajectory header of every built-in scenario, column for column.
#[test]
fn every_builtin_has_its_exact_header() {
    let want: [(&str, Vec<String>); 11] = [
        ("paper-case1", expected_header(&[], false, false, false)),
        (
            "paper-case1-plant",
            expected_header(&[], true, false, false),
        ),
        ("paper-case2", expected_header(&[], true, false, false)),
        ("paper-case3", expected_header(&[], true, false, false)),
        (
            "obstacle-pipe",
            expected_header(&["pipe"], true, false, false),
        ),
        (
            "obstacle-moving-ball",
            expected_header(&["ball"], true, false, false),
        ),
        (
            "obstacle-pipe-filter",
            expected_header(&["pipe"], true, false, true),
        ),
        (
            "obstacle-moving-ball-filter",
            expected_header(&["ball"], true, false, true),
        ),
        ("tracking-sinusoid", expected_header(&[], true, true, false)),
        (
            "paper-case2-station",
            intervention_header(expected_header(&[], true, true, true), false),
        ),
        (
            "tip-beside-pipe",
            intervention_header(expected_header(&["pipe"], true, true, true), true),
        ),
    ];
    assert_eq!(BUILTINS.len(), want.len());
    for ((name, make), (want_name, header)) in BUILTINS.iter().zip(&want) {
        assert_eq!(name, want_name);
        let p = prepare(&make()).unwrap();
        assert_eq!(p.columns.names(), header.as_slice(), "{name}");
        // The offsets point at the names they document.
        let c = &p.columns;
        let at = |j: usize| c.names()[j].as_str();
        let d = c.derived.unwrap();
        assert_eq!(
            (
                at(c.q.start()),
                at(c.qdot.start()),
                at(d.u.start()),
                at(d.w.start())
            ),
            ("q1", "qdot1", "u1", "w1")
        );
        assert_eq!(
            (at(c.xi.start()), at(d.pairs.start())),
            ("xi1", "clearance_1_5")
        );
        assert_eq!(at(d.clearance_min), "clearance_min");
        let s = aiauv_sim::record::scalar::NAMES;
        use aiauv_sim::record::scalar as k;
        for (off, want) in [
            (k::XI_CLEARANCE_MIN, "xi_clearance_min"),
            (k::HJI1, "hji1"),
            (k::HJI2, "hji2"),
            (k::HJI1_PRINTED, "hji1_printed"),
            (k::HJI2_PRINTED, "hji2_printed"),
            (k::V1, "v1"),
            (k::V2, "v2"),
            (k::H1_SQ, "h1_sq"),
        ] {
            assert_eq!(at(d.clearance_min + off), want, "{name}");
            assert_eq!(s[off], want);
        }
        if let Some(j) = c.tau {
            assert_eq!(at(j.start()), "tau1");
        }
        if let Some(b) = c.base {
            assert_eq!(at(b.position), "base_x");
            assert_eq!(at(b.quaternion), "quat_w");
            assert_eq!(at(b.rpy + 2), "yaw");
        }
        if let Some(fc) = c.filter {
            assert_eq!(at(fc.u_applied.start()), "u_applied1");
            assert_eq!(at(fc.change), "filter_du");
            assert_eq!(at(fc.active_rows), "filter_active_rows");
            assert_eq!(at(fc.slack + 2), "filter_slack_torque");
        }
        if let Some(sc) = c.station {
            assert_eq!(at(sc.drift), "base_drift");
            assert_eq!(at(sc.attitude), "base_attitude_error");
        }
    }
}

fn rot(axis: JointAxis, a: f64) -> Matrix3<f64> {
    let (s, c) = (a.sin(), a.cos());
    match axis {
        JointAxis::Z => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        JointAxis::Y => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
    }
}

/// Link frames (origins, x axes) in the base frame, by hand.
fn link_axes(q: &[f64]) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let (mut p, mut r) = (Vector3::zeros(), Matrix3::identity());
    let mut out = Vec::new();
    for i in 0..9 {
        let x = r * Vector3::x();
        out.push((p, x));
        if i < 8 {
            p += x * PAPER_LINK_LENGTHS[i];
            r *= rot(PAPER_JOINT_AXES[i], q[i]);
        }
    }
    out
}

/// Surface clearance of two link spheres (centres at mid-length, radii half the lengths),
/// links 1-based.
fn sphere_clearance(q: &[f64], a: usize, b: usize) -> f64 {
    let f = link_axes(q);
    let centre = |i: usize| f[i].0 + f[i].1 * (0.5 * PAPER_LINK_LENGTHS[i]);
    (centre(b - 1) - centre(a - 1)).norm()
        - 0.5 * (PAPER_LINK_LENGTHS[a - 1] + PAPER_LINK_LENGTHS[b - 1])
}

/// The smallest value of a series, with its first row.
fn argmin(v: &[f64]) -> (usize, f64) {
    v.iter()
        .copied()
        .enumerate()
        .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
}

fn trapezoid(t: &[f64], f: &[f64]) -> f64 {
    (1..t.len())
        .map(|k| 0.5 * (f[k] + f[k - 1]) * (t[k] - t[k - 1]))
        .sum()
}

/// `∫ f dt` over uniform samples by Romberg extrapolation of the trapezoid on 1, 2, 4 and 8
/// sample intervals.
fn romberg(t: &[f64], f: &[f64]) -> f64 {
    let intervals = t.len() - 1;
    assert_eq!(intervals % 8, 0, "Romberg needs a multiple of 8 intervals");
    let h = t[1] - t[0];
    assert!(
        t.windows(2).all(|w| ((w[1] - w[0]) - h).abs() < 1e-9 * h),
        "uniform samples"
    );
    let trap = |stride: usize| {
        let inner: f64 = (stride..intervals).step_by(stride).map(|k| f[k]).sum();
        h * stride as f64 * (0.5 * (f[0] + f[intervals]) + inner)
    };
    let mut r: Vec<f64> = [8, 4, 2, 1].iter().map(|&s| trap(s)).collect();
    // Successive Richardson columns: (4^k R_fine − R_coarse) / (4^k − 1).
    let mut m = 4.0;
    while r.len() > 1 {
        r = r
            .windows(2)
            .map(|w| (m * w[1] - w[0]) / (m - 1.0))
            .collect();
        m *= 4.0;
    }
    r[0]
}

/// The time of the first sample from which `err` stays below `thr` to the end.
fn settle(t: &[f64], err: &[f64], thr: f64) -> Option<f64> {
    let mut k = err.len();
    while k > 0 && err[k - 1] < thr {
        k -= 1;
    }
    (k < err.len()).then(|| t[k])
}

/// The paper's case 1 with a static ball watched by the capsule links (its closest link is not
/// the first one), so that every column kind is recorded.
fn case1_with_ball() -> Scenario {
    let mut s = Scenario::paper_case1();
    s.obstacles = vec![ObstacleSpec {
        weight: 1.0,
        name: "rock".into(),
        shape: ShapeSpec::Sphere {
            centre: [0.0, -1.2, 0.3],
            radius: 0.1,
        },
        motion: MotionSpec::Static,
    }];
    s
}

/// Every value of the summary of case 1 (with an obstacle) recomputed from the trajectory.
#[test]
fn summary_is_recomputed_from_the_trajectory() {
    let s = case1_with_ball();
    let out = run(&s).unwrap();
    assert!(out.failure.is_none());
    check_summary(&s, &out);
}

/// The recomputation, by column name.
fn check_summary(s: &Scenario, out: &RunOutput) {
    let (tr, sum): (&Trajectory, &Summary) = (&out.trajectory, &out.summary);
    let col = |n: &str| tr.column(n).unwrap_or_else(|| panic!("no column {n}"));
    let t = col("t");
    let rows = t.len();
    let q: Vec<Vec<f64>> = (1..=8).map(|i| col(&format!("q{i}"))).collect();
    let qd: Vec<Vec<f64>> = (1..=8).map(|i| col(&format!("qdot{i}"))).collect();
    let q_d = &s.goal.q_desired;
    let err: Vec<f64> = (0..rows)
        .map(|r| {
            (0..8)
                .map(|i| (q[i][r] - q_d[i]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let vel: Vec<f64> = (0..rows)
        .map(|r| (0..8).map(|i| qd[i][r].powi(2)).sum::<f64>().sqrt())
        .collect();
    assert_eq!(sum.samples, rows);
    assert_eq!(sum.t_final, t[rows - 1]);
    assert_eq!(sum.status, aiauv_sim::outcome::RunStatus::Completed);
    assert_eq!(sum.final_error_norm, err[rows - 1]);
    assert_eq!(sum.final_velocity_norm, vel[rows - 1]);

    // Settle times: exact sample times, neither one sample early nor late.
    let s2 = settle(&t, &err, 1e-2).expect("case 1 settles to 1e-2");
    let s3 = settle(&t, &err, 1e-3).expect("case 1 settles to 1e-3");
    assert_eq!(sum.settle_time_1e_2, Some(s2));
    assert_eq!(sum.settle_time_1e_3, Some(s3));
    let k2 = t.iter().position(|v| *v == s2).unwrap();
    assert!(k2 > 0 && err[k2 - 1] >= 1e-2 && err[k2..].iter().all(|e| *e < 1e-2));
    assert!(s3 > s2);

    // Pair clearances: each column from the recorded angles by hand (spheres), then the extremes.
    let pairs = [(1, 5), (1, 7), (1, 9), (3, 7), (3, 9), (5, 9)];
    let mut best = (f64::INFINITY, String::new(), 0.0);
    for (a, b) in pairs {
        let c = col(&format!("clearance_{a}_{b}"));
        for r in (0..rows).step_by(97) {
            let qr: Vec<f64> = (0..8).map(|i| q[i][r]).collect();
            let want = sphere_clearance(&qr, a, b);
            assert!(
                (c[r] - want).abs() < 1e-13,
                "clearance {a}-{b} at row {r}: {} vs {want}",
                c[r]
            );
        }
        let (r, v) = argmin(&c);
        let name = format!("{a}-{b}");
        assert_eq!(sum.min_clearance_per_pair[&name], v, "{name}");
        if v < best.0 {
            best = (v, name, t[r]);
        }
    }
    assert_eq!(sum.min_clearance_per_pair.len(), pairs.len());
    assert_eq!(
        (
            sum.min_clearance,
            sum.min_clearance_pair.clone(),
            sum.min_clearance_time
        ),
        best
    );
    let cmin = col("clearance_min");
    for r in 0..rows {
        let m = pairs
            .iter()
            .map(|(a, b)| col(&format!("clearance_{a}_{b}"))[r])
            .fold(f64::INFINITY, f64::min);
        assert_eq!(cmin[r], m);
    }
    assert_eq!(sum.xi_min_clearance, argmin(&col("xi_clearance_min")).1);

    // Obstacles: closest approach, when, which link.
    for o in &s.obstacles {
        let c = col(&format!("obstacle_{}", o.name));
        let link = col(&format!("obstacle_{}_link", o.name));
        let (r, v) = argmin(&c);
        let got = &sum.obstacles[&o.name];
        assert_eq!(
            (got.min_clearance, got.time, got.link),
            (v, t[r], link[r] as usize)
        );
        assert!((1.0..=9.0).contains(&link[r]));
    }

    // Joint extremes.
    let (mut mq, mut mj) = (0.0f64, 0);
    for r in 0..rows {
        for i in 0..8 {
            if q[i][r].abs() > mq {
                (mq, mj) = (q[i][r].abs(), i + 1);
            }
        }
    }
    assert_eq!((sum.max_abs_q, sum.max_abs_q_joint), (mq, mj));
    let lim = std::f64::consts::FRAC_PI_2;
    assert_eq!(sum.physical_limits_respected, mq <= lim * (1.0 + 1e-9));

    // HJI extremes and verdicts.
    let min = |v: Vec<f64>| v.into_iter().fold(f64::INFINITY, f64::min);
    let max = |v: Vec<f64>| v.into_iter().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(sum.hji1_min, min(col("hji1")));
    assert_eq!(sum.hji2_max, max(col("hji2")));
    assert_eq!(sum.hji1_printed_min, min(col("hji1_printed")));
    assert_eq!(sum.hji2_printed_max, max(col("hji2_printed")));
    assert_eq!(sum.hji_held, sum.hji1_min >= 0.0 && sum.hji2_max <= 0.0);
    assert_eq!(
        sum.hji_printed_held,
        sum.hji1_printed_min >= 0.0 && sum.hji2_printed_max <= 0.0
    );

    // Energies: the trapezoid of the sampled integrands (as documented). (The effort and the
    // disturbance energy are integrated with the state: see
    // `effort_and_disturbance_energy_integrate_the_recorded_inputs`.)
    let sq = |p: &str, r: usize| {
        (1..=8)
            .map(|i| col(&format!("{p}{i}"))[r].powi(2))
            .sum::<f64>()
    };
    let w2: Vec<f64> = (0..rows).map(|r| sq("w", r)).collect();
    let u2: Vec<f64> = (0..rows).map(|r| sq("u", r)).collect();
    let h1 = col("h1_sq");
    let z1: Vec<f64> = (0..rows).map(|r| h1[r] + u2[r]).collect();
    let x2: Vec<f64> = (0..rows).map(|r| err[r].powi(2) + vel[r].powi(2)).collect();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
    assert!(rel(sum.z1_energy, trapezoid(&t, &z1)) < 1e-12);
    assert!(rel(sum.w_energy, trapezoid(&t, &w2)) < 1e-12);
    assert!(rel(sum.x_energy, trapezoid(&t, &x2)) < 1e-12);
    assert!(rel(sum.l2_gain_estimate, (sum.z1_energy / sum.w_energy).sqrt()) < 1e-15);
    assert!(
        rel(
            sum.state_gain_estimate,
            (sum.x_energy / sum.w_energy).sqrt()
        ) < 1e-15
    );

    // The late tracking error: the largest error over the last quarter.
    let late = t
        .iter()
        .zip(&err)
        .filter(|(ti, _)| **ti >= 0.75 * t[rows - 1])
        .fold(0.0f64, |a, (_, e)| a.max(*e));
    assert_eq!(sum.tracking_error_late, late);
    // ξ(0) is the first recorded ξ.
    for k in 0..16 {
        assert_eq!(sum.xi_initial[k], col(&format!("xi{}", k + 1))[0]);
    }
}

/// The control effort `∫ ‖u‖² dt` and the disturbance energy `∫ ‖w*‖² dt`, integrated with the
/// state, are the integrals of the recorded `u` and `w` (in case 1 the recorded `w` is the
/// injected `w*`: the double integrator follows `q̈ = u + w` exactly). At the start ‖u‖² falls
/// from 1384 with a time constant of a few milliseconds, so the check samples the first 0.08 s
/// every 10 µs and integrates by Romberg extrapolation. Measured: relative 6.1e-8 and 4.5e-8
/// (the integrator's own tolerance, 1e-9 per step, on the quadrature states); tolerance 1e-6. (At the 0.01 s samples of the scenario the trapezoid is 5 % off: the
/// integrals cannot be recomputed from those.)
#[test]
fn effort_and_disturbance_energy_integrate_the_recorded_inputs() {
    let mut s = Scenario::paper_case1();
    s.simulation.t_end = 0.08;
    s.simulation.dt_out = 1e-5;
    let out = run(&s).unwrap();
    let tr = &out.trajectory;
    let t = tr.column("t").unwrap();
    let sq = |p: &str| -> Vec<f64> {
        let cols: Vec<Vec<f64>> = (1..=8)
            .map(|i| tr.column(&format!("{p}{i}")).unwrap())
            .collect();
        (0..t.len())
            .map(|r| cols.iter().map(|c| c[r] * c[r]).sum())
            .collect()
    };
    let (effort, dist) = (romberg(&t, &sq("u")), romberg(&t, &sq("w")));
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let (e1, e2) = (
        rel(out.summary.control_effort, effort),
        rel(out.summary.disturbance_energy, dist),
    );
    eprintln!("effort: relative {e1:e}, disturbance energy: relative {e2:e}");
    assert!(
        e1 < 1e-6,
        "effort {} vs {effort}",
        out.summary.control_effort
    );
    assert!(
        e2 < 1e-6,
        "disturbance energy {} vs {dist}",
        out.summary.disturbance_energy
    );
}

/// The recorded `v1` and `v2` are (9) at the recorded `x` and `ξ`:
/// `V1 = ½ xᵀ P1(ξ) x − ½ (x − ξ)ᵀ R1 (x − ξ)`, `V2 = ½ xᵀ P2(ξ) x + ½ (x − ξ)ᵀ R2 (x − ξ)`, with
/// `P(ξ)` from the controller's dense `P̄` and `R1`, `R2` from the scenario. Measured: relative
/// 2.5e-16; tolerance 1e-14.
#[test]
fn recorded_value_functions_are_eq9() {
    let s = case1_with_ball();
    let mut s_short = s.clone();
    s_short.simulation.t_end = 3.0;
    let out = run(&s_short).unwrap();
    let mut prep = prepare(&s).unwrap();
    let tr = &out.trajectory;
    let col = |n: &str| tr.column(n).unwrap();
    let kron = |r: &[Vec<f64>]| {
        DMatrix::from_fn(
            16,
            16,
            |i, j| {
                if i % 8 == j % 8 { r[i / 8][j / 8] } else { 0.0 }
            },
        )
    };
    let (r1, r2) = (kron(&s.controller.r1), kron(&s.controller.r2));
    let mut worst = 0.0f64;
    for r in (0..tr.len()).step_by(37) {
        let mut x = DVector::zeros(16);
        for i in 0..8 {
            x[i] = col(&format!("q{}", i + 1))[r] - s.goal.q_desired[i];
            x[8 + i] = col(&format!("qdot{}", i + 1))[r];
        }
        let xi = DVector::from_fn(16, |k, _| col(&format!("xi{}", k + 1))[r]);
        let p = prep.game.pbar_at(xi.as_slice());
        let d = &x - &xi;
        let v1 = 0.5 * x.dot(&(&p.p1 * &x)) - 0.5 * d.dot(&(&r1 * &d));
        let v2 = 0.5 * x.dot(&(&p.p2 * &x)) + 0.5 * d.dot(&(&r2 * &d));
        let (g1, g2) = (col("v1")[r], col("v2")[r]);
        let e = ((g1 - v1).abs() / v1.abs().max(1.0)).max((g2 - v2).abs() / v2.abs().max(1.0));
        worst = worst.max(e);
        assert!(e < 1e-14, "row {r}: v1 {g1} vs {v1}, v2 {g2} vs {v2}");
        // V1 < 0 < V2 here, so a swap cannot pass unnoticed.
        assert!(v1 < 0.0 && v2 > 0.0, "row {r}: {v1}, {v2}");
    }
    eprintln!("V1, V2: worst relative {worst:e}");
}

/// The collision pairs keep their link numbers through every stage: the scenario's 1-based
/// pairs, the weights' 0-based pairs, the column names and the summary's pair names; each
/// column measures the pair it names (checked on an asymmetric list, on a bent vehicle).
#[test]
fn collision_pairs_keep_their_link_numbers() {
    let mut s = Scenario::paper_case1();
    s.barriers.collision_pairs = vec![[2, 9], [1, 4], [6, 3]];
    s.simulation.t_end = 0.5;
    s.barriers.link_shape = LinkShapeSpec::Sphere;
    let p = prepare(&s).unwrap();
    let got: Vec<(usize, usize)> = p
        .weights()
        .model
        .collision
        .pairs()
        .iter()
        .map(|x| (x.i, x.j))
        .collect();
    assert_eq!(got, vec![(1, 8), (0, 3), (2, 5)]);
    let names: Vec<&str> = p.columns.names()[p.columns.derived.unwrap().pairs.range()]
        .iter()
        .map(String::as_str)
        .collect();
    assert_eq!(names, ["clearance_2_9", "clearance_1_4", "clearance_3_6"]);
    let out = run(&s).unwrap();
    let tr = &out.trajectory;
    let col = |n: &str| tr.column(n).unwrap();
    let last = tr.len() - 1;
    let q: Vec<f64> = (1..=8).map(|i| col(&format!("q{i}"))[last]).collect();
    for (a, b) in [(2, 9), (1, 4), (3, 6)] {
        let c = col(&format!("clearance_{a}_{b}"));
        let want = sphere_clearance(&q, a, b);
        assert!(
            (c[last] - want).abs() < 1e-13,
            "{a}-{b}: {} vs {want}",
            c[last]
        );
        let name = format!("{a}-{b}");
        assert_eq!(out.summary.min_clearance_per_pair[&name], argmin(&c).1);
    }
    assert_eq!(
        out.summary
            .min_clearance_per_pair
            .keys()
            .cloned()
            .collect::<Vec<_>>(),
        ["1-4", "2-9", "3-6"]
    );
}

/// The AIAUV's entries of the summary recomputed from the trajectory: peak torques per joint,
/// the time at the torque limit, the final attitude (and the roll, pitch, yaw columns from the
/// recorded quaternion, ZYX), and the safety filter's activity. The pipe scenario with the
/// filter, torques limited to 100 N·m (case 2 asks 127 N·m at the start), 2 s.
#[test]
fn aiauv_summary_entries_are_recomputed_from_the_trajectory() {
    let mut s = Scenario::obstacle_pipe_filter();
    s.simulation.t_end = 2.0;
    s.plant.torque_limit = Some(aiauv_sim::PerJoint::Scalar(100.0));
    let out = run(&s).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let (tr, sum) = (&out.trajectory, &out.summary);
    let col = |n: &str| tr.column(n).unwrap_or_else(|| panic!("no column {n}"));
    let t = col("t");
    let rows = t.len();
    let taus: Vec<Vec<f64>> = (1..=8).map(|i| col(&format!("tau{i}"))).collect();
    let peak: Vec<f64> = taus
        .iter()
        .map(|c| c.iter().fold(0.0f64, |a, v| a.max(v.abs())))
        .collect();
    assert_eq!(sum.max_abs_tau_per_joint.as_ref().unwrap(), &peak);
    assert_eq!(
        sum.max_abs_tau,
        Some(peak.iter().copied().fold(0.0, f64::max))
    );
    assert!(peak.iter().all(|p| *p <= 100.0 * (1.0 + 1e-12)), "{peak:?}");
    // Time at the limit: each sample at the limit counts the interval ending there.
    let sat: Vec<f64> = taus
        .iter()
        .map(|c| {
            (1..rows)
                .filter(|&r| c[r].abs() >= 100.0 * (1.0 - 1e-12))
                .map(|r| t[r] - t[r - 1])
                .sum()
        })
        .collect();
    assert_eq!(sum.torque_saturated_time.as_ref().unwrap(), &sat);
    assert!(
        sat.iter().any(|v| *v > 0.0),
        "some joint saturates: {sat:?}"
    );

    // Attitude: roll, pitch, yaw (ZYX) of the recorded unit quaternion.
    let quat: Vec<Vec<f64>> = ["quat_w", "quat_x", "quat_y", "quat_z"]
        .iter()
        .map(|n| col(n))
        .collect();
    let (roll, pitch, yaw) = (col("roll"), col("pitch"), col("yaw"));
    for r in (0..rows).step_by(23) {
        let (w, x, y, z) = (quat[0][r], quat[1][r], quat[2][r], quat[3][r]);
        assert!((w * w + x * x + y * y + z * z - 1.0).abs() < 1e-15);
        let want = [
            (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y)),
            (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin(),
            (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)),
        ];
        let got = [roll[r], pitch[r], yaw[r]];
        for k in 0..3 {
            assert!(
                (got[k] - want[k]).abs() < 1e-14,
                "row {r}: {got:?} vs {want:?}"
            );
        }
    }
    let last = rows - 1;
    assert_eq!(sum.final_rpy, Some([roll[last], pitch[last], yaw[last]]));
    assert!(roll[last].abs() > 1e-6, "the base turned: {}", roll[last]);

    // The filter's activity.
    let f = sum.filter.as_ref().expect("a filter summary");
    let active = col("filter_active_rows");
    let du = col("filter_du");
    let want_active: f64 = (1..rows)
        .filter(|&r| active[r] > 0.0)
        .map(|r| t[r] - t[r - 1])
        .sum();
    assert_eq!(f.active_time_s, want_active);
    let (r_max, du_max) = du
        .iter()
        .copied()
        .enumerate()
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    assert_eq!((f.max_change, f.max_change_time), (du_max, t[r_max]));
    for (k, name) in [
        "filter_slack_contact",
        "filter_slack_limit",
        "filter_slack_torque",
    ]
    .iter()
    .enumerate()
    {
        assert_eq!(
            f.max_slack[k],
            col(name).iter().fold(0.0f64, |a, v| a.max(*v))
        );
    }
    // filter_du is ‖u_applied − u*‖ of the recorded columns.
    for r in (0..rows).step_by(17) {
        let d: f64 = (1..=8)
            .map(|i| (col(&format!("u_applied{i}"))[r] - col(&format!("u{i}"))[r]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            (du[r] - d).abs() <= 1e-12 * (1.0 + d),
            "row {r}: {} vs {d}",
            du[r]
        );
    }
    assert_eq!(sum.plant, "Aiauv");
    assert_eq!(sum.loop_mode, "continuous");
}

/// Settle times at the edges: a run that starts at its goal has settled at its first sample; a
/// run that ends above a threshold has not settled to it; a run that fails has no settle time,
/// and its summary still recomputes from the samples it kept.
#[test]
fn settle_times_at_the_edges() {
    // At the goal with ξ(0) = x(0) = 0 the game is at rest (u* = w* = 0, ξ̇ = 0).
    let mut s = Scenario::paper_case1();
    s.goal.q_initial = s.goal.q_desired.clone();
    s.xi.search_from = None;
    s.xi.initial = Some(vec![0.0; 16]);
    s.simulation.t_end = 0.5;
    let out = run(&s).unwrap();
    assert!(out.failure.is_none());
    let t = out.trajectory.column("t").unwrap();
    assert_eq!(out.summary.settle_time_1e_3, Some(t[0]));
    assert_eq!(out.summary.final_error_norm, 0.0);

    // Case 1 stopped at 1 s: still far from the goal.
    let mut s = case1_with_ball();
    s.simulation.t_end = 1.0;
    let out = run(&s).unwrap();
    assert!(out.summary.final_error_norm > 1e-2);
    assert_eq!(out.summary.settle_time_1e_2, None);
    assert_eq!(out.summary.settle_time_1e_3, None);

    // A ξ(0) outside Ω: links 1 and 9 collide at about 0.4 s and the run stops.
    let mut s = Scenario::paper_case1();
    let mut xi = s.xi.search_from.take().unwrap();
    xi[10] = 10.0;
    s.xi.initial = Some(xi);
    let out = run(&s).unwrap();
    assert!(out.failure.is_some());
    let sum = &out.summary;
    assert_eq!(sum.status, aiauv_sim::outcome::RunStatus::Stopped);
    assert!(sum.error.as_ref().unwrap().contains("links 1 and 9"));
    assert_eq!((sum.settle_time_1e_2, sum.settle_time_1e_3), (None, None));
    let t = out.trajectory.column("t").unwrap();
    assert_eq!(sum.t_final, *t.last().unwrap());
    assert_eq!(sum.samples, t.len());
    let c = out.trajectory.column("clearance_1_9").unwrap();
    let (_, v) = argmin(&c);
    assert_eq!(sum.min_clearance_per_pair["1-9"], v);
    // The closest approach of a run stopped by a contact is the clearance at the contact (≤ 0,
    // located by bisection), at its time; the samples before it were clear.
    let contact = sum.clearance_at_contact.unwrap();
    assert!(
        v > 0.0 && contact <= 0.0 && contact > -1e-9,
        "{v} {contact}"
    );
    assert_eq!(
        (
            sum.min_clearance_pair.as_str(),
            sum.min_clearance,
            sum.min_clearance_time
        ),
        ("1-9", contact, out.failure.as_ref().unwrap().time())
    );
}
