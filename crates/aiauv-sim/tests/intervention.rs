//! Station-keeping and the tip task in the closed loop: case 2's manoeuvre with the base held
//! (against the free-floating base of case 2), and a tip target beside the pipe reached with the
//! safety filter on; the outputs that report them; the errors for what cannot be done.

use aiauv_sim::{Scenario, StationSpec, TipSpec, prepare, run};

/// The drift of the base from the origin, level, over a trajectory: (max ‖p‖ (m), max angle
/// (rad)) from the `base_*` columns.
fn drift(tr: &aiauv_sim::Trajectory) -> (f64, f64) {
    let b = tr.layout.base.unwrap();
    let (j, k) = (b.position, b.quaternion);
    let (mut p, mut a): (f64, f64) = (0.0, 0.0);
    for r in 0..tr.len() {
        let row = tr.row(r);
        p = p.max((row[j].powi(2) + row[j + 1].powi(2) + row[j + 2].powi(2)).sqrt());
        let q = [row[k], row[k + 1], row[k + 2], row[k + 3]];
        a = a.max(aiauv_sim::record::attitude_error(&[1.0, 0.0, 0.0, 0.0], &q));
    }
    (p, a)
}

/// Case 2 itself (the step to q_d) with station-keeping: the joints start at 16 rad/s², and the
/// base wrench their reaction asks for at t = 0 is beyond the thrusters (the allocation's
/// residual, printed), so the base is pushed away before they recover it. (Figures for the
/// record beside those of the held run below; what is asserted is only that the wrench cannot be
/// made and that the base comes back.)
fn case2_step_with_station() -> (f64, f64, f64, f64) {
    let mut s = Scenario::paper_case2();
    s.station = Some(StationSpec::default());
    let mut prep = prepare(&s).unwrap();
    let (xi0, _) = aiauv_sim::initial_xi(&mut prep).unwrap();
    let mut c = prep.controller(&xi0, 1e-3).unwrap();
    let qdot = vec![0.0; 8];
    let m = aiauv_control::Measurement::joints(&prep.q0, &qdot);
    c.evaluate(0.0, &m, &xi0).unwrap();
    let st = c.station().unwrap();
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let (wrench, residual) = (norm(st.wrench()), norm(&st.allocation().residual));
    assert!(
        !st.allocation().exact && residual > 0.5 * wrench,
        "{wrench} {residual}"
    );
    let out = run(&s).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let sum = out.summary.station.unwrap();
    assert!(sum.thrust_within_limits);
    (wrench, residual, sum.position_max, sum.attitude_max_deg)
}

/// Case 2's manoeuvre with the base held (paced over 12 s, the safety filter on): the base
/// stays within 0.05 m and 2° of its hold pose, every thruster force within its 50 N, and the
/// joints converge. Beside it, printed: case 2 free-floating and case 2's step with
/// station-keeping.
#[test]
fn station_keeping_holds_the_base_through_case2s_manoeuvre() {
    let free = run(&Scenario::paper_case2()).unwrap();
    assert!(free.failure.is_none(), "{:?}", free.failure);
    let (fp, fa) = drift(&free.trajectory);
    let (wrench, residual, step_p, step_a) = case2_step_with_station();
    let out = run(&Scenario::paper_case2_station()).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let st = out.summary.station.as_ref().unwrap();
    let (p, a) = drift(&out.trajectory);
    eprintln!(
        "case 2 free-floating: base drift max {fp:.4} m, {:.2}°; case 2's step with \
         station-keeping: |τ_c(0)| {wrench:.0} (N, N·m), allocation residual {residual:.0}, drift \
         max {step_p:.4} m, {step_a:.2}°; paced over {} s with station-keeping: max {:.5} m (RMS \
         {:.5}), {:.3}° (RMS {:.3}°), thrust max {:.2} N, impulse {:.1} N·s; joints: final error \
         {:.2e} rad",
        fa.to_degrees(),
        aiauv_sim::CASE2_PACE,
        st.position_max,
        st.position_rms,
        st.attitude_max_deg,
        st.attitude_rms.to_degrees(),
        st.max_abs_thrust,
        st.thrust_impulse,
        out.summary.final_error_norm
    );
    // The summary's figures are those of the base columns.
    assert!((p - st.position_max).abs() < 1e-12 && (a - st.attitude_max).abs() < 1e-12);
    assert!(st.position_max <= 0.05, "{st:?}");
    assert!(st.attitude_max_deg <= 2.0, "{st:?}");
    assert!(
        st.thrust_within_limits && st.max_abs_thrust <= 50.0,
        "{st:?}"
    );
    assert!(fp > 10.0 * st.position_max && fa > 10.0 * st.attitude_max);
    assert!(
        out.summary.final_error_norm < 1e-4,
        "{}",
        out.summary.final_error_norm
    );
    assert!(out.summary.min_clearance > 0.0);
}

