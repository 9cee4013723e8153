//! One obstacle's estimate at a time, and the inflation of its radius that covers the estimate's
//! errors (position and velocity, at the confidence asked).

use nalgebra::{Matrix3, Matrix6};

/// One obstacle's estimate at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The time it refers to (s).
    pub time: f64,
    /// Position of the centre, world (m).
    pub position: [f64; 3],
    /// Velocity, world (m/s).
    pub velocity: [f64; 3],
    /// Covariance of `(p, v)`, rows and columns in that order.
    pub covariance: Matrix6<f64>,
}

impl Estimate {
    /// `k·√λ_max(P_pp)`: every position within the `k`-σ ellipsoid of the estimate is within this
    /// distance (m) of [`Estimate::position`].
    pub fn position_bound(&self, k_sigma: f64) -> f64 {
        k_sigma * lambda_max(&self.covariance.fixed_view::<3, 3>(0, 0).into_owned()).sqrt()
    }

    /// `k·√λ_max(P_vv)`, the same for the velocity (m/s).
    pub fn velocity_bound(&self, k_sigma: f64) -> f64 {
        k_sigma * lambda_max(&self.covariance.fixed_view::<3, 3>(3, 3).into_owned()).sqrt()
    }
}

/// The radius a tracked obstacle is inflated by for the safety filter
/// ([`Estimate::inflation`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inflation {
    /// The bound, within the cap (m): the `k`-σ guarantee holds.
    Bound(f64),
    /// The bound exceeds the cap (a young or stale track): the cap is used, and the true
    /// obstacle may lie beyond the inflated shape.
    Capped {
        /// The bound the covariance asks for (m).
        wanted: f64,
        /// What is used (m).
        cap: f64,
    },
}

impl Inflation {
    /// The radius added (m).
    pub fn radius(self) -> f64 {
        match self {
            Inflation::Bound(r) => r,
            Inflation::Capped { cap, .. } => cap,
        }
    }
}

impl Estimate {
    /// The inflation of the obstacle's radius that covers both errors of the estimate, at most
    /// `cap` (m):
    ///
    /// ```text
    /// ρ = k·√λ_max(P_pp) + T_v · k·√λ_max(P_vv),   T_v = (α₁ + α₂)/(α₁ α₂),
    /// ```
    ///
    /// `velocity_horizon = T_v` of the safety filter's rows `ḧ + (α₁+α₂)ḣ + α₁α₂h ≥ 0`. The
    /// first term holds every centre of the `k`-σ position ellipsoid inside the inflated shape.
    /// The second is the velocity's: with the true velocity `v̂ + δ`, `‖δ‖ ≤ δ̄ = k√λ_max(P_vv)`
    /// over the `k`-σ ellipsoid, a row's `ḣ = n·(ṗ − v_o)` is at worst `ḣ − δ̄` (δ along the
    /// normal `n`, which leaves the turning term `‖Π ṙ‖²/d` unchanged), i.e. the row is lower
    /// by `(α₁+α₂)δ̄`; a radius larger by `ρ_v` lowers `h` by `ρ_v` and nothing else (the centre
    /// distance `d` is unchanged), so the row by `α₁α₂ρ_v`: `ρ_v = T_v δ̄` is the row
    /// worst-cased over the normal velocity error. (Its steady state is the issue's
    /// `h = −(α₁+α₂)/(α₁α₂)·V` of a filter that takes a moving obstacle for a static one.)
    /// The tangential part of `δ`, which lowers the turning term, is the rows' to cover: the
    /// same `δ̄` handed to the filter as [`crate::ObstacleState::velocity_error`] lowers each
    /// row's turning term by its worst case (`margins/obstacle.rs`).
    ///
    /// ```
    /// use aiauv_control::tracker::{Inflation, Tracker, TrackerConfig};
    /// let mut t = Tracker::new(TrackerConfig { sigma: 0.01, initial_speed_sigma: 0.1, ..TrackerConfig::default() }).unwrap();
    /// t.update(0, 0.0, [0.0; 3]).unwrap();
    /// let e = t.posterior(0).unwrap();
    /// // A started track: σ_p = 0.01 m, σ_v = 0.1 m/s; α = (5, 5): T_v = 0.4 s.
    /// let want = 3.0 * 0.01 + 0.4 * 3.0 * 0.1;
    /// assert!((e.inflation(3.0, 0.4, 1.0).radius() - want).abs() < 1e-15);
    /// assert_eq!(e.inflation(3.0, 0.4, 0.1), Inflation::Capped { wanted: e.inflation(3.0, 0.4, 1.0).radius(), cap: 0.1 });
    /// ```
    pub fn inflation(&self, k_sigma: f64, velocity_horizon: f64, cap: f64) -> Inflation {
        let wanted = self.position_bound(k_sigma) + velocity_horizon * self.velocity_bound(k_sigma);
        if !(wanted <= cap) {
            Inflation::Capped { wanted, cap }
        } else {
            Inflation::Bound(wanted)
        }
    }
}

/// The largest eigenvalue of a symmetric 3×3 (clamped at 0 against round-off).
fn lambda_max(m: &Matrix3<f64>) -> f64 {
    let s = m.symmetric_eigenvalues();
    s.max().max(0.0)
}
