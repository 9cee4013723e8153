//! What the controller of a sampled-data run reads: the true state through joint encoders,
//! joint-rate sensors and an INS/DVL/USBL-like base source (`[hardware]`).
//!
//! At a call at `t` with the true `q`, `q̇`, base pose `(p, Q)` and twist `(v, ω)`:
//! - encoders: `q_m = r round((q + n_q) / r)` (`r` the resolution, none when 0), `n_q ~ N(0, σ_q²)`;
//! - joint rates: `q̇_m = q̇ + n_v` (a rate sensor) or `q̇_m = (q_m,k − q_m,k−1) / (t_k − t_k−1) + n_v`
//!   (differentiated encoders; 0 at the first call);
//! - base: sampled at its rate (at the first call at or after each of its ticks), each sample
//!   `p + n_p`, `Q ⊗ exp(n_θ / 2)` (a small rotation in base coordinates), `v + n_v`, `ω + n_ω`,
//!   delivered `base_latency` later (at the first call at or after that time); before the first
//!   delivery the controller holds the sample taken at t = 0 (the vehicle starts with a fix).
//!
//! The obstacles are handed over as they are. Every noise is drawn from its own ChaCha8 stream
//! (seed `seed`, streams 0 encoders, 1 joint rates, 2 base pose, 3 base twist): a rerun is
//! bit-identical whatever the thread count. [`Sensors::read`] allocates nothing.

use aiauv_control::Measurement;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;

/// The sensors' settings, validated (`[hardware]`).
#[derive(Debug, Clone, PartialEq)]
pub struct SensorConfig {
    /// Seed of the streams.
    pub seed: u64,
    /// Encoder resolution (rad, 0: none).
    pub encoder_resolution: f64,
    /// Encoder noise σ (rad).
    pub encoder_noise: f64,
    /// Joint rates from encoder differences instead of a rate sensor.
    pub differentiated: bool,
    /// Joint-rate noise σ (rad/s).
    pub joint_velocity_noise: f64,
    /// Base position noise σ (m).
    pub base_position_noise: f64,
    /// Base attitude noise σ (rad).
    pub base_attitude_noise: f64,
    /// Base linear velocity noise σ (m/s).
    pub base_velocity_noise: f64,
    /// Base angular velocity noise σ (rad/s).
    pub base_rate_noise: f64,
    /// Sample period (s) of the base source (none: every call).
    pub base_period: Option<f64>,
    /// Latency (s) of the base source.
    pub base_latency: f64,
}

impl SensorConfig {
    /// Exact, instantaneous measurements.
    pub fn ideal() -> Self {
        Self {
            seed: 0,
            encoder_resolution: 0.0,
            encoder_noise: 0.0,
            differentiated: false,
            joint_velocity_noise: 0.0,
            base_position_noise: 0.0,
            base_attitude_noise: 0.0,
            base_velocity_noise: 0.0,
            base_rate_noise: 0.0,
            base_period: None,
            base_latency: 0.0,
        }
    }

    /// Whether every reading is the truth at the call.
    pub fn is_ideal(&self) -> bool {
        *self
            == Self {
                seed: self.seed,
                ..Self::ideal()
            }
    }
}

/// One base sample: position, attitude `[w, x, y, z]`, twist `(v, ω)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct BaseSample {
    deliver: f64,
    p: [f64; 3],
    quat: [f64; 4],
    twist: [f64; 6],
}

/// The sensors of one run, their streams and what they last read.
#[derive(Debug, Clone)]
pub struct Sensors {
    cfg: SensorConfig,
    encoder: ChaCha8Rng,
    rate: ChaCha8Rng,
    pose: ChaCha8Rng,
    twist: ChaCha8Rng,
    q: Vec<f64>,
    qdot: Vec<f64>,
    q_prev: Vec<f64>,
    t_prev: Option<f64>,
    pending: VecDeque<BaseSample>,
    base: Option<BaseSample>,
    next_base: f64,
}

fn stream(seed: u64, k: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(k);
    r
}

