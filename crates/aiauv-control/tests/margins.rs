//! The margins' readers' questions: every message about a margin, and where on the robot it is
//! crossed, answered by the layout for each kind of margin.

use aiauv_control::{BarrierWeights, MarginEvent, MarginId, MarginLayout, MarginValues, fixtures};
use aiauv_model::geometry::Shape;
use aiauv_model::{LinkShape, ObstacleBarrier, SelfCollision, WorldContext};
use nalgebra::{Rotation3, Vector3};

/// The paper's weights with capsule links (radius 0.085 m) and one sphere obstacle watched by
/// links 5 and 7, the base moved and turned.
fn capsules_and_a_ball() -> (BarrierWeights, Shape) {
    let mut w = fixtures::weights(1.0);
    w.model_mut().collision = SelfCollision::with_shape(
        &w.model.chain,
        &SelfCollision::PAPER_PAIRS,
        LinkShape::Capsule,
        &[0.085; 9],
    )
    .unwrap();
    w.model_mut().obstacles = ObstacleBarrier {
        weights: vec![1.0],
        beta_o: vec![0.0; 8],
        links: vec![4, 6],
        shape: LinkShape::Capsule,
        radii: vec![0.085; 9],
    };
    let ball = Shape::Sphere {
        centre: Vector3::new(1.1, 0.7, -0.4),
        radius: 0.3,
    };
    w.context = WorldContext {
        t: 0.0,
        base_p: Vector3::new(0.3, -0.2, 0.5),
        base_r: *Rotation3::from_euler_angles(0.2, -0.1, 0.7).matrix(),
        obstacles: vec![ball],
    };
    (w, ball)
}

/// Every message about a margin, of each kind at each event, in one table: what the monitor,
/// the ξ monitor, the prediction and the report print.
#[test]
fn every_margin_is_worded_the_same_everywhere() {
    let (w, _) = capsules_and_a_ball();
    let layout = MarginLayout::new(&w, &["pipe".to_string()]);
    let pair = MarginId::Pair(3); // (3, 7) of the paper's pairs, 1-based
    let joint = MarginId::Joint(1);
    let obstacle = MarginId::Obstacle {
        obstacle: 0,
        link: 6,
    };
    let q_lim = format!("{:.6}", fixtures::Q_LIM);
    let pole = "(the controller's weights pass a pole)";
    let table = [
        (
            pair,
            MarginEvent::Crossed,
            "links 3 and 7 collided (their capsules overlap)".to_string(),
        ),
        (
            pair,
            MarginEvent::XiCrossed,
            format!(
                "the ξ configuration ξ_q + q_d crossed the collision barrier of links 3 and 7 {pole}"
            ),
        ),
        (
            pair,
            MarginEvent::XiNear,
            format!(
                "the ξ configuration ξ_q + q_d is next to the collision barrier of links 3 and 7 {pole}"
            ),
        ),
        (
            pair,
            MarginEvent::Predicted,
            "predicted clearance of links 3 and 7".to_string(),
        ),
        (
            pair,
            MarginEvent::Sampled,
            "links 3 and 7 overlap".to_string(),
        ),
        (
            joint,
            MarginEvent::Crossed,
            format!("joint 2 crossed its barrier limit ±{q_lim} rad"),
        ),
        (
            joint,
            MarginEvent::XiCrossed,
            format!("the ξ configuration of joint 2 crossed the barrier limit ±{q_lim} rad {pole}"),
        ),
        (
            joint,
            MarginEvent::XiNear,
            format!(
                "the ξ configuration of joint 2 is next to the barrier limit ±{q_lim} rad {pole}"
            ),
        ),
        (
            joint,
            MarginEvent::Predicted,
            "predicted physical limit of joint 2".to_string(),
        ),
        (
            joint,
            MarginEvent::Sampled,
            "joint 2 at its limit".to_string(),
        ),
        (
            obstacle,
            MarginEvent::Crossed,
            "link 7 hit obstacle \"pipe\"".to_string(),
        ),
        (
            obstacle,
            MarginEvent::XiCrossed,
            format!(
                "the ξ configuration of link 7 crossed the barrier of obstacle \"pipe\" {pole}"
            ),
        ),
        (
            obstacle,
            MarginEvent::XiNear,
            format!(
                "the ξ configuration of link 7 is next to the barrier of obstacle \"pipe\" {pole}"
            ),
        ),
        (
            obstacle,
            MarginEvent::Predicted,
            "predicted clearance of link 7 to obstacle \"pipe\"".to_string(),
        ),
        (
            obstacle,
            MarginEvent::Sampled,
            "link 7 touches obstacle pipe".to_string(),
        ),
    ];
    for (id, event, want) in table {
        assert_eq!(layout.say(&w, id, event), want, "{id:?} at {event:?}");
    }
    assert_eq!(layout.describe(pair).to_string(), "links 3 and 7");
    assert_eq!(layout.describe(joint).to_string(), "joint 2");
    assert_eq!(
        layout.describe(obstacle).to_string(),
        "link 7 and obstacle \"pipe\""
    );
    // Spheres are named as such; an unnamed obstacle by its number.
    let spheres = fixtures::weights(1.0);
    let mut unnamed = w.clone();
    unnamed.model_mut().collision = spheres.model.collision.clone();
    let layout = MarginLayout::new(&unnamed, &[]);
    assert_eq!(
        layout.say(&unnamed, MarginId::Pair(0), MarginEvent::Crossed),
        "links 1 and 5 collided (their spheres overlap)"
    );
    assert_eq!(
        layout.say(&unnamed, obstacle, MarginEvent::Crossed),
        "link 7 hit obstacle \"#1\""
    );
}

