//! The ξ(0) search against its own constraints, checked independently of the solver.

use aiauv_sim::{HJI_TOL, Scenario, XiMode, prepare, search_xi0};

#[test]
fn search_moves_an_inadmissible_start_to_an_admissible_point() {
    let s = Scenario::paper_case1();
    let mut p = prepare(&s).unwrap();
    let XiMode::Search { mut from, .. } = p.xi.clone() else {
        panic!()
    };
    // Push joint 3 beyond its physical limit and make the velocity part large: inadmissible.
    from[2] -= 0.3;
    from[10] = 10.0;
    let x0 = p.x0();
    let phys = p.physical_limit.clone();
    let r = search_xi0(&mut p.game, &x0, &from, &phys, 2000).unwrap();
    assert!(!r.start_feasible && r.distance > 0.29, "{r:?}");
    // Independent check of every constraint at the result.
    let c = p.game.certify(&x0, &r.xi0).unwrap();
    assert!(c.hji1 >= -HJI_TOL && c.hji2 <= HJI_TOL, "{c:?}");
    let w = p.weights();
    for i in 0..8 {
        let q = r.xi0[i] + w.q_d[i];
        assert!(q.abs() <= phys[i] + 1e-12, "joint {}: {q}", i + 1);
    }
    let q: Vec<f64> = (0..8).map(|i| r.xi0[i] + w.q_d[i]).collect();
    let mut pose = w.model.chain.new_pose();
    w.model.chain.pose_into(&q, &mut pose);
    let mut m = [0.0; 6];
    w.model.collision.margins(&pose, &mut m);
    assert!(m.iter().all(|v| *v > 0.0));
    assert!(
        r.binding.iter().any(|b| b == "joint 3 lower limit"),
        "{:?}",
        r.binding
    );
}

/// Every constraint of the search at `xi`, checked here: HJI at t = 0, the physical limits of
/// `ξ_q + q_d`, the ξ configuration free of collisions.
fn admissible(p: &mut aiauv_sim::Prepared, x0: &[f64], xi: &[f64]) -> bool {
    let c = p.game.certify(x0, xi).unwrap();
    let w = p.weights();
    let q: Vec<f64> = (0..8).map(|i| xi[i] + w.q_d[i]).collect();
    let mut pose = w.model.chain.new_pose();
    w.model.chain.pose_into(&q, &mut pose);
    let mut m = [0.0; 6];
    w.model.collision.margins(&pose, &mut m);
    c.hji1 >= -HJI_TOL
        && c.hji2 <= HJI_TOL
        && (0..8).all(|i| q[i].abs() <= p.physical_limit[i] + 1e-12)
        && m.iter().all(|v| *v > 0.0)
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The search's result is the nearest admissible point where that point is known: joint 3
/// pushed 0.3 rad beyond its lower limit, everything else admissible, so the nearest admissible
/// point puts joint 3 back on its limit (distance exactly 0.3) — checked admissible here. The
/// result may be no farther (upper bound) and no nearer (lower bound: every point nearer than
/// 0.3 violates the limit).
#[test]
fn search_finds_the_nearest_admissible_point_when_it_is_known() {
    let s = Scenario::paper_case1();
    let mut p = prepare(&s).unwrap();
    let XiMode::Search { from: xi_0, .. } = p.xi.clone() else {
        panic!()
    };
    let x0 = p.x0();
    let lo = -p.physical_limit[2] - p.weights().q_d[2];
    assert_eq!(xi_0[2], lo, "ξ_0 has joint 3 on its lower limit");
    // Not on the knife edge: the known answer is admissible with margin in HJI.
    assert!(admissible(&mut p, &x0, &xi_0));
    let mut from = xi_0.clone();
    from[2] -= 0.3;
    assert!(!admissible(&mut p, &x0, &from));
    let phys = p.physical_limit.clone();
    let r = search_xi0(&mut p.game, &x0, &from, &phys, 2000).unwrap();
    assert!(admissible(&mut p, &x0, &r.xi0), "{r:?}");
    let known = dist(&xi_0, &from);
    assert!((known - 0.3).abs() < 1e-15);
    // Measured: exactly 0.3 (the solver starts from the projection of `from` onto the joint
    // bounds, which is the answer, and stays); tolerances 1e-9 either side.
    eprintln!("nearest admissible: off by {:e}", r.distance - known);
    assert!(
        r.distance <= known + 1e-9,
        "{} farther than {known}",
        r.distance
    );
    assert!(
        r.distance >= known - 1e-9,
        "{} nearer than {known}",
        r.distance
    );
    assert!((r.distance - dist(&r.xi0, &from)).abs() < 1e-15);
    assert!(r.binding.iter().any(|b| b == "joint 3 lower limit"));
}

/// The constraint "predicted run completes": a predictor (independent of the loop) whose run
/// fails whenever ξ's first velocity component is below −9.5, reaching the further the nearer
/// it is, and has no margins otherwise. ξ_0 (−10 there) is admissible at t = 0 but its predicted
/// run fails, so the search must move ξ(0) to where the run completes: ξ_9 ≥ −9.5, no farther
/// than the graded constraint's 1e-3 offset beyond it (the nearest such point, the others
/// untouched, is admissible at t = 0: checked).
#[test]
fn a_predicted_run_that_fails_moves_the_search() {
    use aiauv_sim::{Predicted, Prediction, search_xi0_predicted};
    let s = Scenario::paper_case1();
    let mut p = prepare(&s).unwrap();
    let XiMode::Search { from, .. } = p.xi.clone() else {
        panic!()
    };
    let x0 = p.x0();
    assert_eq!(from[8], -10.0);
    let bound = -9.5;
    let mut nearest = from.clone();
    nearest[8] = bound + 1e-3;
    assert!(admissible(&mut p, &x0, &nearest));
    let predicted = Predicted {
        names: Vec::new(),
        required: Vec::new(),
        predict: Box::new(move |xi: &[f64]| Prediction {
            margins: Vec::new(),
            failure: (xi[8] < bound)
                .then(|| ((1.0 - (bound - xi[8])).clamp(0.0, 1.0), "diverged".into())),
        }),
    };
    let phys = p.physical_limit.clone();
    let r = search_xi0_predicted(&mut p.game, &x0, &from, &phys, 500, Some(predicted)).unwrap();
    assert!(!r.start_feasible, "ξ_0's predicted run fails: {r:?}");
    assert!(r.xi0[8] >= bound, "{}", r.xi0[8]);
    assert!(admissible(&mut p, &x0, &r.xi0));
    let known = dist(&nearest, &from);
    // Measured: 0.500076 against the bound's 0.501.
    eprintln!("predicted run: distance {} (nearest {known})", r.distance);
    assert!(
        r.distance >= 0.5 && r.distance <= known + 1e-6,
        "distance {} (nearest {known})",
        r.distance
    );
}
