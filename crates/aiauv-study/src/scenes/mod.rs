//! A seeded generator of random obstacle scenes for a template scenario, in families
//! ([`SceneFamily`]): by default static balls and pipes placed in the volume the links sweep
//! between the start and the goal, balls crossing it at random speeds and directions, and
//! sometimes a seabed below; the other families are the scenes that break safety filters. Start
//! and goal are always clear, every obstacle at least [`START_CLEARANCE`] from the arm at t = 0 (a
//! scene that is not is drawn again).

mod families;
mod shapes;

pub use families::SceneFamily;

use aiauv_model::ChainPose;
use aiauv_sim::{Scenario, ShapeSpec};
use aiauv_sim::{ScenarioError, prepare};
use nalgebra::Vector3;
use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;

/// The random numbers of one scene: ChaCha8 seeded with the scene seed, on the stream of the
/// scene index. Streams of one seed are independent (not shifted copies of one sequence), so no
/// two scenes of a seed share an obstacle; a draw `prepare` refuses is followed by the next draw
/// of the same stream.
struct Stream(ChaCha8Rng);

impl Stream {
    fn new(seed: u64, index: u64, family: SceneFamily) -> Self {
        let mut r = ChaCha8Rng::seed_from_u64(seed ^ family.salt());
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
fn swept_points(prep: &aiauv_sim::Prepared, k: usize) -> Vec<Vector3<f64>> {
    let w = prep.weights();
    let mut pose: ChainPose = w.model.chain.new_pose();
    let q_d = prep.q_d0();
    let mut out = Vec::new();
    for s in 0..=k {
        let l = s as f64 / k as f64;
        let q: Vec<f64> = (0..prep.n)
            .map(|i| prep.q0[i] + l * (q_d[i] - prep.q0[i]))
            .collect();
        w.model.chain.pose_into(&q, &mut pose);
        out.extend(pose.centres.iter().copied());
    }
    out
}

fn arr(v: Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The least clearance (m) between the arm at `q(0)` and every obstacle at t = 0 of a scene: a
/// scene that starts inside a filter's margin cannot test whether the margin is kept (the `close`
/// family starts between this and 0.05 m).
pub const START_CLEARANCE: f64 = 0.03;

fn start_clearance(p: &aiauv_sim::Prepared) -> f64 {
    aiauv_sim::least_obstacle_clearance(p.weights(), p.world.obstacles(), &p.q0, 0.0)
}

/// The least clearance (m) between the links and the obstacles of `scene` with the joints at `q`
/// at time `t` (base at the origin, level; ∞ without obstacles).
///
/// # Errors
/// [`ScenarioError`] if the scene is invalid, or `q` has not one value per joint.
pub fn least_clearance(scene: &Scenario, q: &[f64], t: f64) -> Result<f64, ScenarioError> {
    let p = prepare(scene)?;
    if q.len() != p.n {
        return Err(ScenarioError::Invalid(vec![aiauv_sim::FieldProblem {
            field: "q".into(),
            message: format!("has {} values; the vehicle has {} joints", q.len(), p.n),
        }]));
    }
    Ok(aiauv_sim::least_obstacle_clearance(
        p.weights(),
        p.world.obstacles(),
        q,
        t,
    ))
}

/// Scene `index` of the stream `seed` for `template` in the default family
/// ([`family_scene`] with [`SceneFamily::Default`]).
///
/// # Errors
/// As [`family_scene`].
pub fn random_scene(template: &Scenario, seed: u64, index: u64) -> Result<Scenario, ScenarioError> {
    family_scene(template, SceneFamily::Default, seed, index)
}

/// Scene `index` of the stream `seed` of `family` for `template`: the template with random
/// obstacles, start and goal clear of them (every obstacle at least [`START_CLEARANCE`] from the
/// arm at t = 0). The same `(family, seed, index)` gives the same scene, whatever else is drawn.
///
/// ```
/// use aiauv_study::compare::compare_template;
/// use aiauv_study::scenes::{SceneFamily, family_scene};
/// let t = compare_template();
/// let a = family_scene(&t, SceneFamily::Squeeze, 3, 0).unwrap();
/// assert_eq!(a, family_scene(&t, SceneFamily::Squeeze, 3, 0).unwrap());
/// assert_eq!(a.obstacles.len(), 2); // the two jaws
/// ```
///
/// # Errors
/// [`ScenarioError`] if the template is invalid, or no clear scene was found in 100 draws.
pub fn family_scene(
    template: &Scenario,
    family: SceneFamily,
    seed: u64,
    index: u64,
) -> Result<Scenario, ScenarioError> {
    const CONFIGURATIONS: usize = 9;
    let prep = prepare(template)?;
    let points = swept_points(&prep, CONFIGURATIONS - 1);
    let links = points.len() / CONFIGURATIONS;
    let q_d = prep.q_d0();
    let configuration = |s: usize| -> Vec<f64> {
        let l = s as f64 / (CONFIGURATIONS - 1) as f64;
        (0..prep.n)
            .map(|i| prep.q0[i] + l * (q_d[i] - prep.q0[i]))
            .collect()
    };
    let clearance = |shape: &ShapeSpec, s: usize| {
        aiauv_sim::least_obstacle_clearance(
            prep.weights(),
            &[shapes::static_obstacle(shape)],
            &configuration(s),
            0.0,
        )
    };
    let sweep = families::Sweep {
        points: &points,
        links,
        clearance: &clearance,
        configurations: CONFIGURATIONS,
    };
    let mut last = None;
    let mut r = Stream::new(seed, index, family);
    for _ in 0..100 {
        let mut s = families::draw(family, template, &sweep, &mut r);
        s.name = match family {
            SceneFamily::Default => format!("{}-scene{index}", template.name),
            f => format!("{}-{f}-scene{index}", template.name),
        };
        match prepare(&s) {
            Ok(p) if start_clearance(&p) >= START_CLEARANCE => return Ok(s),
            Ok(_) => {}
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or(ScenarioError::Parse("no scene drawn".into())))
}
