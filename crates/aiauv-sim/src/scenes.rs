//! A seeded generator of random obstacle scenes for a template scenario: static balls and pipes
//! placed in the volume the links sweep between the start and the goal, balls crossing it at
//! random speeds and directions, and sometimes a seabed below. Start and goal are always clear,
//! every obstacle at least [`START_CLEARANCE`] from the arm at t = 0 (a scene that is not is drawn
//! again).

use crate::spec::{MotionSpec, ObstacleSpec, Scenario, ShapeSpec};
use crate::{ScenarioError, prepare};
use aiauv_model::ChainPose;
use nalgebra::Vector3;
use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;

/// The random numbers of one scene: ChaCha8 seeded with the scene seed, on the stream of the
/// scene index. Streams of one seed are independent (not shifted copies of one sequence), so no
/// two scenes of a seed share an obstacle; a draw `prepare` refuses is followed by the next draw
/// of the same stream.
struct Stream(ChaCha8Rng);

impl Stream {
    fn new(seed: u64, index: u64) -> Self {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        r.set_stream(index);
        Self(r)
    }
    fn next(&mut self) -> u64 {
        self.0.next_u64()
    }
    /// Uniform on [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A uniform unit vector.
    fn direction(&mut self) -> Vector3<f64> {
        let z = self.uniform(-1.0, 1.0);
        let a = self.uniform(0.0, std::f64::consts::TAU);
        let r = (1.0 - z * z).sqrt();
        Vector3::new(r * a.cos(), r * a.sin(), z)
    }
}

/// The link centres (base at the origin, level) at `k` configurations between `q0` and `qd`.
fn swept_points(prep: &crate::Prepared, k: usize) -> Vec<Vector3<f64>> {
    let w = prep.weights();
    let mut pose: ChainPose = w.chain.new_pose();
    let q_d = prep.q_d0();
    let mut out = Vec::new();
    for s in 0..=k {
        let l = s as f64 / k as f64;
        let q: Vec<f64> = (0..prep.n)
            .map(|i| prep.q0[i] + l * (q_d[i] - prep.q0[i]))
            .collect();
        w.chain.pose_into(&q, &mut pose);
        out.extend(pose.centres.iter().copied());
    }
    out
}

fn arr(v: Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// One draw of obstacles for `template`.
fn draw(template: &Scenario, points: &[Vector3<f64>], r: &mut Stream) -> Scenario {
    let mut s = template.clone();
    s.obstacles.clear();
    let pick = |r: &mut Stream| points[(r.next() % points.len() as u64) as usize];
    let statics = 1 + (r.next() % 2) as usize;
    for k in 0..statics {
        let anchor = pick(r) + r.direction() * r.uniform(0.1, 0.3);
        let shape = if r.next() % 2 == 0 {
            ShapeSpec::Sphere {
                centre: arr(anchor),
                radius: r.uniform(0.04, 0.1),
            }
        } else {
            let mut d = r.direction();
            d.z *= 0.3;
            let half = d.normalize() * r.uniform(0.2, 0.4);
            ShapeSpec::Capsule {
                a: arr(anchor - half),
                b: arr(anchor + half),
                radius: r.uniform(0.03, 0.06),
            }
        };
        s.obstacles.push(ObstacleSpec {
            name: format!("static{}", k + 1),
            shape,
            motion: MotionSpec::Static,
            weight: 1.0,
        });
    }
    if r.next() % 3 != 0 {
        let (speed, dir) = (r.uniform(0.05, 0.25), r.direction());
        let t_cross = r.uniform(2.0, 8.0);
        let centre = pick(r) - dir * (speed * t_cross);
        s.obstacles.push(ObstacleSpec {
            name: "ball".into(),
            shape: ShapeSpec::Sphere {
                centre: arr(centre),
                radius: r.uniform(0.05, 0.08),
            },
            motion: MotionSpec::ConstantVelocity {
                velocity: arr(dir * speed),
            },
            weight: 1.0,
        });
    }
    if r.next() % 2 == 0 {
        let low = points.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        s.obstacles.push(ObstacleSpec {
            name: "seabed".into(),
            shape: ShapeSpec::HalfSpace {
                point: [0.0, 0.0, low - r.uniform(0.15, 0.35)],
                normal: [0.0, 0.0, 1.0],
            },
            motion: MotionSpec::Static,
            weight: 1.0,
        });
    }
    s
}

/// The least clearance (m) between the arm at `q(0)` and every obstacle at t = 0 of a scene: a
/// scene that starts inside a filter's margin cannot test whether the margin is kept (and one
/// that starts closer still is the business of a close-start family).
pub const START_CLEARANCE: f64 = 0.03;

fn start_clearance(p: &crate::Prepared) -> f64 {
    crate::prepare::world::least_obstacle_clearance(p.weights(), p.world.obstacles(), &p.q0, 0.0)
}

/// Scene `index` of the stream `seed` for `template`: the template with random obstacles, start
/// and goal clear of them (every obstacle at least [`START_CLEARANCE`] from the arm at t = 0). The same `(seed, index)` gives the same scene, whatever else is drawn.
///
/// # Errors
/// [`ScenarioError`] if the template is invalid, or no clear scene was found in 100 draws.
pub fn random_scene(template: &Scenario, seed: u64, index: u64) -> Result<Scenario, ScenarioError> {
    let prep = prepare(template)?;
    let points = swept_points(&prep, 8);
    let mut last = None;
    let mut r = Stream::new(seed, index);
    for _ in 0..100 {
        let mut s = draw(template, &points, &mut r);
        s.name = format!("{}-scene{index}", template.name);
        match prepare(&s) {
            Ok(p) if start_clearance(&p) >= START_CLEARANCE => return Ok(s),
            Ok(_) => {}
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or(ScenarioError::Parse("no scene drawn".into())))
}
