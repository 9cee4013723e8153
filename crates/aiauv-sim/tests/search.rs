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
    let mut pose = w.chain.new_pose();
    w.chain.pose_into(&q, &mut pose);
    let mut m = [0.0; 6];
    w.collision.margins(&pose, &mut m);
    assert!(m.iter().all(|v| *v > 0.0));
    assert!(
        r.binding.iter().any(|b| b == "joint 3 lower limit"),
        "{:?}",
        r.binding
    );
}
