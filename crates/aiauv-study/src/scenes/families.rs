//! The scene families of [`SceneFamily`]: each a documented distribution of obstacles for a
//! template, drawn from one [`Stream`]. The families other than `default` are the scenes that
//! break safety filters: fast balls, close starts, squeezes, a seabed grazing the sweep, motions
//! whose acceleration the filter is not told, clutter.

use super::shapes::{ball, crossing, obstacle, pipe, velocity};
use super::{Stream, arr};
use aiauv_sim::{MotionSpec, ObstacleSpec, Scenario, ShapeSpec};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A family of random scenes (`aiauv compare --family`). Every family keeps the start clear by
/// at least [`super::START_CLEARANCE`] and the goal clear (a draw that is not is drawn again).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum SceneFamily {
    /// One or two static obstacles (balls of radius 0.04–0.1 m or pipes of radius 0.03–0.06 m,
    /// 0.4–0.8 m long) 0.1–0.3 m from points the links sweep, with probability 2/3 a ball
    /// (radius 0.05–0.08 m) at 0.05–0.25 m/s crossing a swept point at 2–8 s, and with
    /// probability 1/2 a seabed 0.15–0.35 m below the lowest link centre of the sweep.
    Default,
    /// One ball (radius 0.05–0.08 m) at 0.5–2 m/s in a uniform direction, aimed at a swept link
    /// centre, which it reaches at 0.5–5 s.
    Fast,
    /// One ball (radius 0.04–0.08 m) whose surface starts 0.03–0.05 m from a link at t = 0,
    /// moving at 0.05–0.2 m/s towards that link's centre.
    Close,
    /// Two balls (radius 0.05–0.08 m) on opposite sides of a swept link centre along an axis of
    /// uniform heading and flattened pitch, both moving towards it at 0.05–0.2 m/s and reaching
    /// it 1–5 s in (the two arrivals at most 0.5 s apart).
    Squeeze,
    /// A seabed whose clearance to the straight joint-space sweep from start to goal is
    /// 0–0.05 m (0.03 m or more at the start), and a crossing ball as in `default`.
    Seabed,
    /// One ball (radius 0.05–0.08 m) whose motion has an acceleration the filter is not told:
    /// with probability 1/2 a periodic motion (amplitude 0.1–0.3 m along a uniform direction,
    /// period 2–6 s, uniform phase) about a point 0.1–0.2 m from a swept link centre; otherwise
    /// five waypoints 1–2 s apart, 0.05–0.25 m from a swept link centre (velocity jumps at each).
    Accelerating,
    /// Five to ten static obstacles (balls of radius 0.03–0.08 m or pipes of radius
    /// 0.02–0.05 m, 0.2–0.5 m long) 0.08–0.3 m from swept points.
    Clutter,
}

impl SceneFamily {
    /// Every family, in table order.
    pub const ALL: [SceneFamily; 7] = [
        SceneFamily::Default,
        SceneFamily::Fast,
        SceneFamily::Close,
        SceneFamily::Squeeze,
        SceneFamily::Seabed,
        SceneFamily::Accelerating,
        SceneFamily::Clutter,
    ];

    /// Its name (`--family NAME`).
    pub fn name(self) -> &'static str {
        match self {
            SceneFamily::Default => "default",
            SceneFamily::Fast => "fast",
            SceneFamily::Close => "close",
            SceneFamily::Squeeze => "squeeze",
            SceneFamily::Seabed => "seabed",
            SceneFamily::Accelerating => "accelerating",
            SceneFamily::Clutter => "clutter",
        }
    }

    /// The family of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The family's random numbers are a stream of their own: the default family keeps the
    /// seed as given (its scenes are those of earlier versions), the others mix their number
    /// into it, so that no two families share a scene.
    pub(super) fn salt(self) -> u64 {
        match self {
            SceneFamily::Default => 0,
            f => 0x9e37_79b9_7f4a_7c15_u64.wrapping_mul(1 + f as u64),
        }
    }
}

impl std::fmt::Display for SceneFamily {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for SceneFamily {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::from_name(s).ok_or_else(|| {
            let names: Vec<_> = Self::ALL.iter().map(|f| f.name()).collect();
            format!("no scene family {s:?}; families: {}", names.join(", "))
        })
    }
}

/// What a family's draw needs of the template: the link centres along the sweep and a way to
/// measure a shape's clearance from the arm.
pub(super) struct Sweep<'a> {
    /// Link centres at `k + 1` configurations from start to goal (base at the origin, level),
    /// `links` per configuration.
    pub points: &'a [Vector3<f64>],
    /// Links per configuration in `points`.
    pub links: usize,
    /// The clearance (m) of a static shape from the arm at configuration `s` of the sweep
    /// (`s` = 0 the start).
    pub clearance: &'a dyn Fn(&ShapeSpec, usize) -> f64,
    /// Configurations in the sweep.
    pub configurations: usize,
}