/// A uniform draw in [0, 1) with 53 random bits.
pub(crate) fn unit<R: Rng>(r: &mut R) -> f64 {
    (r.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal draw (Box–Muller, the cosine branch).
pub(crate) fn standard_normal<R: Rng>(r: &mut R) -> f64 {
    let u1 = 1.0 - unit(r); // (0, 1]: the logarithm is finite
    let u2 = unit(r);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// `σ N(0, 1)`, nothing drawn when σ = 0.
fn noise(r: &mut ChaCha8Rng, sigma: f64) -> f64 {
    if sigma > 0.0 {
        sigma * standard_normal(r)
    } else {
        0.0
    }
}

impl Sensors {
    /// The sensors of a run with `n` joints and controller period `period`, over `t_end`.
    pub fn new(cfg: SensorConfig, n: usize, period: f64, t_end: f64) -> Self {
        // Samples in flight: at most one per call within the latency.
        let calls = (t_end / period).ceil() + 2.0;
        let in_flight = ((cfg.base_latency / period).ceil() + 2.0).min(calls) as usize;
        Self {
            encoder: stream(cfg.seed, 0),
            rate: stream(cfg.seed, 1),
            pose: stream(cfg.seed, 2),
            twist: stream(cfg.seed, 3),
            cfg,
            q: vec![0.0; n],
            qdot: vec![0.0; n],
            q_prev: vec![0.0; n],
            t_prev: None,
            pending: VecDeque::with_capacity(in_flight),
            base: None,
            next_base: 0.0,
        }
    }

    /// The settings.
    pub fn config(&self) -> &SensorConfig {
        &self.cfg
    }

    /// The measured joint angles and rates of the last [`Sensors::read`].
    pub fn joints(&self) -> (&[f64], &[f64]) {
        (&self.q, &self.qdot)
    }

    /// What the sensors give at a call at `t` where the truth is `truth`. Allocates nothing.
    pub fn read<'a>(&'a mut self, t: f64, truth: &Measurement<'a>) -> Measurement<'a> {
        let c = &self.cfg;
        let n = self.q.len();
        for i in 0..n {
            let mut q = truth.q[i] + noise(&mut self.encoder, c.encoder_noise);
            if c.encoder_resolution > 0.0 {
                q = c.encoder_resolution * (q / c.encoder_resolution).round();
            }
            self.q[i] = q;
        }
        for i in 0..n {
            let v = if c.differentiated {
                match self.t_prev {
                    Some(t0) if t > t0 => (self.q[i] - self.q_prev[i]) / (t - t0),
                    _ => 0.0,
                }
            } else {
                truth.qdot[i]
            };
            self.qdot[i] = v + noise(&mut self.rate, c.joint_velocity_noise);
        }
        self.q_prev.copy_from_slice(&self.q);
        self.t_prev = Some(t);
        self.base_reading(t, truth);
        let b = self.base.expect("the first call takes a base sample");
        Measurement {
            q: &self.q,
            qdot: &self.qdot,
            base_position: b.p,
            base_orientation: b.quat,
            base_twist: b.twist,
            obstacles: truth.obstacles,
        }
    }

    /// Samples the base when its tick is due and delivers what its latency lets through.
    fn base_reading(&mut self, t: f64, truth: &Measurement<'_>) {
        let c = &self.cfg;
        let slack = 1e-9 * t.abs().max(1.0);
        let due = match c.base_period {
            None => true,
            Some(dt) => {
                let due = t + slack >= self.next_base;
                self.next_base = super::ticks::advance(self.next_base, dt, t + slack);
                due
            }
        };
        if due {
            let mut s = BaseSample {
                deliver: t + c.base_latency,
                p: truth.base_position,
                quat: truth.base_orientation,
                twist: truth.base_twist,
            };
            for k in 0..3 {
                s.p[k] += noise(&mut self.pose, c.base_position_noise);
            }
            if c.base_attitude_noise > 0.0 {
                let th: [f64; 3] =
                    std::array::from_fn(|_| noise(&mut self.pose, c.base_attitude_noise));
                s.quat = perturb(&truth.base_orientation, th);
            }
            for k in 0..3 {
                s.twist[k] += noise(&mut self.twist, c.base_velocity_noise);
                s.twist[3 + k] += noise(&mut self.twist, c.base_rate_noise);
            }
            if self.base.is_none() {
                self.base = Some(s);
            }
            if c.base_latency > 0.0 {
                if self.pending.len() == self.pending.capacity() {
                    // Never at the capacity of `new` (one sample a call within the latency).
                    self.pending.pop_front();
                }
                self.pending.push_back(s);
            } else {
                self.base = Some(s);
            }
        }
        while let Some(s) = self.pending.front()
            && s.deliver <= t + slack
        {
            self.base = Some(*s);
            self.pending.pop_front();
        }
    }
}

/// `Q ⊗ exp(θ / 2)`: the attitude `Q` rotated by the small rotation `θ` (base coordinates),
/// normalised.
fn perturb(q: &[f64; 4], th: [f64; 3]) -> [f64; 4] {
    let a = (th[0] * th[0] + th[1] * th[1] + th[2] * th[2]).sqrt();
    let (s, w) = if a > 0.0 {
        ((0.5 * a).sin() / a, (0.5 * a).cos())
    } else {
        (0.5, 1.0)
    };
    let d = [w, s * th[0], s * th[1], s * th[2]];
    let r = [
        q[0] * d[0] - q[1] * d[1] - q[2] * d[2] - q[3] * d[3],
        q[0] * d[1] + q[1] * d[0] + q[2] * d[3] - q[3] * d[2],
        q[0] * d[2] - q[1] * d[3] + q[2] * d[0] + q[3] * d[1],
        q[0] * d[3] + q[1] * d[2] - q[2] * d[1] + q[3] * d[0],
    ];
    aiauv_model::quaternion::normalised(&r)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth<'a>(q: &'a [f64], qdot: &'a [f64], t: f64) -> Measurement<'a> {
        Measurement {
            base_position: [t, 0.0, 0.0],
            base_twist: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ..Measurement::joints(q, qdot)
        }
    }

    /// The noise has the stated standard deviation (its sample estimate within 3 standard
    /// errors, √(2/N) relative for N draws), zero mean within 3 σ/√N, and the encoder reading
    /// lies on its grid.
    #[test]
    fn noise_has_its_moments_and_the_encoder_its_grid() {
        let cfg = SensorConfig {
            encoder_noise: 1e-3,
            joint_velocity_noise: 2e-3,
            ..SensorConfig::ideal()
        };
        let (n, draws) = (4, 20_000);
        let mut s = Sensors::new(cfg, n, 1e-3, 100.0);
        let (q, qdot) = ([0.3; 4], [-0.2; 4]);
        let (mut m1, mut m2, mut v1, mut v2) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..draws / n {
            let tr = truth(&q, &qdot, k as f64 * 1e-3);
            let r = s.read(k as f64 * 1e-3, &tr);
            for i in 0..n {
                let (a, b) = (r.q[i] - 0.3, r.qdot[i] + 0.2);
                m1 += a;
                m2 += a * a;
                v1 += b;
                v2 += b * b;
            }
        }
        let nn = draws as f64;
        let se = 3.0 * (2.0 / nn).sqrt();
        for (mean, sq, sigma) in [(m1, m2, 1e-3), (v1, v2, 2e-3)] {
            let (mean, sd) = (mean / nn, (sq / nn - (mean / nn).powi(2)).sqrt());
            assert!(mean.abs() < 3.0 * sigma / nn.sqrt(), "{mean}");
            assert!((sd / sigma - 1.0).abs() < se, "{sd} against {sigma}");
        }
        let cfg = SensorConfig {
            encoder_resolution: 1e-3,
            ..SensorConfig::ideal()
        };
        let mut s = Sensors::new(cfg, 1, 1e-3, 1.0);
        for k in 0..100 {
            let q = [0.1234567 + 1.7e-5 * k as f64];
            let r = s.read(0.0, &truth(&q, &[0.0], 0.0));
            let counts = r.q[0] / 1e-3;
            assert!((counts - counts.round()).abs() < 1e-9);
            assert!((r.q[0] - q[0]).abs() <= 0.5e-3 + 1e-15);
        }
    }

    /// A base source at 10 Hz with 0.1 s latency, read at 100 Hz: the reading at `t` is the
    /// sample of the last tick at or before `t − 0.1` (the truth's position is `t`), the t = 0
    /// sample before that; differentiated encoders give the slope of a ramp exactly.
    #[test]
    fn base_latency_and_rate_and_differentiated_rates() {
        let cfg = SensorConfig {
            base_period: Some(0.1),
            base_latency: 0.1,
            differentiated: true,
            ..SensorConfig::ideal()
        };
        let mut s = Sensors::new(cfg, 1, 0.01, 1.0);
        for k in 0..100 {
            let t = k as f64 * 0.01;
            let q = [2.0 * t];
            let r = s.read(t, &truth(&q, &[0.0], t));
            let expected = if t < 0.1 - 1e-9 {
                0.0
            } else {
                ((t - 0.1 + 1e-9) / 0.1).floor() * 0.1
            };
            assert!(
                (r.base_position[0] - expected).abs() < 1e-9,
                "t = {t}: {} against {expected}",
                r.base_position[0]
            );
            let slope = if k == 0 { 0.0 } else { 2.0 };
            assert!((r.qdot[0] - slope).abs() < 1e-9, "{}", r.qdot[0]);
        }
    }

    /// The attitude perturbation is the rotation by θ: `Q⁻¹ Q_m` has angle |θ| about θ.
    #[test]
    fn attitude_noise_rotates_by_theta() {
        let q = [0.9f64.cos(), 0.0, 0.9f64.sin(), 0.0];
        let th = [0.01, -0.02, 0.005];
        let r = perturb(&q, th);
        // Q⁻¹ R = [w, v]: v / sin(|θ|/2) = θ/|θ|.
        let qi = [q[0], -q[1], -q[2], -q[3]];
        let w = qi[0] * r[0] - qi[1] * r[1] - qi[2] * r[2] - qi[3] * r[3];
        let a = (th[0] * th[0] + th[1] * th[1] + th[2] * th[2]).sqrt();
        assert!((w - (0.5 * a).cos()).abs() < 1e-15);
    }
}
