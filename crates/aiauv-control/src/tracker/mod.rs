//! A bank of constant-velocity Kalman filters, one per obstacle: what the controller knows of the
//! obstacles it sees rather than is told.
//!
//! Each obstacle `j` has the state `x = (p, v) ∈ ℝ⁶` (world position and velocity of its centre)
//! and the discrete white-noise-acceleration model (Bar-Shalom, Li & Kirubarajan, *Estimation with
//! Applications to Tracking and Navigation*, 2001, §6.2.2), over a step `Δ = t' − t`:
//!
//! ```text
//! x(t') = F x(t) + w,   F = [[I, Δ I], [0, I]],
//! w ~ N(0, Q),          Q = q [[Δ³/3 I, Δ²/2 I], [Δ²/2 I, Δ I]],
//! ```
//!
//! `q` the power spectral density of the white acceleration (m²/s³). A detection measures the
//! position, `z = H x + n`, `H = [I 0]`, `n ~ N(0, σ² I)`.
//!
//! The bank keeps, per obstacle, the posterior at the stamp of its last detection. A read-out
//! ([`Tracker::predict`]) extrapolates it to any later time without changing it, so a detection
//! that arrives late — stamped at its measurement time, before the controller's present — is
//! fused exactly as if it had arrived on time, provided nothing newer was fused in between. A
//! detection older than the posterior is refused ([`TrackRefusal::OutOfOrder`]).
//!
//! A track starts at its first detection: position from it (variance σ²), velocity 0 with the
//! prior variance `σ_v0²` of [`TrackerConfig::initial_speed_sigma`] (by default 1 m/s: a large
//! prior against the few-cm/s obstacles of the scenes, so the first estimates follow the
//! detections).
//!
//! For the safety filter, [`Estimate::position_bound`] is `k·√λ_max(P_pp)`, the radius of the
//! smallest ball that holds the `k`-σ ellipsoid of the position error; likewise
//! [`Estimate::velocity_bound`] for the velocity.
//!
//! The bank is sized once ([`TrackerConfig::capacity`]); [`Tracker::update`] and
//! [`Tracker::predict`] allocate nothing.
//!
//! ```
//! use aiauv_control::tracker::{Tracker, TrackerConfig, UpdateOutcome};
//! let mut t = Tracker::new(TrackerConfig { capacity: 2, sigma: 0.01, q: 1e-4, ..TrackerConfig::default() }).unwrap();
//! assert_eq!(t.update(0, 0.0, [1.0, 0.0, 0.0]), Ok(UpdateOutcome::Started));
//! let e = t.predict(0, 0.5).unwrap();
//! // Velocity 0 at the start: the prediction stays put and its position variance grows by
//! // Δ² σ_v0² + q Δ³/3 on each axis.
//! assert_eq!(e.position, [1.0, 0.0, 0.0]);
//! let var = 0.01_f64.powi(2) + 0.25 * 1.0 + 1e-4 * 0.125 / 3.0;
//! assert!((e.covariance[(0, 0)] - var).abs() < 1e-15);
//! assert!((e.position_bound(3.0) - 3.0 * var.sqrt()).abs() < 1e-12);
//! ```

use nalgebra::{Matrix3, Matrix3x6, Matrix6, Matrix6x3, Vector3, Vector6};

use crate::ControlError;

mod estimate;

pub use estimate::{Estimate, Inflation};

/// The settings of a [`Tracker`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerConfig {
    /// How many obstacles it can track (slots `0..capacity`), ≥ 1.
    pub capacity: usize,
    /// Standard deviation σ of a detection's position, per axis (m), > 0.
    pub sigma: f64,
    /// Power spectral density q of the white acceleration (m²/s³), > 0.
    pub q: f64,
    /// Prior standard deviation σ_v0 of the velocity at a track's start, per axis (m/s), > 0.
    pub initial_speed_sigma: f64,
}

impl Default for TrackerConfig {
    /// One slot, σ = 0.01 m, q = 1e-4 m²/s³ (an obstacle's speed wanders by about
    /// √(q·1 s) = 1 cm/s a second), σ_v0 = 1 m/s.
    fn default() -> Self {
        Self {
            capacity: 1,
            sigma: 0.01,
            q: 1e-4,
            initial_speed_sigma: 1.0,
        }
    }
}

