//! What the controller of a sampled-data run knows of the obstacles when it sees them
//! (`[perception]`) instead of being told.
//!
//! A sonar-like sensor on the base samples at its rate (at the first controller call at or after
//! each of its ticks, like the base source of [`super::Sensors`]): for every sphere or capsule
//! obstacle whose centre `c` is within `range` of the base origin, a detection `z = c + n`,
//! `n ~ N(0, σ² I)`, stamped at the call, lost with probability `dropout`, delivered `latency`
//! later (at the first call at or after that time). Delivered detections are fused by a
//! constant-velocity Kalman filter per obstacle ([`aiauv_control::tracker`]), at their stamps.
//!
//! The controller gets, for each tracked obstacle, its shape moved to the estimate `p̂` (a
//! capsule keeps its axis about its centre) with the radius inflated by `k·√λ_max(P_pp)`, the
//! estimate predicted to the call, and the estimated velocity `v̂`: every centre within the
//! `k`-σ ellipsoid of the estimate lies inside the inflated shape. An obstacle not yet detected
//! is out of sight: handed 1 km above the base at rest (its barrier rows inactive). Other shapes
//! (half-spaces: the walls of a known map) are handed as they are.
//!
//! One ChaCha8 stream from `seed` draws, per obstacle and tick, the dropout and then the three
//! noise components (always all four, so a range or a dropout does not shift later draws): a
//! rerun is bit-identical. [`Perception::see`] allocates nothing.

use super::sensors::{standard_normal, unit};
use aiauv_control::tracker::{Tracker, TrackerConfig};
use aiauv_control::{ControlError, ObstacleState};
use aiauv_model::geometry::Shape;
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;

/// How far above the base an obstacle not yet detected is handed (m).
const OUT_OF_SIGHT: f64 = 1e3;

/// The perception's settings, validated (`[perception]`).
#[derive(Debug, Clone, PartialEq)]
pub struct PerceptionConfig {
    /// Seed of the stream.
    pub seed: u64,
    /// Detection period (s).
    pub period: f64,
    /// Detection noise σ (m), > 0.
    pub position_noise: f64,
    /// Latency (s).
    pub latency: f64,
    /// Probability a detection is lost, in [0, 1).
    pub dropout: f64,
    /// Detection range (m; infinite: none).
    pub range: f64,
    /// The tracker's white-acceleration density q (m²/s³).
    pub process_noise: f64,
    /// The tracker's prior velocity σ (m/s).
    pub initial_speed_sigma: f64,
    /// Radius inflation in standard deviations of the position estimate.
    pub k_sigma: f64,
}

#[derive(Debug, Clone, Copy)]
struct Detection {
    deliver: f64,
    stamp: f64,
    id: usize,
    z: [f64; 3],
}

/// The sonar and the tracker of one run.
#[derive(Debug, Clone)]
pub struct Perception {
    cfg: PerceptionConfig,
    rng: ChaCha8Rng,
    tracker: Tracker,
    pending: VecDeque<Detection>,
    next_tick: f64,
    detections: usize,
}

/// The centre a detection measures: the sphere's centre, the capsule's midpoint.
fn centre(s: &Shape) -> Option<Vector3<f64>> {
    match s {
        Shape::Sphere { centre, .. } => Some(*centre),
        Shape::Capsule { a, b, .. } => Some((a + b) * 0.5),
        _ => None,
    }
}

impl Perception {
    /// The perception of `obstacles` obstacles for a controller called every `period` s.
    ///
    /// # Errors
    /// The tracker's settings ([`ControlError::BadSetting`]).
    pub fn new(cfg: PerceptionConfig, obstacles: usize, period: f64) -> Result<Self, ControlError> {
        let tracker = Tracker::new(TrackerConfig {
            capacity: obstacles.max(1),
            sigma: cfg.position_noise,
            q: cfg.process_noise,
            initial_speed_sigma: cfg.initial_speed_sigma,
        })?;
        // At most one sample per call and per tick: in flight, per obstacle, at most
        // latency / max(tick, call period) + 2.
        let per = (cfg.latency / cfg.period.max(period)).ceil() + 2.0;
        let in_flight = obstacles * per.min(1e6) as usize;
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        rng.set_stream(0);
        Ok(Self {
            cfg,
            rng,
            tracker,
            pending: VecDeque::with_capacity(in_flight),
            next_tick: 0.0,
            detections: 0,
        })
    }

    /// The settings.
    pub fn config(&self) -> &PerceptionConfig {
        &self.cfg
    }

    /// The tracker.
    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    /// Detections fused so far.
    pub fn detections(&self) -> usize {
        self.detections
    }

    /// At a call at `t`: samples the sonar if a tick is due (the true obstacles `truth`, the base
    /// origin at `base`), fuses what is delivered, and writes what the controller is handed into
    /// `seen` (as long as `truth`). Allocates nothing.
    pub fn see(
        &mut self,
        t: f64,
        truth: &[ObstacleState],
        base: [f64; 3],
        seen: &mut [ObstacleState],
    ) {
        let base = Vector3::from(base);
        if t >= self.next_tick {
            while self.next_tick <= t {
                self.next_tick += self.cfg.period;
            }
            let sigma = self.cfg.position_noise;
            for (id, o) in truth.iter().enumerate() {
                let Some(c) = centre(&o.shape) else { continue };
                let lost = unit(&mut self.rng) < self.cfg.dropout;
                let n = [
                    standard_normal(&mut self.rng),
                    standard_normal(&mut self.rng),
                    standard_normal(&mut self.rng),
                ];
                if lost || (c - base).norm() > self.cfg.range {
                    continue;
                }
                let z = [c.x + sigma * n[0], c.y + sigma * n[1], c.z + sigma * n[2]];
                if self.pending.len() < self.pending.capacity() {
                    self.pending.push_back(Detection {
                        deliver: t + self.cfg.latency,
                        stamp: t,
                        id,
                        z,
                    });
                }
            }
        }
        while let Some(d) = self.pending.front().copied() {
            if d.deliver > t {
                break;
            }
            self.pending.pop_front();
            // In stamp order, finite: never refused.
            if self.tracker.update(d.id, d.stamp, d.z).is_ok() {
                self.detections += 1;
            }
        }
        for (id, (o, s)) in truth.iter().zip(seen.iter_mut()).enumerate() {
            let Some(c) = centre(&o.shape) else {
                *s = *o;
                continue;
            };
            let (p, v, grow) = match self.tracker.predict(id, t) {
                Ok(e) => (
                    Vector3::from(e.position),
                    Vector3::from(e.velocity),
                    e.position_bound(self.cfg.k_sigma),
                ),
                Err(_) => (
                    base + Vector3::new(0.0, 0.0, OUT_OF_SIGHT),
                    Vector3::zeros(),
                    0.0,
                ),
            };
            let d = p - c;
            s.velocity = v;
            s.shape = match o.shape {
                Shape::Sphere { radius, .. } => Shape::Sphere {
                    centre: p,
                    radius: radius + grow,
                },
                Shape::Capsule { a, b, radius } => Shape::Capsule {
                    a: a + d,
                    b: b + d,
                    radius: radius + grow,
                },
                other => other,
            };
        }
    }
}