impl Sweep<'_> {
    fn pick(&self, r: &mut Stream) -> Vector3<f64> {
        self.points[(r.next() % self.points.len() as u64) as usize]
    }
    /// A link centre at the start configuration, and its link.
    fn pick_start(&self, r: &mut Stream) -> (Vector3<f64>, usize) {
        let l = (r.next() % self.links as u64) as usize;
        (self.points[l], l)
    }
}

/// One draw of `family`'s obstacles for `template`.
pub(super) fn draw(
    family: SceneFamily,
    template: &Scenario,
    sweep: &Sweep<'_>,
    r: &mut Stream,
) -> Scenario {
    let mut s = template.clone();
    s.obstacles = match family {
        SceneFamily::Default => default(sweep, r),
        SceneFamily::Fast => {
            let (speed, dir) = (r.uniform(0.5, 2.0), r.direction());
            let (t, radius) = (r.uniform(0.5, 5.0), r.uniform(0.05, 0.08));
            vec![crossing("ball", sweep.pick(r), dir, speed, t, radius)]
        }
        SceneFamily::Close => close(sweep, r),
        SceneFamily::Squeeze => squeeze(sweep, r),
        SceneFamily::Seabed => {
            let mut o = vec![seabed(sweep, r)];
            let (speed, dir) = (r.uniform(0.05, 0.25), r.direction());
            let (t, radius) = (r.uniform(2.0, 8.0), r.uniform(0.05, 0.08));
            o.push(crossing("ball", sweep.pick(r), dir, speed, t, radius));
            o
        }
        SceneFamily::Accelerating => vec![accelerating(sweep, r)],
        SceneFamily::Clutter => clutter(sweep, r),
    };
    s
}

/// Five to ten static obstacles, each drawn again (up to 50 times) while it is within
/// [`super::START_CLEARANCE`] of the arm at the start or the goal: with as many obstacles, a
/// scene redrawn whole would rarely be clear.
fn clutter(sweep: &Sweep<'_>, r: &mut Stream) -> Vec<ObstacleSpec> {
    let count = 5 + (r.next() % 6) as usize;
    let last = sweep.configurations - 1;
    let mut out = Vec::with_capacity(count);
    for k in 0..count {
        for _ in 0..50 {
            let anchor = sweep.pick(r) + r.direction() * r.uniform(0.08, 0.3);
            let shape = if r.next().is_multiple_of(2) {
                ball(anchor, r.uniform(0.03, 0.08))
            } else {
                pipe(r, anchor, [0.2, 0.5], [0.02, 0.05])
            };
            let clear = |s| (sweep.clearance)(&shape, s) >= super::START_CLEARANCE;
            if clear(0) && clear(last) {
                out.push(obstacle(
                    format!("static{}", k + 1),
                    shape,
                    MotionSpec::Static,
                ));
                break;
            }
        }
    }
    out
}

/// Today's distribution (see [`SceneFamily::Default`]); the order of the draws is that of
/// earlier versions, so a seed gives the scenes it gave.
fn default(sweep: &Sweep<'_>, r: &mut Stream) -> Vec<ObstacleSpec> {
    let mut out = Vec::new();
    let statics = 1 + (r.next() % 2) as usize;
    for k in 0..statics {
        let anchor = sweep.pick(r) + r.direction() * r.uniform(0.1, 0.3);
        let shape = if r.next().is_multiple_of(2) {
            ball(anchor, r.uniform(0.04, 0.1))
        } else {
            pipe(r, anchor, [0.4, 0.8], [0.03, 0.06])
        };
        out.push(obstacle(
            format!("static{}", k + 1),
            shape,
            MotionSpec::Static,
        ));
    }
    if !r.next().is_multiple_of(3) {
        let (speed, dir) = (r.uniform(0.05, 0.25), r.direction());
        let t = r.uniform(2.0, 8.0);
        let target = sweep.pick(r);
        out.push(crossing(
            "ball",
            target,
            dir,
            speed,
            t,
            r.uniform(0.05, 0.08),
        ));
    }
    if r.next().is_multiple_of(2) {
        let low = sweep
            .points
            .iter()
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min);
        out.push(obstacle(
            "seabed".into(),
            ShapeSpec::HalfSpace {
                point: [0.0, 0.0, low - r.uniform(0.15, 0.35)],
                normal: [0.0, 0.0, 1.0],
            },
            MotionSpec::Static,
        ));
    }
    out
}

