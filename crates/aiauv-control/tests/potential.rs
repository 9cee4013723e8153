//! The artificial potential field (Khatib 1986): its command against a finite difference of its
//! potential, its reach, its settings, and an update with it that allocates nothing.

use aiauv_control::potential::CLEARANCE_FLOOR;
use aiauv_control::{
    ControlError, Controller, ControllerConfig, Measurement, ObstacleState, PotentialConfig,
    PotentialField, fixtures,
};
use aiauv_model::geometry::Shape;
use aiauv_model::{Chain, ChainPose};
use nalgebra::{Matrix3, Vector3};

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

/// Case 2's weights among `ball` (capsule links), the base shifted and turned.
fn weights(ball: Shape) -> aiauv_control::BarrierWeights {
    let mut w = fixtures::paper_case2_filtered(1e-3, &[ball], None).weights;
    w.context.base_p = Vector3::new(0.05, -0.1, 0.02);
    let (s, c) = (0.2f64.sin(), 0.2f64.cos());
    w.context.base_r = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
    w
}

/// Link 7's core midpoint (0-based 6) in the world at `q`.
fn link_mid(w: &aiauv_control::BarrierWeights, q: &[f64]) -> Vector3<f64> {
    let chain: &Chain = &w.model.chain;
    let mut pose: ChainPose = chain.new_pose();
    chain.pose_into(q, &mut pose);
    let (a, b, _) = w.model.obstacles.link_core(chain, &pose, &w.context, 6);
    0.5 * (a + b)
}

/// A ball of 0.05 m beside link 7 at `q`, its surface `gap` m off the link's.
fn ball_beside(q: &[f64], gap: f64) -> Shape {
    let w = weights(Shape::Sphere {
        centre: Vector3::new(9.0, 9.0, 9.0),
        radius: 0.05,
    });
    let dir = Vector3::new(0.3, -0.4, 0.866).normalize();
    Shape::Sphere {
        centre: link_mid(&w, q) + dir * (0.085 + 0.05 + gap),
        radius: 0.05,
    }
}

fn clearances(w: &aiauv_control::BarrierWeights, q: &[f64]) -> Vec<f64> {
    let mut m = aiauv_control::MarginValues::new(w);
    let qt: Vec<f64> = q.iter().zip(&w.q_d).map(|(a, b)| a - b).collect();
    m.compute(w, &qt);
    m.obstacle_clearance.clone()
}

/// `u_rep = −∂U/∂q` against central differences of `U` over each joint. With the step h the
/// truncation is ≈ h² U‴/6 and the rounding ≈ ε U / h; at h = 1e-6 rad both are below 1e-7 of
/// the gradient's scale here; checked at 1e-6 of it.
#[test]
fn the_command_is_minus_the_gradient_of_the_potential() {
    let q = fixtures::Q_INITIAL;
    for gap in [0.02, 0.05, 0.12] {
        let w = weights(ball_beside(&q, gap));
        let cfg = PotentialConfig {
            gain: 1e-3,
            range: 0.3,
            clearance: 0.0,
        };
        let rho = clearances(&w, &q);
        // Several pairs within ρ₀, none at the floor: the field is smooth here.
        assert!(
            rho.iter().filter(|r| **r < cfg.range).count() >= 1,
            "{rho:?}"
        );
        assert!(rho.iter().all(|r| *r > CLEARANCE_FLOOR), "{rho:?}");
        let mut f = PotentialField::new(cfg, &w).unwrap();
        let mut u = vec![0.0; 8];
        f.repulsion(&w, &q, &mut u);
        let scale = u.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(scale > 0.0);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for k in 0..8 {
            let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
            qp[k] += h;
            qm[k] -= h;
            let fd = -(f.energy(&w, &qp) - f.energy(&w, &qm)) / (2.0 * h);
            worst = worst.max((fd - u[k]).abs() / scale);
        }
        assert!(
            worst < 1e-6,
            "gap {gap}: relative error {worst:e} of {scale}"
        );
    }
}

