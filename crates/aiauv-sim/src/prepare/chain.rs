//! The vehicle's chain, its collision pairs and joint limits, the goal's configurations, and the
//! sizes a scenario may have: each field checked, every problem recorded.

use super::problems::{self, Bound, Problems};
use super::{XiMode, configuration_problem, world};
use crate::spec::{PerJoint, Scenario};
use aiauv_control::BarrierWeights;
use aiauv_model::geometry::Obstacle;
use aiauv_model::{Chain, LinkShape, SelfCollision, Vehicle};

/// The chain and its collision function, or `None` with the problems recorded.
pub(super) fn chain_and_collision(
    s: &Scenario,
    axes: &[aiauv_model::JointAxis],
    vehicle: Option<&Vehicle>,
    p: &mut Problems,
) -> Option<(Chain, SelfCollision)> {
    let chain = Chain::new(s.vehicle.link_lengths.clone(), axes.to_vec())
        .map_err(|e| {
            if p.0.is_empty() {
                p.push("vehicle", e.to_string());
            }
        })
        .ok()?;
    let pairs: Vec<(usize, usize)> = s
        .barriers
        .collision_pairs
        .iter()
        .map(|&[i, j]| (i, j))
        .collect();
    // Without a vehicle (its problems already recorded) the pairs are still checked, against
    // stand-in radii, so a bad radius is not reported again as a problem of the pairs.
    let radii: Vec<f64> = vehicle.map_or_else(
        || vec![1.0; s.vehicle.link_lengths.len()],
        |v| v.links.iter().map(|l| l.radius).collect(),
    );
    let shape = LinkShape::from(s.barriers.link_shape);
    let collision = SelfCollision::with_shape(&chain, &pairs, shape, &radii)
        .map_err(|e| p.push("barriers.collision_pairs", e.to_string()))
        .ok()?;
    Some((chain, collision))
}

/// The joint-limit barriers: poles and physical limits, each checked.
pub(super) fn limits(s: &Scenario, n: usize, p: &mut Problems) -> (Vec<f64>, Vec<f64>) {
    let b = &s.barriers;
    let before = p.0.len();
    let q_lim = p.per_joint_in("barriers.q_lim", &b.q_lim, n, Bound::Positive, "rad");
    let phys = p.per_joint_in(
        "barriers.physical_limit",
        &b.physical_limit,
        n,
        Bound::Positive,
        "rad",
    );
    if p.0.len() > before {
        // Each value refused on its own: comparing them would only repeat it.
        return (q_lim, phys);
    }
    let scalars = matches!(
        (&b.q_lim, &b.physical_limit),
        (PerJoint::Scalar(_), PerJoint::Scalar(_))
    );
    for i in (0..n).filter(|&i| !(phys[i] < q_lim[i])) {
        let (field, which) = if scalars {
            ("barriers.physical_limit".to_string(), String::new())
        } else {
            (
                format!("barriers.physical_limit[{i}]"),
                format!(" (joint {})", i + 1),
            )
        };
        p.push(
            field,
            format!(
                "= {} rad must be below the barrier pole barriers.q_lim = {} rad{which}",
                problems::num(phys[i]),
                problems::num(q_lim[i])
            ),
        );
        if scalars {
            break;
        }
    }
    (q_lim, phys)
}

/// The start, the goal and a fixed ξ(0) must be admissible.
pub(super) fn check_configurations(
    w: &BarrierWeights,
    obstacles: &[Obstacle],
    q0: &[f64],
    xi: &XiMode,
    phys: &[f64],
    t_end: f64,
    p: &mut Problems,
) {
    let q_d = &w.q_d;
    for (field, q, times) in [
        ("goal.q_initial", q0, vec![0.0]),
        ("goal.q_desired", &q_d[..], vec![0.0, t_end]),
    ] {
        for t in times {
            if let Some(m) = world::obstacle_problem(w, obstacles, q, t) {
                p.push(field, m);
            }
        }
        if let Some(m) = configuration_problem(w, q, phys, false) {
            p.push(field, m);
        }
    }
    if let XiMode::Fixed(xi0) = xi {
        let q: Vec<f64> = (0..q_d.len()).map(|i| xi0[i] + q_d[i]).collect();
        if let Some(m) = configuration_problem(w, &q, &w.model.q_lim, true) {
            p.push(
                "xi.initial",
                format!("the ξ configuration ξ_q + q_d {m}: the weights have a pole there"),
            );
        }
    }
}

/// The most links of a vehicle (64 joints: the collision pairs grow as its square).
pub const MAX_LINKS: usize = 65;
/// The most obstacles of a scenario.
pub const MAX_OBSTACLES: usize = 256;
/// The most thrusters of a vehicle.
pub const MAX_THRUSTERS: usize = 256;

/// The sizes a scenario may have: a vehicle of 2 to [`MAX_LINKS`] links, at most
/// [`MAX_OBSTACLES`] obstacles and [`MAX_THRUSTERS`] thrusters.
pub(super) fn sizes(s: &Scenario, p: &mut Problems) {
    let links = s.vehicle.link_lengths.len();
    if links < 2 {
        p.push(
            "vehicle.link_lengths",
            format!(
                "has {links} entries; a vehicle needs at least 2 links (one joint between them)"
            ),
        );
    } else if links > MAX_LINKS {
        p.push(
            "vehicle.link_lengths",
            format!("has {links} entries; at most {MAX_LINKS} links (64 joints) are supported"),
        );
    }
    if s.obstacles.len() > MAX_OBSTACLES {
        p.push(
            "obstacles",
            format!(
                "has {} entries; at most {MAX_OBSTACLES} obstacles are supported",
                s.obstacles.len()
            ),
        );
    }
    if s.vehicle.thrusters.len() > MAX_THRUSTERS {
        p.push(
            "vehicle.thrusters",
            format!(
                "has {} entries; at most {MAX_THRUSTERS} thrusters are supported",
                s.vehicle.thrusters.len()
            ),
        );
    }
}

/// `goal.q_initial`, `goal.qdot_initial`, `goal.q_desired`, one entry a joint.
pub(super) fn goal(s: &Scenario, n: usize, p: &mut Problems) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q0 = p.vector(
        "goal.q_initial",
        &s.goal.q_initial,
        n,
        "one angle per joint",
    );
    let qdot0 = p.per_joint("goal.qdot_initial", &s.goal.qdot_initial, n);
    let q_d = p.vector(
        "goal.q_desired",
        &s.goal.q_desired,
        n,
        "one angle per joint",
    );
    (q0, qdot0, q_d)
}