impl TrackerConfig {
    /// Checks every setting, naming the first that is out of range.
    pub fn validate(&self) -> Result<(), ControlError> {
        if self.capacity == 0 {
            return Err(ControlError::BadSetting {
                field: "tracker.capacity",
                value: 0.0,
                valid: "at least 1 obstacle slot",
            });
        }
        for (field, value, valid) in [
            (
                "tracker.sigma",
                self.sigma,
                "a finite position noise > 0 (m)",
            ),
            (
                "tracker.q",
                self.q,
                "a finite acceleration spectral density > 0 (m²/s³)",
            ),
            (
                "tracker.initial_speed_sigma",
                self.initial_speed_sigma,
                "a finite prior speed deviation > 0 (m/s)",
            ),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ControlError::BadSetting {
                    field,
                    value,
                    valid,
                });
            }
        }
        Ok(())
    }
}

/// What a fused detection did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UpdateOutcome {
    /// The slot was empty: a track started at the detection.
    Started,
    /// The track was predicted to the stamp and corrected.
    Corrected {
        /// The normalised innovation squared `νᵀ S⁻¹ ν` (χ² with 3 degrees of freedom when the
        /// model holds).
        nis: f64,
    },
}

/// Why a detection or a read-out was refused (the bank is unchanged).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum TrackRefusal {
    /// No such slot.
    #[error("obstacle slot {id} does not exist: the tracker has {capacity} slots")]
    NoSlot {
        /// The slot asked for.
        id: usize,
        /// Slots there are.
        capacity: usize,
    },
    /// The slot holds no track yet (no detection fused).
    #[error("obstacle slot {id} has no track yet")]
    Empty {
        /// The slot.
        id: usize,
    },
    /// The time asked for is before the track's posterior.
    #[error(
        "time {stamp} s is before obstacle {id}'s estimate at {estimate_time} s: an out-of-order detection or a read-out into the past"
    )]
    OutOfOrder {
        /// The slot.
        id: usize,
        /// The time given.
        stamp: f64,
        /// The time of the track's posterior.
        estimate_time: f64,
    },
    /// A stamp or a measured position is NaN or infinite.
    #[error("a detection of obstacle {id} is not finite (stamp {stamp} s)")]
    NonFinite {
        /// The slot.
        id: usize,
        /// The stamp given.
        stamp: f64,
    },
}

#[derive(Debug, Clone, Copy)]
struct Track {
    time: f64,
    x: Vector6<f64>,
    p: Matrix6<f64>,
}

/// The filter bank (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct Tracker {
    config: TrackerConfig,
    slots: Vec<Option<Track>>,
}

impl Tracker {
    /// A bank of `config.capacity` empty slots.
    pub fn new(config: TrackerConfig) -> Result<Self, ControlError> {
        config.validate()?;
        Ok(Self {
            config,
            slots: vec![None; config.capacity],
        })
    }

    /// Its settings.
    pub fn config(&self) -> &TrackerConfig {
        &self.config
    }

    /// How many slots it has.
    pub fn capacity(&self) -> usize {
        self.slots.len()
    }

    /// Whether slot `id` holds a track.
    pub fn is_tracked(&self, id: usize) -> bool {
        matches!(self.slots.get(id), Some(Some(_)))
    }

    /// Empties slot `id` (the obstacle is forgotten; its next detection starts a new track).
    pub fn drop_track(&mut self, id: usize) {
        if let Some(s) = self.slots.get_mut(id) {
            *s = None;
        }
    }

    /// The posterior of slot `id` at the stamp of its last detection.
    pub fn posterior(&self, id: usize) -> Result<Estimate, TrackRefusal> {
        let tr = self.track(id)?;
        Ok(estimate(tr.time, &tr.x, &tr.p))
    }

    /// The estimate of slot `id` extrapolated to time `t` (≥ its last detection's stamp) by the
    /// model; the bank is unchanged.
    pub fn predict(&self, id: usize, t: f64) -> Result<Estimate, TrackRefusal> {
        let tr = self.track(id)?;
        if !t.is_finite() {
            return Err(TrackRefusal::NonFinite { id, stamp: t });
        }
        if t < tr.time {
            return Err(TrackRefusal::OutOfOrder {
                id,
                stamp: t,
                estimate_time: tr.time,
            });
        }
        let (x, p) = self.propagate(tr, t - tr.time);
        Ok(estimate(t, &x, &p))
    }

