//! What a batch reports about one run: the clearance at a contact (not the last sample before
//! it), commands the plant clipped (not commands on their bound), a joint past its barrier not
//! called a contact.

use aiauv_control::MarginId;
use aiauv_sim::closed_loop::SimPlant;
use aiauv_sim::{PerJoint, Scenario, SimError, prepare, run};

/// `scenarios/obstacle-pipe-unsearched.toml` stops on a contact: the summary's closest approach
/// is the clearance at the located contact (≤ 0, to the bisection's precision), at its time, not
/// the last sample before it.
#[test]
fn a_contact_run_reports_the_clearance_at_the_contact() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/obstacle-pipe-unsearched.toml"
    );
    let s = Scenario::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let out = run(&s).unwrap();
    let Some(SimError::BarrierCrossed {
        time,
        robot: true,
        margin,
        ..
    }) = &out.failure
    else {
        panic!("{:?}", out.failure)
    };
    assert_eq!(
        out.failure.as_ref().unwrap().kind(),
        aiauv_sim::outcome::StopKind::Contact
    );
    let sm = &out.summary;
    let c = sm.clearance_at_contact.expect("a contact clearance");
    // The bisection brackets the crossing to 2^-60 of a step: just past it.
    assert!((-1e-9..=0.0).contains(&c), "{c}");
    let last = out.trajectory.row(out.trajectory.len() - 1);
    let tr = &out.trajectory.layout;
    match margin {
        MarginId::Obstacle { obstacle, link } => {
            let name = &s.obstacles[*obstacle].name;
            let o = &sm.obstacles[name];
            assert_eq!((o.min_clearance, o.time, o.link), (c, *time, link + 1));
            // The last sample before the contact was still clear.
            assert!(last[tr.derived.unwrap().obstacles + 2 * obstacle] > 0.0);
        }
        MarginId::Pair(_) => {
            assert_eq!((sm.min_clearance, sm.min_clearance_time), (c, *time));
        }
        MarginId::Joint(_) => panic!("a joint is not a contact"),
        other => panic!("a margin this test does not know: {other:?}"),
    }
}

/// A joint past its barrier is a stop of its own kind, not a contact.
#[test]
fn a_joint_past_its_barrier_is_not_called_a_contact() {
    let joint = SimError::BarrierCrossed {
        time: 1.0,
        what: "joint 7 crossed its barrier limit".into(),
        margin: MarginId::Joint(6),
        robot: true,
    };
    assert_eq!(joint.kind(), aiauv_sim::outcome::StopKind::JointLimit);
    let pair = SimError::BarrierCrossed {
        time: 1.0,
        what: "links 1 and 9 collided".into(),
        margin: MarginId::Pair(0),
        robot: true,
    };
    assert_eq!(pair.kind(), aiauv_sim::outcome::StopKind::Contact);
}

/// The plant counts a command as clipped only when it asks beyond the limit: on the bound, or
/// within it, nothing is clipped; past it, the excess is what was asked beyond.
#[test]
fn the_plant_counts_clipping_beyond_the_limit_not_on_it() {
    let mut s = Scenario::paper_case2();
    s.plant.torque_limit = Some(PerJoint::Scalar(10.0));
    let p = prepare(&s).unwrap();
    let mut plant = SimPlant::new(&p.plant, &p.vehicle, &p.q_d0()).unwrap();
    let y = plant.initial(&p.q0, &p.qdot0);
    let mut dy = vec![0.0; plant.dim()];
    let n = plant.n();
    let mut at = |plant: &mut SimPlant, t: f64, tau: f64| {
        let mut c = vec![0.0; n];
        c[2] = tau;
        plant.derivative(&y, &c, &mut dy).unwrap();
        plant.note_sample(t);
    };
    at(&mut plant, 0.0, 3.0);
    at(&mut plant, 0.1, 10.0);
    at(&mut plant, 0.2, -10.0);
    assert_eq!(
        plant.clipping().samples,
        0,
        "a command on its bound is not clipped"
    );
    assert_eq!(plant.applied_torques().unwrap()[2], -10.0);
    at(&mut plant, 0.3, 12.5);
    at(&mut plant, 0.4, -11.0);
    let c = plant.clipping();
    assert_eq!(c.samples, 2);
    assert!((c.time - 0.2).abs() < 1e-15, "{}", c.time);
    assert_eq!(c.max_torque_excess, 2.5);
    assert_eq!(c.max_thrust_excess, 0.0);
    assert_eq!(plant.applied_torques().unwrap()[2], -10.0);
    // A thrust command beyond max_force (50 N) is clipped too.
    let m = plant.applied_thrust().unwrap().len();
    let mut f = vec![0.0; m];
    f[0] = 50.0;
    plant.set_thrust(&f);
    at(&mut plant, 0.5, 0.0);
    assert_eq!(plant.clipping().samples, 2);
    f[0] = -80.0;
    plant.set_thrust(&f);
    at(&mut plant, 0.6, 0.0);
    let c = plant.clipping();
    assert_eq!((c.samples, c.max_thrust_excess), (3, 30.0));
}

/// A run of case 2 with a torque limit it runs into: the summary reports the clipping, and the
/// same run without a limit reports none.
#[test]
fn a_run_reports_the_time_its_commands_were_clipped() {
    let mut s = Scenario::paper_case2();
    s.simulation.t_end = 3.0;
    let free = run(&s).unwrap();
    assert_eq!(free.summary.command_clipped_time, Some(0.0));
    assert_eq!(free.summary.max_command_excess, Some([0.0, 0.0]));
    let peak = free.summary.max_abs_tau.unwrap();
    s.plant.torque_limit = Some(PerJoint::Scalar(0.5 * peak));
    let held = run(&s).unwrap();
    let t = held.summary.command_clipped_time.unwrap();
    assert!(t > 0.0, "{t}");
    assert!(held.summary.max_command_excess.unwrap()[0] > 0.0);
    // The time at the limit counts every sample on it; the clipped time only those beyond.
    let at_limit: f64 = held.summary.torque_saturated_time.unwrap().iter().sum();
    assert!(t <= at_limit + 1e-12, "{t} > {at_limit}");
}
