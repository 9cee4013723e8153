//! `simulation.columns = "state"`: the state read off the integrator's dense output, nothing
//! of the closed loop evaluated at a sample. Recording does not feed back into the integration
//! here, so every state column of such a run is the full run's, bit for bit, with the same
//! steps; the summary keeps what the state gives and leaves the rest null.

use aiauv_sim::{ColumnSet, RunOutput, Scenario, WorldPreset, run};

fn with_columns(s: &Scenario, c: ColumnSet) -> Scenario {
    let mut s = s.clone();
    s.simulation.columns = c;
    s
}

/// Every state column of `state` is the same-named column of `all`, bit for bit.
fn same_state(name: &str, all: &RunOutput, state: &RunOutput) {
    let (a, b) = (&all.trajectory, &state.trajectory);
    assert_eq!(a.len(), b.len(), "{name}: samples");
    for (j, col) in b.columns().iter().enumerate() {
        let k = a.columns().iter().position(|c| c == col);
        let k = k.unwrap_or_else(|| panic!("{name}: {col} is not a column of the full run"));
        for r in 0..a.len() {
            assert_eq!(
                a.row(r)[k].to_bits(),
                b.row(r)[j].to_bits(),
                "{name}: {col} at sample {r}"
            );
        }
    }
    assert_eq!(all.summary.solver, state.summary.solver, "{name}: steps");
}

/// The scenes of every plant and loop a state layout can record: the paper's cases, tracking,
/// the obstacle scenes with the filter, station-keeping, and the sampled-data loop
/// of the ocean (sensors with noise and latency, perception, a current) — each over its first
/// seconds (4 s, the ocean's 1.5 s), past the transient where the loops do most of their work.
fn scenes() -> Vec<(String, Scenario)> {
    let short = |mut s: Scenario, t: f64| {
        s.simulation.t_end = s.simulation.t_end.min(t);
        if let Some(h) = &mut s.xi.predict_horizon {
            *h = h.min(t);
        }
        s
    };
    let mut out: Vec<(String, Scenario)> = aiauv_sim::BUILTINS
        .iter()
        // The tip task refuses the layout; the unfiltered obstacle scenes spend half a minute
        // in their ξ(0) search, and their filtered twins run the same loop with obstacles.
        .filter(|(name, _)| {
            !["tip-beside-pipe", "obstacle-pipe", "obstacle-moving-ball"].contains(name)
        })
        .map(|(name, make)| (name.to_string(), short(make(), 4.0)))
        .collect();
    for name in ["obstacle-pipe-filter", "paper-case2-station"] {
        let s = WorldPreset::Ocean.apply(&Scenario::builtin(name).unwrap());
        out.push((format!("{name} in the ocean"), short(s, 1.5)));
    }
    out
}

#[test]
fn the_state_columns_are_the_full_runs_bit_for_bit() {
    for (name, s) in scenes() {
        let all = run(&with_columns(&s, ColumnSet::All)).unwrap();
        let state = run(&with_columns(&s, ColumnSet::State)).unwrap();
        same_state(&name, &all, &state);
        let n = s.vehicle.link_lengths.len() - 1;
        let mut want = 1 + 4 * n;
        if state.trajectory.layout.base.is_some() {
            want += 10;
        }
        if state.trajectory.layout.q_desired.is_some() {
            want += n;
        }
        if state.trajectory.layout.measured.is_some() {
            want += 2 * n;
        }
        assert_eq!(state.trajectory.columns().len(), want, "{name}");
        assert!(state.trajectory.layout.derived.is_none(), "{name}");
        // What the summary makes of the state is the full run's; the rest is not recorded.
        let (a, b) = (&all.summary, &state.summary);
        assert_eq!(a.status, b.status, "{name}");
        assert_eq!(a.t_final, b.t_final, "{name}");
        assert_eq!(a.final_error_norm, b.final_error_norm, "{name}");
        assert_eq!(a.final_velocity_norm, b.final_velocity_norm, "{name}");
        assert_eq!(a.settle_time_1e_2, b.settle_time_1e_2, "{name}");
        assert_eq!(a.settle_time_1e_3, b.settle_time_1e_3, "{name}");
        assert_eq!(a.tracking_error_late, b.tracking_error_late, "{name}");
        assert_eq!(
            (a.max_abs_q, a.max_abs_q_joint, a.physical_limits_respected),
            (b.max_abs_q, b.max_abs_q_joint, b.physical_limits_respected),
            "{name}"
        );
        assert_eq!(a.x_energy, b.x_energy, "{name}");
        assert_eq!(a.control_effort, b.control_effort, "{name}");
        assert_eq!(a.disturbance_energy, b.disturbance_energy, "{name}");
        assert_eq!(a.final_rpy, b.final_rpy, "{name}");
        assert_eq!(a.samples, b.samples, "{name}");
        assert_eq!((a.columns, b.columns), (ColumnSet::All, ColumnSet::State));
        for v in [
            b.min_clearance,
            b.xi_min_clearance,
            b.hji1_min,
            b.hji2_max,
            b.z1_energy,
            b.w_energy,
            b.l2_gain_estimate,
        ] {
            assert!(v.is_nan(), "{name}: {v}");
        }
        assert!(b.min_clearance_per_pair.values().all(|v| v.is_nan()));
        assert!(b.obstacles.values().all(|o| o.min_clearance.is_nan()));
        assert!(!b.hji_held && !b.hji_printed_held, "{name}");
        assert!(b.max_abs_tau.is_none() && b.command_clipped_time.is_none());
        assert!(b.filter.is_none() && b.station.is_none(), "{name}");
    }
}

