//! The obstacles of a scenario, and the admissibility of a configuration.

use super::problems::{Bound, Problems, num};
use crate::spec::{MotionSpec, Scenario, ShapeField, ShapeSpec};
use aiauv_control::BarrierWeights;
use aiauv_model::geometry::{Motion, Obstacle, Shape};
use aiauv_model::{LinkShape, ObstacleBarrier, Vehicle, WorldContext};
use nalgebra::Vector3;

/// The obstacles of a scenario, validated.
fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// The largest obstacle size or distance from the origin (m) a scene may have.
const MAX_WORLD: f64 = 1e6;

/// Each coordinate of a point or vector finite and within ±[`MAX_WORLD`].
fn point(field: String, v: &[f64; 3], unit: &str, p: &mut Problems) {
    p.all_in(&field, v, Bound::AbsUpTo(MAX_WORLD), unit);
}

/// The shape of obstacle `f` (a field prefix for messages), each of its dimensions checked: a
/// radius in (0, [`MAX_WORLD`]], a point within ±[`MAX_WORLD`], a direction non-zero.
fn shape(spec: &ShapeSpec, f: &str, p: &mut Problems) -> Shape {
    for (name, value) in spec.fields() {
        let field = format!("{f}.shape.{name}");
        match value {
            ShapeField::Radius(r) => {
                if let Some(why) = Bound::PositiveUpTo(MAX_WORLD).refuses(r, " m") {
                    p.push(field, format!("= {} m {why}", num(r)));
                }
            }
            ShapeField::Point(v) => point(field, &v, "m", p),
            ShapeField::Direction(v) => {
                let n = v3(&v).norm();
                if !(n > 0.0 && n.is_finite()) {
                    p.push(field, "must be a non-zero vector");
                }
            }
        }
    }
    spec.shape()
}

/// The motion of obstacle `f`, checked.
fn motion(spec: &MotionSpec, f: &str, p: &mut Problems) -> Motion {
    match spec {
        MotionSpec::Static => Motion::Static,
        MotionSpec::ConstantVelocity { velocity } => {
            point(format!("{f}.motion.velocity"), velocity, "m/s", p);
            Motion::ConstantVelocity(v3(velocity))
        }
        MotionSpec::Waypoints { times, offsets } => {
            if times.len() != offsets.len() || times.is_empty() {
                p.push(
                    format!("{f}.motion"),
                    format!(
                        "needs as many offsets as times (got {} and {})",
                        offsets.len(),
                        times.len()
                    ),
                );
            }
            if times.windows(2).any(|w| !(w[1] > w[0])) {
                p.push(format!("{f}.motion.times"), "must be strictly increasing");
            }
            Motion::Waypoints(
                times
                    .iter()
                    .zip(offsets)
                    .map(|(t, o)| (*t, v3(o)))
                    .collect(),
            )
        }
        MotionSpec::Periodic {
            amplitude,
            period,
            phase,
        } => {
            p.positive(&format!("{f}.motion.period"), *period);
            Motion::Periodic {
                amplitude: v3(amplitude),
                period: *period,
                phase: *phase,
            }
        }
    }
}

pub(super) fn build_obstacles(
    s: &Scenario,
    vehicle: &Vehicle,
    beta_o: Vec<f64>,
    p: &mut Problems,
) -> Option<(Vec<Obstacle>, ObstacleBarrier)> {
    let before = p.0.len();
    let mut obstacles = Vec::new();
    for (k, o) in s.obstacles.iter().enumerate() {
        let f = format!("obstacles[{k}] ({:?})", o.name);
        if s.obstacles[..k].iter().any(|x| x.name == o.name) {
            p.push(
                &f,
                "has the name of an earlier obstacle; names must be unique",
            );
        }
        if let Some(other) = s
            .obstacles
            .iter()
            .find(|x| format!("{}_link", x.name) == o.name)
        {
            p.push(
                format!("{f}.name"),
                format!(
                    "would give the output column `obstacle_{}` that obstacle {:?} uses for its nearest link; choose another name",
                    o.name, other.name
                ),
            );
        }
        let shape = shape(&o.shape, &f, p);
        let motion = motion(&o.motion, &f, p);
        obstacles.push(Obstacle {
            name: o.name.clone(),
            shape,
            motion,
        });
    }
    let shape = LinkShape::from(s.barriers.link_shape);
    let nl = vehicle.links.len();
    let links: Vec<usize> = match &s.barriers.obstacle_links {
        None => (0..nl).collect(),
        Some(l) => {
            if let Some(bad) = l.iter().find(|j| **j == 0 || **j > nl) {
                p.push(
                    "barriers.obstacle_links",
                    format!("names link {bad}; links are 1..={nl}"),
                );
            }
            l.iter().map(|j| j.saturating_sub(1).min(nl - 1)).collect()
        }
    };
    let weights = s
        .obstacles
        .iter()
        .enumerate()
        .map(|(k, o)| {
            if !(o.weight >= 0.0 && o.weight.is_finite()) {
                p.push(
                    format!("obstacles[{k}] ({:?}).weight", o.name),
                    format!("= {} must be a finite number ≥ 0", o.weight),
                );
            }
            o.weight
        })
        .collect();
    if p.0.len() > before {
        return None;
    }
    let barrier = ObstacleBarrier {
        weights,
        beta_o,
        links,
        shape,
        radii: vehicle.links.iter().map(|l| l.radius).collect(),
    };
    Some((obstacles, barrier))
}