/// The pair's force `η (1/ρ − 1/ρ₀)/ρ²`: zero at and beyond ρ₀, growing without bound as
/// ρ → 0 until the floor, where it is held; the field of a ball beyond ρ₀ of every link is zero.
#[test]
fn the_field_vanishes_beyond_its_range_and_grows_near_contact() {
    let cfg = PotentialConfig {
        gain: 2e-3,
        range: 0.25,
        clearance: 0.0,
    };
    assert_eq!(cfg.force(0.25), 0.0);
    assert_eq!(cfg.force(0.26), 0.0);
    assert_eq!(cfg.energy(0.3), 0.0);
    let mut last = 0.0;
    for k in 1..=200 {
        let rho = 0.25 * (1.0 - k as f64 / 200.0) + CLEARANCE_FLOOR * k as f64 / 200.0;
        let f = cfg.force(rho);
        assert!(f > last, "ρ = {rho}: {f} ≤ {last}");
        last = f;
    }
    let at = cfg.force(CLEARANCE_FLOOR);
    assert_eq!(cfg.force(0.0), at);
    assert_eq!(cfg.force(-0.01), at);
    assert!(at.is_finite());
    // By hand at ρ = 0.05: 2e-3 (20 − 4) / 0.0025.
    assert!((cfg.force(0.05) - 2e-3 * 16.0 / 0.0025).abs() < 1e-9);
    let q = fixtures::Q_INITIAL;
    let w = weights(ball_beside(&q, 1.5));
    assert!(clearances(&w, &q).iter().all(|r| *r > 0.25));
    let mut f = PotentialField::new(cfg, &w).unwrap();
    let mut u = vec![1.0; 8];
    f.repulsion(&w, &q, &mut u);
    assert_eq!(u, vec![0.0; 8]);
    // Measured from a kept clearance of 1.3 m, the same ball is within reach.
    let mut g = PotentialField::new(
        PotentialConfig {
            clearance: 1.3,
            ..cfg
        },
        &w,
    )
    .unwrap();
    g.repulsion(&w, &q, &mut u);
    assert!(u.iter().any(|v| *v != 0.0));
}

#[test]
fn bad_settings_are_typed_errors_naming_the_field() {
    let w = weights(ball_beside(&fixtures::Q_INITIAL, 0.1));
    let ok = PotentialConfig {
        gain: 1e-3,
        range: 0.2,
        clearance: 0.02,
    };
    for (bad, field) in [
        (PotentialConfig { gain: 0.0, ..ok }, "potential.gain"),
        (
            PotentialConfig {
                gain: f64::NAN,
                ..ok
            },
            "potential.gain",
        ),
        (PotentialConfig { range: -0.1, ..ok }, "potential.range"),
        (PotentialConfig { range: 1e-4, ..ok }, "potential.range"),
        (
            PotentialConfig {
                clearance: -0.01,
                ..ok
            },
            "potential.clearance",
        ),
    ] {
        match PotentialField::new(bad, &w) {
            Err(ControlError::BadSetting { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{bad:?}: {other:?}"),
        }
        let cfg = ControllerConfig {
            potential: Some(bad),
            ..fixtures::paper_case2(1e-3)
        };
        assert!(matches!(
            Controller::new(cfg, &[]),
            Err(ControlError::BadSetting { .. })
        ));
    }
}

/// With the field the update adds `u_rep` to `u*` and allocates nothing.
#[test]
fn an_update_with_the_field_adds_its_command_and_allocates_nothing() {
    let q = fixtures::Q_INITIAL;
    let ball = ball_beside(&q, 0.02);
    let mut cfg = fixtures::paper_case2_filtered(1e-3, &[ball], None);
    cfg.filter = None;
    let pot = PotentialConfig {
        gain: 1e-3,
        range: 0.2,
        clearance: 0.0,
    };
    let plain = Controller::new(cfg.clone(), &[]).unwrap();
    cfg.potential = Some(pot);
    let mut c = Controller::new(cfg, &[]).unwrap();
    let mut plain = plain;
    let qdot = [0.0; 8];
    let obstacles = [ObstacleState {
        shape: ball,
        velocity: Vector3::zeros(),
        velocity_error: 0.0,
    }];
    let m = Measurement {
        obstacles: &obstacles,
        ..Measurement::joints(&q, &qdot)
    };
    let a = plain.update(0.0, &m).unwrap().to_vec();
    let b = c.update(0.0, &m).unwrap().to_vec();
    let mut expected = vec![0.0; 8];
    PotentialField::new(pot, c.weights())
        .unwrap()
        .repulsion(c.weights(), &q, &mut expected);
    assert!(expected.iter().any(|v| v.abs() > 1e-3), "{expected:?}");
    assert_eq!(c.repulsion(), &expected[..]);
    assert_ne!(a, b);
    for i in 0..8 {
        assert_eq!(c.u_star()[i], plain.u_star()[i]);
    }
    let n = test_support::count(|| {
        for k in 1..50 {
            c.update(k as f64 * 1e-3, &m).unwrap();
        }
    });
    assert_eq!(n, 0);
}