    /// Fuses a detection of obstacle `id` at position `z` (world, m) measured at time `stamp`
    /// (s): the track is predicted to the stamp and corrected (Joseph form, so the covariance
    /// stays symmetric positive definite), or started if the slot is empty.
    pub fn update(
        &mut self,
        id: usize,
        stamp: f64,
        z: [f64; 3],
    ) -> Result<UpdateOutcome, TrackRefusal> {
        let capacity = self.slots.len();
        if id >= capacity {
            return Err(TrackRefusal::NoSlot { id, capacity });
        }
        if !(stamp.is_finite() && z.iter().all(|v| v.is_finite())) {
            return Err(TrackRefusal::NonFinite { id, stamp });
        }
        let z = Vector3::from(z);
        let r = self.config.sigma * self.config.sigma;
        let Some(tr) = self.slots[id] else {
            let sv = self.config.initial_speed_sigma;
            let mut p = Matrix6::zeros();
            for i in 0..3 {
                p[(i, i)] = r;
                p[(i + 3, i + 3)] = sv * sv;
            }
            let mut x = Vector6::zeros();
            x.fixed_rows_mut::<3>(0).copy_from(&z);
            self.slots[id] = Some(Track { time: stamp, x, p });
            return Ok(UpdateOutcome::Started);
        };
        if stamp < tr.time {
            return Err(TrackRefusal::OutOfOrder {
                id,
                stamp,
                estimate_time: tr.time,
            });
        }
        let (x, p) = self.propagate(&tr, stamp - tr.time);
        // H = [I 0]: S = P_pp + R, K = P Hᵀ S⁻¹ = P[:, 0..3] S⁻¹.
        let nu = z - x.fixed_rows::<3>(0);
        let s = p.fixed_view::<3, 3>(0, 0) + Matrix3::identity() * r;
        let Some(chol) = s.cholesky() else {
            // S ⪰ R ≻ 0 in exact arithmetic; a covariance this broken is refused as non-finite.
            return Err(TrackRefusal::NonFinite { id, stamp });
        };
        let s_inv_nu = chol.solve(&nu);
        let nis = nu.dot(&s_inv_nu);
        let ph: Matrix6x3<f64> = p.fixed_view::<6, 3>(0, 0).into_owned();
        let k: Matrix6x3<f64> = chol.solve(&ph.transpose()).transpose();
        let x = x + k * nu;
        let mut h = Matrix3x6::zeros();
        h.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
        let ikh = Matrix6::identity() - k * h;
        let mut p = ikh * p * ikh.transpose() + k * k.transpose() * r;
        symmetrise(&mut p);
        self.slots[id] = Some(Track { time: stamp, x, p });
        Ok(UpdateOutcome::Corrected { nis })
    }

    fn track(&self, id: usize) -> Result<&Track, TrackRefusal> {
        match self.slots.get(id) {
            None => Err(TrackRefusal::NoSlot {
                id,
                capacity: self.slots.len(),
            }),
            Some(None) => Err(TrackRefusal::Empty { id }),
            Some(Some(t)) => Ok(t),
        }
    }

    /// `(F x, F P Fᵀ + Q)` over `dt ≥ 0`.
    fn propagate(&self, tr: &Track, dt: f64) -> (Vector6<f64>, Matrix6<f64>) {
        if dt == 0.0 {
            return (tr.x, tr.p);
        }
        let mut f = Matrix6::identity();
        let mut qm = Matrix6::zeros();
        let q = self.config.q;
        for i in 0..3 {
            f[(i, i + 3)] = dt;
            qm[(i, i)] = q * dt * dt * dt / 3.0;
            qm[(i, i + 3)] = q * dt * dt / 2.0;
            qm[(i + 3, i)] = q * dt * dt / 2.0;
            qm[(i + 3, i + 3)] = q * dt;
        }
        let x = f * tr.x;
        let mut p = f * tr.p * f.transpose() + qm;
        symmetrise(&mut p);
        (x, p)
    }
}

fn symmetrise(p: &mut Matrix6<f64>) {
    for i in 0..6 {
        for j in 0..i {
            let m = 0.5 * (p[(i, j)] + p[(j, i)]);
            p[(i, j)] = m;
            p[(j, i)] = m;
        }
    }
}

fn estimate(time: f64, x: &Vector6<f64>, p: &Matrix6<f64>) -> Estimate {
    Estimate {
        time,
        position: [x[0], x[1], x[2]],
        velocity: [x[3], x[4], x[5]],
        covariance: *p,
    }
}
