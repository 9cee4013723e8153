//! The scene columns of a trajectory (`Trajectory::with_scene`): the link frames are where the
//! clearances say they are, and the obstacles move as prescribed.

use aiauv_sim::{Scenario, prepare, run};

fn frame(tr: &aiauv_sim::Trajectory, k: usize, name: &str) -> [f64; 3] {
    let j = tr
        .columns()
        .iter()
        .position(|c| c == &format!("{name}_x"))
        .unwrap_or_else(|| panic!("no column {name}_x"));
    let r = tr.row(k);
    [r[j], r[j + 1], r[j + 2]]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn frames_reproduce_the_sphere_clearances() {
    let s = Scenario::paper_case1();
    let out = run(&s).expect("runs");
    let p = prepare(&s).expect("valid");
    let chain = p.vehicle.chain();
    let tr = out.trajectory.with_scene(&chain, &p.world);
    assert!(tr.layout.check_unique().is_ok());
    let before = out.trajectory.columns().len();
    assert_eq!(&tr.columns()[..before], out.trajectory.columns());
    assert_eq!(tr.columns().len(), before + 3 * (chain.links() + 1));
    let l = chain.lengths();
    let mut worst = 0.0f64;
    for k in (0..tr.len()).step_by(97) {
        // The double integrator's base stays at the origin.
        assert_eq!(frame(&tr, k, "frame1"), [0.0; 3]);
        for i in 0..chain.links() {
            let a = frame(&tr, k, &format!("frame{}", i + 1));
            let b = if i + 1 < chain.links() {
                frame(&tr, k, &format!("frame{}", i + 2))
            } else {
                frame(&tr, k, "tip")
            };
            worst = worst.max((dist(a, b) - l[i]).abs());
        }
        // Clearance of a pair of the paper's spheres from the frames: centres at mid-link.
        for (a, b) in aiauv_model::SelfCollision::PAPER_PAIRS {
            let mid = |i: usize| {
                let p = frame(&tr, k, &format!("frame{i}"));
                let q = if i < chain.links() {
                    frame(&tr, k, &format!("frame{}", i + 1))
                } else {
                    frame(&tr, k, "tip")
                };
                [
                    0.5 * (p[0] + q[0]),
                    0.5 * (p[1] + q[1]),
                    0.5 * (p[2] + q[2]),
                ]
            };
            let c = dist(mid(a), mid(b)) - 0.5 * (l[a - 1] + l[b - 1]);
            let recorded = tr.column(&format!("clearance_{a}_{b}")).expect("column")[k];
            worst = worst.max((c - recorded).abs());
        }
    }
    // Measured 3.3e-16 m: the same kinematics.
    assert!(worst < 1e-12, "{worst}");
    // Idempotent.
    assert_eq!(tr.with_scene(&chain, &p.world), tr);
}

#[test]
fn moving_obstacles_have_their_positions() {
    let s = Scenario::obstacle_moving_ball();
    let p = prepare(&s).expect("valid");
    // Three samples of a hand-made trajectory are enough: the positions depend on t alone.
    let mut tr = aiauv_sim::Trajectory {
        layout: p.columns.clone(),
        values: Vec::new(),
    };
    for k in 0..3 {
        let mut row = vec![0.0; p.columns.len()];
        row[0] = 2.5 * k as f64;
        if let Some(b) = p.columns.base {
            row[b.quaternion] = 1.0;
        }
        tr.values.extend(row);
    }
    let tr = tr.with_scene(&p.vehicle.chain(), &p.world);
    for o in p.world.obstacles() {
        for k in 0..3 {
            let at = frame(&tr, k, &format!("pos_obstacle_{}", o.name));
            let expected = match o.at(2.5 * k as f64) {
                aiauv_model::geometry::Shape::Sphere { centre, .. } => centre,
                aiauv_model::geometry::Shape::Capsule { a, .. } => a,
                aiauv_model::geometry::Shape::HalfSpace { point, .. } => point,
            };
            assert_eq!(at, [expected.x, expected.y, expected.z]);
        }
    }
    assert!(
        p.world.obstacles().iter().any(|o| o.at(0.0) != o.at(5.0)),
        "the scene has a moving obstacle"
    );
}
