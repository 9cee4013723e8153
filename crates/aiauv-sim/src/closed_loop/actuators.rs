//! What stands between a command and the plant in a sampled-data run (`[hardware]`): the
//! computation delay (a command applied `delay` after the measurement it was computed from)
//! and the actuator dynamics, extra states of the held loop:
//! - joint-torque bandwidth: `τ̇ = (τ_c − τ) / T_τ` (a first-order lag on the command);
//! - thrusters: `ḟ = sat_r((f_c − f) / T_f)` (a first-order lag whose rate is limited to `r`).
//!
//! Before the first command arrives the joints get none (0) and the thrusters hold their
//! initial force.

use aiauv_control::FilterReport;

/// The actuators' settings, validated (`[hardware]`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorConfig {
    /// Computation delay (s).
    pub delay: f64,
    /// `T_τ` (s), 0: none.
    pub torque_time_constant: f64,
    /// `T_f` (s), 0: none.
    pub thruster_time_constant: f64,
    /// `r` (N/s), infinite: none.
    pub thruster_rate_limit: f64,
}

impl ActuatorConfig {
    /// Whether commands reach the plant at once, as computed.
    pub fn is_ideal(&self) -> bool {
        self.delay == 0.0 && self.torque_time_constant == 0.0 && self.thruster_time_constant == 0.0
    }
}

/// One command of the controller and what the record shows of it.
#[derive(Debug, Clone)]
pub(crate) struct Command {
    /// When it reaches the plant.
    pub at: f64,
    /// Joint torques (or accelerations).
    pub command: Vec<f64>,
    /// Thruster forces.
    pub thrust: Vec<f64>,
    /// The game's u*.
    pub u_star: Vec<f64>,
    /// The filtered input.
    pub u_applied: Vec<f64>,
    /// The filter's report.
    pub report: Option<FilterReport>,
    /// `[Σ u², Σ w_injected²]`.
    pub squares: [f64; 2],
}

impl Command {
    pub(crate) fn zero(n: usize, thrust: &[f64]) -> Self {
        Self {
            at: 0.0,
            command: vec![0.0; n],
            thrust: thrust.to_vec(),
            u_star: vec![0.0; n],
            u_applied: vec![0.0; n],
            report: None,
            squares: [0.0; 2],
        }
    }

    pub(crate) fn copy_from(&mut self, o: &Command) {
        self.at = o.at;
        self.command.copy_from_slice(&o.command);
        self.thrust.copy_from_slice(&o.thrust);
        self.u_star.copy_from_slice(&o.u_star);
        self.u_applied.copy_from_slice(&o.u_applied);
        self.report = o.report;
        self.squares = o.squares;
    }
}

/// Commands in flight, oldest first, in a ring allocated once.
#[derive(Debug, Clone)]
pub(crate) struct CommandQueue {
    slots: Vec<Command>,
    head: usize,
    len: usize,
}

impl CommandQueue {
    /// Room for the commands of one `delay` at one per `period` (and one more).
    pub(crate) fn new(delay: f64, period: f64, n: usize, thrust: &[f64]) -> Self {
        let k = (delay / period).floor() as usize + 3;
        Self {
            slots: (0..k).map(|_| Command::zero(n, thrust)).collect(),
            head: 0,
            len: 0,
        }
    }

    /// The slot the next command is written into (the oldest is dropped if the ring is full,
    /// which the capacity of `new` never lets happen).
    pub(crate) fn push_slot(&mut self) -> &mut Command {
        if self.len == self.slots.len() {
            self.head = (self.head + 1) % self.slots.len();
            self.len -= 1;
        }
        let i = (self.head + self.len) % self.slots.len();
        self.len += 1;
        &mut self.slots[i]
    }

    /// The oldest command if it is due at `t`.
    pub(crate) fn pop_due(&mut self, t: f64) -> Option<&Command> {
        if self.len == 0 {
            return None;
        }
        let s = &self.slots[self.head];
        if s.at > t + 1e-9 * t.abs().max(1.0) {
            return None;
        }
        let i = self.head;
        self.head = (self.head + 1) % self.slots.len();
        self.len -= 1;
        Some(&self.slots[i])
    }
}

/// `ḟ` of a thruster: the lag toward `target`, its rate limited.
pub(crate) fn thrust_rate(target: f64, f: f64, tau: f64, limit: f64) -> f64 {
    ((target - f) / tau).clamp(-limit, limit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_queue_delivers_in_order_when_due() {
        let mut q = CommandQueue::new(0.0105, 0.005, 1, &[]);
        for k in 0..10 {
            let c = q.push_slot();
            c.at = k as f64 * 0.005 + 0.0105;
            c.command[0] = k as f64;
            // 0.0005 s after the call k, the command of call k − 2 (0.0105 s = 2.1 periods) is due.
            let t = k as f64 * 0.005;
            let mut last = None;
            while let Some(c) = q.pop_due(t + 0.0005 + 1e-12) {
                last = Some(c.command[0]);
            }
            let due = (k as f64 - 2.0).max(-1.0);
            if k >= 2 {
                assert_eq!(last, Some(due), "at call {k}");
            }
        }
    }
}