/// The smallest link–obstacle clearance (m) at configuration `q` and time `t` (∞ without
/// obstacles or monitored links).
pub fn least_obstacle_clearance(
    w: &BarrierWeights,
    obstacles: &[Obstacle],
    q: &[f64],
    t: f64,
) -> f64 {
    let ob = &w.model.obstacles;
    if obstacles.is_empty() || ob.links.is_empty() {
        return f64::INFINITY;
    }
    let mut pose = w.model.chain.new_pose();
    w.model.chain.pose_into(q, &mut pose);
    let ctx = WorldContext {
        t,
        ..WorldContext::new(obstacles.iter().map(|o| o.at(t)).collect())
    };
    let mut c = vec![0.0; obstacles.len() * ob.links.len()];
    ob.clearances(&w.model.chain, &pose, &ctx, &mut c);
    c.into_iter().fold(f64::INFINITY, f64::min)
}

pub(crate) fn obstacle_problem(
    w: &BarrierWeights,
    obstacles: &[Obstacle],
    q: &[f64],
    t: f64,
) -> Option<String> {
    let ob = &w.model.obstacles;
    if obstacles.is_empty() || ob.links.is_empty() {
        return None;
    }
    let mut pose = w.model.chain.new_pose();
    w.model.chain.pose_into(q, &mut pose);
    let ctx = WorldContext {
        t,
        ..WorldContext::new(obstacles.iter().map(|o| o.at(t)).collect())
    };
    let mut c = vec![0.0; obstacles.len() * ob.links.len()];
    ob.clearances(&w.model.chain, &pose, &ctx, &mut c);
    let k = c.iter().position(|v| !(*v > 0.0))?;
    let (o, l) = (k / ob.links.len(), ob.links[k % ob.links.len()]);
    Some(format!(
        "puts link {} inside obstacle {:?} at t = {t} s (clearance {:.4} m, base at the origin)",
        l + 1,
        obstacles[o].name,
        c[k]
    ))
}

/// Describes the barrier state of a configuration: `None` if admissible.
pub(crate) fn configuration_problem(
    w: &BarrierWeights,
    q: &[f64],
    limit: &[f64],
    strict_limit: bool,
) -> Option<String> {
    for i in 0..q.len() {
        let bad = if strict_limit {
            q[i].abs() >= limit[i]
        } else {
            q[i].abs() > limit[i] * (1.0 + 1e-12)
        };
        if bad || !q[i].is_finite() {
            return Some(format!(
                "joint {} is at {:.6} rad, outside the limit ±{:.6} rad",
                i + 1,
                q[i],
                limit[i]
            ));
        }
    }
    let mut pose = w.model.chain.new_pose();
    w.model.chain.pose_into(q, &mut pose);
    let mut margins = vec![0.0; w.model.collision.pairs().len()];
    w.model.collision.margins(&pose, &mut margins);
    let mut clear = vec![0.0; margins.len()];
    w.model.collision.clearances(&pose, &mut clear);
    for (k, m) in margins.iter().enumerate() {
        if !(*m > 0.0) {
            let pr = w.model.collision.pairs()[k];
            return Some(format!(
                "puts links {} and {} in collision: their cores are {:.4} m apart, less than the {:.4} m the two link shapes need (clearance {:.4} m)",
                pr.i + 1,
                pr.j + 1,
                clear[k] + w.model.collision.radius_sq()[k].sqrt(),
                w.model.collision.radius_sq()[k].sqrt(),
                clear[k]
            ));
        }
    }
    None
}