/// The distance `d` along `dir` from `from` at which `shape(d)`'s clearance from the arm at
/// sweep configuration `s` is `target`, by bisection on [0, 2] m (the clearance grows with `d`
/// once the shape leaves the link; `None` if no such `d` is found).
fn place(
    sweep: &Sweep<'_>,
    s: usize,
    target: f64,
    shape: &dyn Fn(f64) -> ShapeSpec,
) -> Option<f64> {
    let c = |d: f64| (sweep.clearance)(&shape(d), s) - target;
    let (mut lo, mut hi) = (0.0, 2.0);
    if c(hi) < 0.0 {
        return None;
    }
    // From the link centre outwards: the first crossing of the target clearance.
    if c(lo) >= 0.0 {
        return None;
    }
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if c(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(hi)
}

fn close(sweep: &Sweep<'_>, r: &mut Stream) -> Vec<ObstacleSpec> {
    let (centre, _) = sweep.pick_start(r);
    let dir = r.direction();
    let radius = r.uniform(0.04, 0.08);
    let gap = r.uniform(super::START_CLEARANCE, 0.05);
    let speed = r.uniform(0.05, 0.2);
    let d = place(sweep, 0, gap, &|d| ball(centre + dir * d, radius)).unwrap_or(1.0);
    vec![obstacle(
        "ball".into(),
        ball(centre + dir * d, radius),
        velocity(-dir * speed),
    )]
}

fn squeeze(sweep: &Sweep<'_>, r: &mut Stream) -> Vec<ObstacleSpec> {
    let target = sweep.pick(r);
    let mut axis = r.direction();
    axis.z *= 0.3;
    let axis = axis.normalize();
    let t = r.uniform(1.0, 5.0);
    [1.0, -1.0]
        .into_iter()
        .enumerate()
        .map(|(k, side)| {
            let (speed, radius) = (r.uniform(0.05, 0.2), r.uniform(0.05, 0.08));
            let arrive = t + r.uniform(-0.5, 0.5);
            let start = target + axis * side * (speed * arrive);
            obstacle(
                format!("jaw{}", k + 1),
                ball(start, radius),
                velocity(-axis * side * speed),
            )
        })
        .collect()
}

/// A seabed at clearance 0–0.05 m from the sweep's lowest configuration.
fn seabed(sweep: &Sweep<'_>, r: &mut Stream) -> ObstacleSpec {
    let gap = r.uniform(0.0, 0.05);
    let plane = |z: f64| ShapeSpec::HalfSpace {
        point: [0.0, 0.0, z],
        normal: [0.0, 0.0, 1.0],
    };
    // The clearance of the plane at height z over the whole sweep is `lowest - z` for the
    // sweep's lowest surface point: measured at z = lowest centre, then shifted.
    let low = sweep
        .points
        .iter()
        .map(|p| p.z)
        .fold(f64::INFINITY, f64::min);
    let over_sweep = (0..sweep.configurations)
        .map(|s| (sweep.clearance)(&plane(low), s))
        .fold(f64::INFINITY, f64::min);
    let z = low + over_sweep - gap;
    obstacle("seabed".into(), plane(z), MotionSpec::Static)
}

fn accelerating(sweep: &Sweep<'_>, r: &mut Stream) -> ObstacleSpec {
    let target = sweep.pick(r);
    let radius = r.uniform(0.05, 0.08);
    if r.next().is_multiple_of(2) {
        let centre = target + r.direction() * r.uniform(0.1, 0.2);
        let amplitude = r.direction() * r.uniform(0.1, 0.3);
        obstacle(
            "ball".into(),
            ball(centre, radius),
            MotionSpec::Periodic {
                amplitude: arr(amplitude),
                period: r.uniform(2.0, 6.0),
                phase: r.uniform(0.0, std::f64::consts::TAU),
            },
        )
    } else {
        // Five waypoints about the target; the shape sits at the first one's offset from it.
        let base = target + r.direction() * r.uniform(0.3, 0.5);
        let mut times = Vec::with_capacity(5);
        let mut offsets = Vec::with_capacity(5);
        let mut t = 0.0;
        for _ in 0..5 {
            let p = target + r.direction() * r.uniform(0.05, 0.25);
            times.push(t);
            offsets.push(arr(p - base));
            t += r.uniform(1.0, 2.0);
        }
        obstacle(
            "ball".into(),
            ball(base, radius),
            MotionSpec::Waypoints { times, offsets },
        )
    }
}