/// The contact monitor does not need the recorded columns: a run into the pipe stops at the same
/// located contact, and the summary reports it.
#[test]
fn a_contact_is_located_and_reported_without_the_derived_columns() {
    let text = include_str!("../../../scenarios/obstacle-pipe-unsearched.toml");
    let s = Scenario::from_toml(text).unwrap();
    let all = run(&with_columns(&s, ColumnSet::All)).unwrap();
    let state = run(&with_columns(&s, ColumnSet::State)).unwrap();
    same_state("obstacle-pipe-unsearched", &all, &state);
    assert_eq!(all.summary.error, state.summary.error);
    let c = state.summary.clearance_at_contact.unwrap();
    assert!(c <= 0.0 && c > -1e-9, "{c}");
    assert_eq!(all.summary.clearance_at_contact, Some(c));
    let pipe = &state.summary.obstacles["pipe"];
    assert_eq!((pipe.min_clearance, pipe.link), (c, 7));
    assert_eq!(pipe, &all.summary.obstacles["pipe"]);
}

#[test]
fn a_tip_task_refuses_the_state_columns_by_field() {
    let s = with_columns(
        &Scenario::builtin("tip-beside-pipe").unwrap(),
        ColumnSet::State,
    );
    let err = aiauv_sim::prepare(&s).err().unwrap().to_string();
    assert!(
        err.contains("simulation.columns") && err.contains("[tip]"),
        "{err}"
    );
}

/// The key reads and writes; a wrong value names the field and the choices; `summary.json` says
/// `"columns": "state"` and leaves the unrecorded entries null, and has no key for `all` (the
/// files of every earlier run stay as they were).
#[test]
fn the_key_round_trips_and_the_summary_says_what_it_recorded() {
    let s = with_columns(&Scenario::paper_case1(), ColumnSet::State);
    let text = s.to_toml();
    assert!(text.contains("columns = \"state\""), "{text}");
    assert_eq!(Scenario::from_toml(&text).unwrap(), s);
    assert!(!Scenario::paper_case1().to_toml().contains("columns"));
    let bad = text.replace("columns = \"state\"", "columns = \"some\"");
    let err = Scenario::from_toml(&bad).err().unwrap().to_string();
    assert!(err.contains("all") && err.contains("state"), "{err}");
    let mut short = s.clone();
    short.simulation.t_end = 1.0;
    let json = aiauv_sim::summary_json(&run(&short).unwrap().summary);
    assert_eq!(json["columns"], "state");
    assert!(
        json["hji1_min"].is_null() && json["min_clearance"].is_null(),
        "{json}"
    );
    assert!(json["final_error_norm"].is_number());
    short.simulation.columns = ColumnSet::All;
    let json = aiauv_sim::summary_json(&run(&short).unwrap().summary);
    assert!(json.get("columns").is_none());
}
