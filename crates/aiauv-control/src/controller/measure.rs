//! Taking in a measurement: its checks, the reference at its time, the error state and the
//! weights' world context.

use super::{Controller, Measurement};
use crate::ControlError;
use aiauv_model::dynamics::quat_to_matrix;
use nalgebra::Vector3;

impl Controller {
    /// Takes in a measurement without computing a command: the reference at `t`, the error state,
    /// and the weights' world context (time, base pose, obstacles) — what the barrier margins
    /// ([`Controller::margins`]) are evaluated with — and a sample of the filter's disturbance
    /// observer, if it has one (a continuous-time simulation observes at every accepted step:
    /// the observer changes between steps, never within one). Allocates nothing.
    ///
    /// # Errors
    /// [`ControlError`] on a measurement of the wrong size or with a non-finite value.
    pub fn observe(&mut self, t: f64, m: &Measurement<'_>) -> Result<(), ControlError> {
        self.take_in(t, m)?;
        if let Some(f) = &mut self.filter {
            f.sample(t, &m.base_twist, m.qdot);
        }
        Ok(())
    }

    /// [`Controller::observe`] without the observer's sample (what every evaluation of the law
    /// starts with).
    pub(super) fn take_in(&mut self, t: f64, m: &Measurement<'_>) -> Result<(), ControlError> {
        if !t.is_finite() {
            return Err(ControlError::BadTime {
                time: t,
                previous: self.t_update,
            });
        }
        self.check(m)?;
        self.last.t = t;
        let n = self.desc.n;
        match &mut self.tip {
            Some(tip) => tip.reference(
                &self.game.weights().model.chain,
                t,
                (&m.base_position, &m.base_orientation),
                &mut self.last.q_d,
                &mut self.last.qd_d,
                &mut self.last.qdd_d,
            ),
            None => self.desc.reference.eval(
                t,
                &mut self.last.q_d,
                &mut self.last.qd_d,
                &mut self.last.qdd_d,
            ),
        }
        let w = self.game.weights_mut();
        w.q_d.copy_from_slice(&self.last.q_d);
        let ctx = &mut w.context;
        ctx.t = t;
        ctx.base_p = Vector3::from(m.base_position);
        ctx.base_r = quat_to_matrix(&m.base_orientation);
        for (s, o) in ctx.obstacles.iter_mut().zip(m.obstacles) {
            *s = o.shape;
        }
        for i in 0..n {
            self.last.x[i] = m.q[i] - self.last.q_d[i];
            self.last.x[n + i] = m.qdot[i] - self.last.qd_d[i];
        }
        Ok(())
    }

    pub(super) fn check_xi_len(&self, xi: &[f64]) -> Result<(), ControlError> {
        if xi.len() == 2 * self.desc.n {
            return Ok(());
        }
        Err(ControlError::WrongLength {
            what: "xi",
            expected: 2 * self.desc.n,
            found: xi.len(),
        })
    }

    pub(super) fn check(&self, m: &Measurement<'_>) -> Result<(), ControlError> {
        let n = self.desc.n;
        let no = self.game.weights().context.obstacles.len();
        for (what, expected, found) in [
            ("q", n, m.q.len()),
            ("qdot", n, m.qdot.len()),
            ("obstacles", no, m.obstacles.len()),
        ] {
            if expected != found {
                return Err(ControlError::WrongLength {
                    what,
                    expected,
                    found,
                });
            }
        }
        let lists: [(&'static str, &[f64]); 5] = [
            ("q", m.q),
            ("qdot", m.qdot),
            ("base_position", &m.base_position),
            ("base_orientation", &m.base_orientation),
            ("base_twist", &m.base_twist),
        ];
        for (what, v) in lists {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(ControlError::NonFiniteMeasurement {
                    what,
                    index,
                    value: v[index],
                });
            }
        }
        if let Some((index, o)) = m
            .obstacles
            .iter()
            .enumerate()
            .find(|(_, o)| !(o.velocity_error >= 0.0 && o.velocity_error.is_finite()))
        {
            return Err(ControlError::BadVelocityError {
                index,
                value: o.velocity_error,
            });
        }
        let norm = aiauv_model::quaternion::norm(&m.base_orientation);
        if !(norm > 1e-6) {
            return Err(ControlError::BadQuaternion { norm });
        }
        Ok(())
    }
}
