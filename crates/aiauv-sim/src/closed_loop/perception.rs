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
//! capsule keeps its axis about its centre) with the radius inflated by
//! `ρ = k·√λ_max(P_pp) + T_v·k·√λ_max(P_vv)` ([`aiauv_control::Estimate::inflation`]), the
//! estimate predicted to the call, and the estimated velocity `v̂`: every centre within the
//! `k`-σ ellipsoid of the estimate lies inside the inflated shape, and the safety filter's rows
//! (`T_v = (α₁+α₂)/(α₁α₂)` of its contact `α`; 0 without a filter, whose barrier weights do not
//! use `v̂`) are worst-cased over the normal component of the `k`-σ velocity error.
//!
//! `ρ` is capped at `max_inflation`: a track's first estimates carry the prior σ_v0 (1 m/s by
//! default), and a latency stretches them — with 0.3 s of latency the first estimate reaches
//! the controller with σ_p ≈ σ_v0·0.3 s, and an uncapped ball grew by ~0.9 m around the arm, its
//! barrier rows violated at once and the filter drove joint 3 through its limit. A capped call
//! is counted ([`PerceptionStats`]): there the `k`-σ guarantee does not hold. With `warm_up`
//! the sonar has watched the scene for that long before t = 0 ([`Perception::prime`]): the
//! tracks start converged instead of appearing, late and wide, in the first tenths of a second
//! of the task. An obstacle not yet detected
//! is out of sight: handed 1 km above the base at rest (its barrier rows inactive). Other shapes
//! (half-spaces: the walls of a known map) are handed as they are.
//!
//! One ChaCha8 stream from `seed` draws, per obstacle and tick, the dropout and then the three
//! noise components (always all four, so a range or a dropout does not shift later draws): a
//! rerun is bit-identical. [`Perception::see`] allocates nothing.

use super::sensors::{standard_normal, unit};
use aiauv_control::tracker::{Inflation, Tracker, TrackerConfig};
use aiauv_control::{ControlError, ObstacleState};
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
    /// Radius inflation in standard deviations of the position (and velocity) estimate.
    pub k_sigma: f64,
    /// `T_v = (α₁+α₂)/(α₁α₂)` (s) of the safety filter's contact rows, 0 without a filter: the
    /// weight of the velocity bound in the inflation.
    pub velocity_horizon: f64,
    /// The largest inflation (m).
    pub max_inflation: f64,
    /// How long (s) the sonar has watched the scene before the run starts (0: it starts blind
    /// at t = 0).
    pub warm_up: f64,
}

/// What the perception did over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PerceptionStats {
    /// Detections fused.
    pub detections: usize,
    /// (call, obstacle) pairs whose inflation was capped.
    pub capped: usize,
    /// The last call at which an inflation was capped (s).
    pub last_capped_time: Option<f64>,
    /// The largest inflation asked for (m), capped or not.
    pub largest_wanted: f64,
    /// The largest inflation used (m).
    pub largest_used: f64,
}

#[derive(Debug, Clone, Copy)]
struct Detection {
    deliver: f64,
    stamp: f64,
    id: usize,
    z: [f64; 3],
}

/// The sonar and the tracker of one run.
#[derive(Debug)]
pub struct Perception {
    cfg: PerceptionConfig,
    rng: ChaCha8Rng,
    tracker: Tracker,
    pending: VecDeque<Detection>,
    next_tick: f64,
    stats: PerceptionStats,
    primed: bool,
}

/// A clone keeps the queue's capacity (a derived clone of a `VecDeque` holds only its length,
/// and a clone's sonar would then drop every detection, the queue being "full").
impl Clone for Perception {
    fn clone(&self) -> Self {
        let mut pending = VecDeque::with_capacity(self.pending.capacity());
        pending.extend(self.pending.iter().copied());
        Self {
            cfg: self.cfg.clone(),
            rng: self.rng.clone(),
            tracker: self.tracker.clone(),
            pending,
            next_tick: self.next_tick,
            stats: self.stats,
            primed: self.primed,
        }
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
            stats: PerceptionStats::default(),
            primed: false,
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
        self.stats.detections
    }

    /// What it did so far: detections, capped inflations.
    pub fn stats(&self) -> PerceptionStats {
        self.stats
    }

    /// Whether [`Perception::prime`] has run.
    pub fn primed(&self) -> bool {
        self.primed
    }

    /// Before the first call: the sonar's ticks over `[−warm_up, 0)`, the obstacles where
    /// `world` puts them then and the base held at `base` (a vehicle that watched the scene
    /// before it starts the task). Runs once; what the warm-up capped is not counted. Allocates
    /// nothing (`truth` and `seen` are the caller's buffers).
    pub fn prime(
        &mut self,
        world: &crate::World,
        base: [f64; 3],
        truth: &mut [ObstacleState],
        seen: &mut [ObstacleState],
    ) {
        if std::mem::replace(&mut self.primed, true) || self.cfg.warm_up <= 0.0 {
            return;
        }
        self.next_tick = -self.cfg.warm_up;
        let mut t = self.next_tick;
        while t < 0.0 {
            world.states(t, truth);
            self.see(t, truth, base, seen);
            t = self.next_tick;
        }
        self.stats = PerceptionStats {
            detections: self.stats.detections,
            ..PerceptionStats::default()
        };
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
        self.sample(t, truth, base);
        self.fuse(t);
        self.hand_over(t, truth, base, seen);
    }

