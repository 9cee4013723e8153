//! The intervention built-ins: station-keeping through case 2's manoeuvre, and a tip task
//! beside the pipe with the safety filter on.

use crate::*;
use aiauv_control::fixtures as P;

impl Scenario {
    /// Case 2's manoeuvre with the base held: the AIAUV with case 2's estimates (M̂ = 0.5 M,
    /// D̂ = 0.5 D) from the paper's q(0) to its q_d, paced as one 12 s minimum-jerk joint
    /// trajectory, the safety filter keeping the links apart (the straight joint path brings
    /// links 1 and 9 into contact), and station-keeping holding the base at its initial pose
    /// (the origin, level) with the seven 50 N thrusters through the QP allocation (PD gains
    /// 4/s², 4/s; the arm's reaction fed forward with the controller's estimates).
    ///
    /// Case 2 itself (the step to q_d) asks the joints for 16 rad/s² at t = 0: its reaction on
    /// the base is beyond what the thrusters can produce (even at ten times their force), and
    /// the base is pushed 0.19 m and 21° away before they recover it.
    pub fn paper_case2_station() -> Self {
        let mut s = Self::paper_case2();
        s.name = "paper-case2-station".into();
        s.description = "Case 2's manoeuvre over 12 s with the base held by station-keeping \
                         (thrusters, QP allocation) and the safety filter on"
            .into();
        s.goal.trajectory = Some(TrajectorySpec::Waypoints {
            times: vec![0.0, CASE2_PACE],
            points: vec![P::Q_INITIAL.to_vec(), P::Q_DESIRED.to_vec()],
        });
        s.xi.search_from = Some(vec![0.0; 16]);
        s.filter = Some(FilterSpec::default());
        s.station = Some(StationSpec::default());
        s
    }

    /// A tip task beside the built-in pipe with the safety filter on: the base held by
    /// station-keeping, the tip moved from where it starts at the open configuration
    /// [`P::Q_OPEN`] to a point 0.6 m away, beside the pipe, in one 12 s segment.
    pub fn tip_beside_pipe() -> Self {
        let mut s = Self::obstacle_pipe_filter();
        s.name = "tip-beside-pipe".into();
        s.description = "Tip task: the tip moved 0.6 m to a point beside the pipe, the base held \
                         by station-keeping; online: safety filter, torques within 150 N·m"
            .into();
        s.goal.q_initial = P::Q_OPEN.to_vec();
        s.goal.q_desired = P::Q_OPEN.to_vec();
        s.xi.search_from = Some(vec![0.0; 16]);
        s.simulation.t_end = 25.0;
        s.station = Some(StationSpec::default());
        // The goal: 0.6 m from the start towards BESIDE_PIPE (0.12 m from the pipe's surface,
        // below it on the +x side), so at that point to rounding.
        let chain = aiauv_model::Chain::paper();
        let start =
            aiauv_control::tip::tip_in_world(&chain, &P::Q_OPEN, &[0.0; 3], &[1.0, 0.0, 0.0, 0.0]);
        let d: Vec<f64> = (0..3).map(|k| BESIDE_PIPE[k] - start[k]).collect();
        let norm = d.iter().map(|v| v * v).sum::<f64>().sqrt();
        let goal = std::array::from_fn(|k| start[k] + TIP_DISTANCE * d[k] / norm);
        s.tip = Some(TipSpec {
            waypoints: vec![goal],
            segment_time: 12.0,
            tolerance: 0.005,
            damping: 0.05,
        });
        s
    }
}

/// Duration (s) of case 2's manoeuvre in [`Scenario::paper_case2_station`].
pub const CASE2_PACE: f64 = 12.0;

/// The point beside the pipe [`Scenario::tip_beside_pipe`] moves the tip towards (world, m):
/// 0.16 m from the pipe's axis (0.12 m from its surface), below it on the +x side.
pub const BESIDE_PIPE: [f64; 3] = [0.354, 0.3, -0.413];

/// How far [`Scenario::tip_beside_pipe`] moves the tip (m).
pub const TIP_DISTANCE: f64 = 0.6;