/// The pseudo-inverse baseline on the same run, for the comparison: it holds the base less well
/// than the QP (its clipped forces no longer make the wrench), its forces within the limits by
/// clipping.
#[test]
fn the_pseudo_inverse_allocation_is_the_baseline() {
    let mut s = Scenario::paper_case2_station();
    s.station = Some(StationSpec {
        allocation: aiauv_sim::AllocationSpec::PseudoInverse,
        ..StationSpec::default()
    });
    let out = run(&s).unwrap();
    let st = out.summary.station.as_ref().unwrap();
    eprintln!(
        "pseudo-inverse: base drift max {:.5} m, {:.3}°, thrust max {:.2} N, failure {:?}",
        st.position_max, st.attitude_max_deg, st.max_abs_thrust, out.failure
    );
    assert_eq!(st.allocation, "pseudo-inverse");
    assert!(st.thrust_within_limits);
    let qp = run(&Scenario::paper_case2_station()).unwrap();
    let q = qp.summary.station.unwrap();
    assert!(st.position_max > q.position_max, "{st:?} {q:?}");
}

/// The tip 0.6 m from its start, beside the pipe: within 5 mm by 20 s, the base held, no
/// contact (the filter keeps the links off the pipe), and the outputs say so.
#[test]
fn the_tip_reaches_a_point_beside_the_pipe() {
    let s = Scenario::tip_beside_pipe();
    let prep = prepare(&s).unwrap();
    let task = prep.tip.as_ref().unwrap();
    let (start, goal) = (task.path[0], *task.path.last().unwrap());
    let dist = (0..3)
        .map(|k| (goal[k] - start[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!((dist - 0.6).abs() < 1e-9, "{dist}");
    let out = run(&s).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let tip = out.summary.tip.as_ref().unwrap();
    let st = out.summary.station.as_ref().unwrap();
    let pipe = &out.summary.obstacles["pipe"];
    eprintln!(
        "tip: final {:.2e} m, RMS {:.4} m, max {:.4} m, within 5 mm from {:?} s; base max {:.4} m, \
         {:.3}°; pipe clearance {:.4} m (link {}); thrust max {:.2} N",
        tip.final_error,
        tip.rms_error,
        tip.max_error,
        tip.time_to_tolerance,
        st.position_max,
        st.attitude_max_deg,
        pipe.min_clearance,
        pipe.link,
        st.max_abs_thrust
    );
    assert!(tip.final_error <= 0.005, "{tip:?}");
    assert!(tip.time_to_tolerance.is_some_and(|t| t <= 20.0), "{tip:?}");
    assert!(
        st.position_max <= 0.05 && st.attitude_max_deg <= 2.0,
        "{st:?}"
    );
    assert!(st.thrust_within_limits);
    assert!(pipe.min_clearance > 0.0, "{pipe:?}");
    assert!(out.summary.min_clearance > 0.0);
    // The goal is beside the pipe: within 0.15 m of its surface.
    let (a, b) = (
        nalgebra::Vector3::new(0.24, -0.06, -0.3),
        nalgebra::Vector3::new(0.24, 0.54, -0.3),
    );
    let g = nalgebra::Vector3::from(goal);
    let u = aiauv_model::geometry::closest_on_segment(&g, &a, &b);
    let gap = (g - (a + (b - a) * u)).norm() - 0.04;
    assert!(gap > 0.0 && gap < 0.15, "{gap}");
    let names = out.trajectory.columns();
    let tc = out.trajectory.layout.tip.unwrap();
    assert_eq!(names[tc.target], "tip_target_x");
    assert_eq!(names[tc.target + 2], "tip_target_z");
    assert_eq!(names[tc.error], "tip_error");
    assert_eq!(names[tc.goal_error], "tip_goal_error");
}

/// With the thrusters as inputs of the safety filter too, station-keeping's thrust is the
/// nominal the filter departs from (only where a barrier row needs it): the same task is reached,
/// the base held, every force within its limit, and the thrust unchanged where no row needs it.
#[test]
fn the_filter_steering_the_thrusters_departs_from_station_keepings_thrust() {
    let mut s = Scenario::tip_beside_pipe();
    s.filter.as_mut().unwrap().thrusters = true;
    let out = run(&s).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let (tip, st) = (
        out.summary.tip.as_ref().unwrap(),
        out.summary.station.as_ref().unwrap(),
    );
    eprintln!(
        "filter with thrusters: tip final {:.2e} m, within 5 mm from {:?} s; base max {:.5} m, {:.3}°; thrust max {:.2} N; pipe {:.4} m",
        tip.final_error,
        tip.time_to_tolerance,
        st.position_max,
        st.attitude_max_deg,
        st.max_abs_thrust,
        out.summary.obstacles["pipe"].min_clearance
    );
    assert!(tip.final_error <= 0.005 && tip.time_to_tolerance.is_some_and(|t| t <= 20.0));
    assert!(st.position_max <= 0.05 && st.attitude_max_deg <= 2.0 && st.thrust_within_limits);
    assert!(out.summary.obstacles["pipe"].min_clearance > 0.0);
    // No row needed the thrusters here (the joints keep the links off the pipe): the filter left
    // station-keeping's thrust as it was, sample for sample.
    let plain = run(&Scenario::tip_beside_pipe()).unwrap();
    let (a, b) = (&out.trajectory, &plain.trajectory);
    let (ja, jb) = (a.layout.thrust.unwrap(), b.layout.thrust.unwrap());
    let worst = (0..a.len().min(b.len()))
        .flat_map(|r| (0..7).map(move |k| (a.row(r)[ja.col(k)] - b.row(r)[jb.col(k)]).abs()))
        .fold(0.0_f64, f64::max);
    assert!(worst < 1e-9, "{worst:e}");
}

/// Unreachable tips, station-keeping without thrusters or on the double integrator: refused,
/// naming the field and saying by how much.
#[test]
fn what_cannot_be_done_is_refused_with_the_reason() {
    let mut s = Scenario::tip_beside_pipe();
    s.tip.as_mut().unwrap().waypoints = vec![[9.0, 0.0, 0.0]];
    let e = prepare(&s).unwrap_err().to_string();
    assert!(
        e.contains("tip.waypoints[0]") && e.contains("out of reach by"),
        "{e}"
    );
    let mut s = Scenario::paper_case2_station();
    s.vehicle.thrusters.clear();
    let e = prepare(&s).unwrap_err().to_string();
    assert!(e.contains("station") && e.contains("thrusters"), "{e}");
    let mut s = Scenario::paper_case1();
    s.station = Some(StationSpec::default());
    let e = prepare(&s).unwrap_err().to_string();
    assert!(e.contains("station") && e.contains("aiauv"), "{e}");
    let mut s = Scenario::paper_case2_station();
    s.station.as_mut().unwrap().kp_position = -1.0;
    let e = prepare(&s).unwrap_err().to_string();
    assert!(e.contains("station.kp_position") && e.contains("-1"), "{e}");
    let mut s = Scenario::tip_beside_pipe();
    s.tip = Some(TipSpec {
        segment_time: 0.0,
        ..s.tip.clone().unwrap()
    });
    let e = prepare(&s).unwrap_err().to_string();
    assert!(e.contains("tip.segment_time"), "{e}");
    // A scenario file with the sections reads back as written.
    let s = Scenario::tip_beside_pipe();
    assert_eq!(Scenario::from_toml(&s.to_toml()).unwrap(), s);
}