/// Where a margin is crossed, checked against the margin's own value: the located point of an
/// (obstacle, link) pair is on the link's surface, its clearance from the obstacle's; that of a
/// pair is midway between the two links' cores; that of a joint is the joint's origin in the
/// world.
#[test]
fn a_located_crossing_is_where_its_margin_is_measured() {
    let (w, ball) = capsules_and_a_ball();
    let layout = MarginLayout::new(&w, &["ball".to_string()]);
    let mut values = MarginValues::new(&w);
    let q_tilde = [0.3, -0.4, 0.5, 0.2, -0.6, 0.1, 0.4, -0.2];
    values.compute(&w, &q_tilde);
    let (pose, ctx) = (values.pose(), &w.context);
    let Shape::Sphere { centre, radius } = ball else {
        unreachable!()
    };
    let mut worst = 0.0_f64;
    for (k, &id) in layout.ids().iter().enumerate() {
        let at = layout
            .locate(&w, pose, ctx, id)
            .expect("every margin of w is located");
        if let Some((_, link)) = id.obstacle() {
            assert_eq!(at.links, vec![link]);
            let clearance = values.physical(&layout, &[], k);
            // On the obstacle's side: the clearance is the point's distance to the ball's surface.
            worst = worst.max(((at.point - centre).norm() - radius - clearance).abs());
            // On the link's surface: one radius from its core segment.
            let (a, b, r) = w.model.obstacles.link_core(&w.model.chain, pose, ctx, link);
            let s = ((at.point - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            worst = worst.max(((at.point - (a + (b - a) * s)).norm() - r).abs());
        } else if let Some(p) = id.pair() {
            let pair = w.model.collision.pairs()[p];
            assert_eq!(at.links, vec![pair.i, pair.j]);
            let (a, b) = w.model.collision.closest_points(pose, p);
            let world = |v: Vector3<f64>| ctx.base_p + ctx.base_r * v;
            let (da, db) = ((at.point - world(a)).norm(), (at.point - world(b)).norm());
            worst = worst
                .max((da - db).abs())
                .max((da + db - (b - a).norm()).abs());
        } else {
            let MarginId::Joint(i) = id else {
                panic!("a margin this test does not know: {id:?}")
            };
            if i + 1 < w.model.chain.links() {
                assert_eq!(at.links, vec![i, i + 1]);
                let back = ctx.base_r.transpose() * (at.point - ctx.base_p);
                worst = worst.max((back - pose.origins[i + 1]).norm());
            }
        }
    }
    // Metre-sized lengths through a few rotations and square roots: 2.7e-16 measured.
    assert!(worst < 1e-15, "worst residual {worst:e}");
    // A margin that is not the weights' is not located.
    let none = WorldContext {
        obstacles: Vec::new(),
        ..ctx.clone()
    };
    let obstacle = MarginId::Obstacle {
        obstacle: 0,
        link: 6,
    };
    assert!(layout.locate(&w, pose, &none, obstacle).is_none());
    assert!(layout.locate(&w, pose, ctx, MarginId::Pair(99)).is_none());
}