    /// The sonar's tick, if one is due at `t`: a noisy detection of every obstacle in range
    /// and not dropped, queued for delivery after the latency.
    fn sample(&mut self, t: f64, truth: &[ObstacleState], base: Vector3<f64>) {
        if !(t >= self.next_tick) {
            return;
        }
        self.next_tick = super::ticks::advance(self.next_tick, self.cfg.period, t);
        let sigma = self.cfg.position_noise;
        for (id, o) in truth.iter().enumerate() {
            // What the sonar detects of an obstacle is its centre; a half-space (the seabed, a
            // wall) has none and is not tracked.
            let Some(c) = o.shape.centre() else { continue };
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

    /// The detections delivered by `t` fused into the tracker, in stamp order.
    fn fuse(&mut self, t: f64) {
        while let Some(d) = self.pending.front().copied() {
            if d.deliver > t {
                break;
            }
            self.pending.pop_front();
            // In stamp order, finite: never refused.
            if self.tracker.update(d.id, d.stamp, d.z).is_ok() {
                self.stats.detections += 1;
            }
        }
    }

    /// What the controller is handed at `t`: each tracked obstacle at its estimate, grown by the
    /// inflation, with its velocity and velocity-error bound (out of sight without a track);
    /// shapes the sonar cannot see handed over as they are.
    fn hand_over(
        &mut self,
        t: f64,
        truth: &[ObstacleState],
        base: Vector3<f64>,
        seen: &mut [ObstacleState],
    ) {
        for (id, (o, s)) in truth.iter().zip(seen.iter_mut()).enumerate() {
            // What the sonar detects of an obstacle is its centre; a half-space (the seabed, a
            // wall) has none and is not tracked.
            if o.shape.centre().is_none() {
                *s = *o;
                continue;
            }
            let (p, v, grow, dv) = match self.tracker.predict(id, t) {
                Ok(e) => {
                    let inf = e.inflation(
                        self.cfg.k_sigma,
                        self.cfg.velocity_horizon,
                        self.cfg.max_inflation,
                    );
                    let st = &mut self.stats;
                    if let Inflation::Capped { wanted, .. } = inf {
                        st.capped += 1;
                        st.last_capped_time = Some(t);
                        st.largest_wanted = st.largest_wanted.max(wanted);
                    } else {
                        st.largest_wanted = st.largest_wanted.max(inf.radius());
                    }
                    st.largest_used = st.largest_used.max(inf.radius());
                    (
                        Vector3::from(e.position),
                        Vector3::from(e.velocity),
                        inf.radius(),
                        velocity_error(&e, &self.cfg),
                    )
                }
                Err(_) => (
                    base + Vector3::new(0.0, 0.0, OUT_OF_SIGHT),
                    Vector3::zeros(),
                    0.0,
                    0.0,
                ),
            };
            s.velocity = v;
            s.velocity_error = dv;
            s.shape = o.shape.recentred(p, grow);
        }
    }
}

/// The bound on the estimate's velocity error the filter's rows cover in their turning term
/// ([`aiauv_control::ObstacleState::velocity_error`]): `k√λ_max(P_vv)`, the same `δ̄` whose
/// normal part the radius covers, held to `max_inflation / velocity_horizon` (the cap of the
/// radius, in velocity: a young track's prior is covered no further than by the radius).
fn velocity_error(e: &aiauv_control::Estimate, cfg: &PerceptionConfig) -> f64 {
    let bound = e.velocity_bound(cfg.k_sigma);
    if cfg.velocity_horizon > 0.0 {
        bound.min(cfg.max_inflation / cfg.velocity_horizon)
    } else {
        bound
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aiauv_model::geometry::Shape;

    fn config(period: f64, warm_up: f64) -> PerceptionConfig {
        PerceptionConfig {
            seed: 1,
            period,
            position_noise: 0.01,
            latency: 0.0,
            dropout: 0.0,
            range: f64::INFINITY,
            process_noise: 0.1,
            initial_speed_sigma: 1.0,
            k_sigma: 3.0,
            velocity_horizon: 0.4,
            max_inflation: 0.1,
            warm_up,
        }
    }

    /// A period negligible against the time, or below the spacing of floats there, moves the
    /// tick to just after the call: one detection per call, and the call returns (a sonar at
    /// 1e300 Hz counted its ticks one by one for ever).
    #[test]
    fn a_sonar_far_faster_than_its_calls_samples_once_per_call() {
        let ball = ObstacleState {
            shape: Shape::Sphere {
                centre: Vector3::new(1.0, 0.0, 0.0),
                radius: 0.1,
            },
            velocity: Vector3::zeros(),
            velocity_error: 0.0,
        };
        let mut seen = [ball];
        for (period, t0) in [(1e-300, 1.0), (1e-6, 1e12), (1e-9, 3.0)] {
            let mut p = Perception::new(config(period, 0.0), 1, 0.005).unwrap();
            for k in 0..4 {
                let t = t0 + 0.005 * k as f64;
                p.see(t, &[ball], [0.0; 3], &mut seen);
                assert!(
                    p.next_tick > t,
                    "period {period:e}: tick {} at {t}",
                    p.next_tick
                );
                assert_eq!(p.detections(), k + 1, "period {period:e}");
            }
        }
        // Within the count, the ticks are the running sum of the periods, as before.
        let mut p = Perception::new(config(0.1, 0.0), 1, 0.005).unwrap();
        p.see(0.35, &[ball], [0.0; 3], &mut seen);
        assert_eq!(p.next_tick, 0.1 + 0.1 + 0.1 + 0.1);
    }
}
