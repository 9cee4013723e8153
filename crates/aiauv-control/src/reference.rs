//! The joint reference `q_d(t)`, with `q̇_d(t)` and `q̈_d(t)`: a setpoint (the paper), rest-to-rest
//! waypoints, or a smooth periodic path (tracking, the paper's future work).
//!
//! The game controls the error `x = [q - q_d; q̇ - q̇_d]`; the virtual input is `u* + q̈_d`, so that
//! after the feedback linearisation `q̃̈ = u* + w` is again the double integrator (13).

use crate::ControlError;

/// A joint reference.
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// A constant `q_d` (the paper).
    Setpoint(Vec<f64>),
    /// Rest-to-rest minimum-jerk (quintic) segments between waypoints `points[k]` reached at
    /// `times[k]`: `q_d` is C², at rest at every waypoint, held at the first before `times[0]` and
    /// at the last after the final time.
    Waypoints {
        /// Strictly increasing times (s).
        times: Vec<f64>,
        /// One configuration per time.
        points: Vec<Vec<f64>>,
    },
    /// `q_d = centre + amplitude ∘ sin(2π t / period + phase)` per joint: a smooth path with
    /// non-zero velocity and acceleration throughout.
    Sinusoid {
        /// Centre (rad).
        centre: Vec<f64>,
        /// Amplitude per joint (rad).
        amplitude: Vec<f64>,
        /// Period (s).
        period: f64,
        /// Phase per joint (rad).
        phase: Vec<f64>,
    },
}

/// The minimum-jerk blend `s(τ) = 10τ³ - 15τ⁴ + 6τ⁵` on τ ∈ [0, 1], with `s'`, `s''`.
fn min_jerk(tau: f64) -> (f64, f64, f64) {
    let (t2, t3) = (tau * tau, tau * tau * tau);
    (
        t3 * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * tau + t2),
        60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2),
    )
}

impl Reference {
    /// Number of joints.
    pub fn n(&self) -> usize {
        match self {
            Reference::Setpoint(q) => q.len(),
            Reference::Waypoints { points, .. } => points.first().map_or(0, Vec::len),
            Reference::Sinusoid { centre, .. } => centre.len(),
        }
    }

    /// Whether the reference is a constant setpoint.
    pub fn is_setpoint(&self) -> bool {
        matches!(self, Reference::Setpoint(_))
    }

    /// Checks sizes, finiteness and monotone times.
    ///
    /// # Errors
    /// [`ControlError::BadReference`] naming what is wrong.
    pub fn validate(&self, n: usize) -> Result<(), ControlError> {
        let bad = |why: String| Err(ControlError::BadReference(why));
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        match self {
            Reference::Setpoint(q) => {
                if q.len() != n || !finite(q) {
                    return bad(format!("the setpoint needs {n} finite angles"));
                }
            }
            Reference::Waypoints { times, points } => {
                if times.is_empty() || times.len() != points.len() {
                    return bad(format!(
                        "{} times for {} waypoints: give one time per waypoint, at least one",
                        times.len(),
                        points.len()
                    ));
                }
                if let Some(k) = points.iter().position(|p| p.len() != n || !finite(p)) {
                    return bad(format!("waypoint {k} needs {n} finite angles"));
                }
                if let Some(k) = (1..times.len()).find(|&k| !(times[k] > times[k - 1])) {
                    return bad(format!(
                        "waypoint times must increase strictly: times[{k}] = {} after {}",
                        times[k],
                        times[k - 1]
                    ));
                }
                if !finite(times) {
                    return bad("waypoint times must be finite".into());
                }
            }
            Reference::Sinusoid {
                centre,
                amplitude,
                period,
                phase,
            } => {
                if [centre, amplitude, phase]
                    .iter()
                    .any(|v| v.len() != n || !finite(v))
                {
                    return bad(format!(
                        "centre, amplitude and phase need {n} finite values each"
                    ));
                }
                if !(*period > 0.0 && period.is_finite()) {
                    return bad(format!("period = {period} s must be finite and > 0"));
                }
            }
        }
        Ok(())
    }

    /// `q_d(t)`, `q̇_d(t)`, `q̈_d(t)` into the three slices. Allocates nothing.
    pub fn eval(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        match self {
            Reference::Setpoint(p) => {
                q.copy_from_slice(p);
                qd.fill(0.0);
                qdd.fill(0.0);
            }
            Reference::Waypoints { times, points } => {
                let last = times.len() - 1;
                let k = times.partition_point(|&tk| tk <= t);
                if k == 0 || k > last {
                    q.copy_from_slice(&points[if k == 0 { 0 } else { last }]);
                    qd.fill(0.0);
                    qdd.fill(0.0);
                    return;
                }
                let (t0, t1) = (times[k - 1], times[k]);
                let h = t1 - t0;
                let (s, ds, dds) = min_jerk((t - t0) / h);
                for i in 0..q.len() {
                    let d = points[k][i] - points[k - 1][i];
                    q[i] = points[k - 1][i] + d * s;
                    qd[i] = d * ds / h;
                    qdd[i] = d * dds / (h * h);
                }
            }
            Reference::Sinusoid {
                centre,
                amplitude,
                period,
                phase,
            } => {
                let w = 2.0 * std::f64::consts::PI / period;
                for i in 0..q.len() {
                    let (s, c) = (w * t + phase[i]).sin_cos();
                    q[i] = centre[i] + amplitude[i] * s;
                    qd[i] = amplitude[i] * w * c;
                    qdd[i] = -amplitude[i] * w * w * s;
                }
            }
        }
    }
}
