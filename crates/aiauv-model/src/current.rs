//! An ocean current: the water velocity `v_c(t, z)` in the world frame (z up) that the vehicle
//! moves through, and what the dynamics need of it at one instant ([`CurrentAt`]).
//!
//! The current (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.
//! 2021, Ch. 10 "Environmental forces and moments", Sec. 10.3 "Ocean currents") is the sum of
//!
//! - a constant world velocity `v_0` at the reference height `z_0`,
//! - a linear depth profile of the horizontal components, `(g_x, g_y, 0) (z − z_0)`,
//! - a first-order Gauss–Markov process per axis, `v̇_GM = −v_GM / T + w` (Fossen's (10.x) model
//!   of a slowly varying current, `μ = 1/T`), `w` white noise of intensity `2σ²/T` so that the
//!   stationary standard deviation is `σ`.
//!
//! The adaptive integrator needs `v_c` as a deterministic, smooth function of time, so the
//! Gauss–Markov part is drawn exactly on a fixed grid `t_k = k h` from its seed (ChaCha8, one
//! stream per axis): `x_0 ~ N(0, σ²)` (started stationary), `x_{k+1} = φ x_k + σ √(1 − φ²) n_k`
//! with `φ = e^{−h/T}` — the exact transition of the process over `h`, so the node values have
//! the process's law for any `h`. Between nodes it is the cubic Hermite interpolant with
//! Catmull–Rom slopes `(x_{k+1} − x_{k−1}) / 2h` (one-sided at the ends): `v_c` is C¹ and `v̇_c`
//! is continuous (piecewise quadratic), so the right-hand side of the equations of motion has
//! no jump at the nodes (a piecewise-linear `v_c` would give `v̇_c`, and so `ζ̇`, a jump at every
//! node, where the error-controlled Dormand–Prince must cut its step and loses its order). The
//! interpolant is not the process between nodes: at mid-node it is `(9(x_k + x_{k+1}) − x_{k−1} −
//! x_{k+2})/16`, of variance `0.988 σ²` at the default `h = T/20` (`0.942 σ²` at the largest
//! step accepted, `h = T/4`), and it is smoother than the process (whose paths have no
//! derivative).
//!
//! The vehicle is taken to meet one current, evaluated at its base origin's height: the shear
//! across the vehicle is neglected (the irrotational model of MODEL.md treats the current as
//! uniform over the body). Moving vertically through the profile, the vehicle sees the current
//! change at `∂v_c/∂t + ż (g_x, g_y, 0)`; the water itself accelerates at
//! `Dv_c/Dt = ∂v_c/∂t + w_c (g_x, g_y, 0)` (`w_c` the current's vertical component), which drives
//! the Froude–Krylov force.

use crate::ModelError;
use nalgebra::Vector3;
use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;

/// The current at the vehicle at one instant, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CurrentAt {
    /// The water velocity `v_c` at the vehicle (m/s).
    pub velocity: Vector3<f64>,
    /// The rate of `v_c` as the vehicle sees it along its path, `d/dt v_c(t, z(t))` (m/s²): it
    /// enters the relative acceleration `ν̇_r` of the added-mass term.
    pub rate: Vector3<f64>,
    /// The water's acceleration `Dv_c/Dt` (m/s²): it drives the Froude–Krylov force.
    pub acceleration: Vector3<f64>,
}

impl CurrentAt {
    /// A current uniform in space: velocity `v` and acceleration `a` (seen and of the water).
    pub fn uniform(v: Vector3<f64>, a: Vector3<f64>) -> Self {
        Self {
            velocity: v,
            rate: a,
            acceleration: a,
        }
    }

    /// Still water (every component exactly zero): the dynamics take today's path.
    pub fn is_still(&self) -> bool {
        self.velocity == Vector3::zeros()
            && self.rate == Vector3::zeros()
            && self.acceleration == Vector3::zeros()
    }
}

/// A first-order Gauss–Markov process per axis, drawn on a grid and interpolated (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct GaussMarkov {
    step: f64,
    nodes: Vec<[f64; 3]>,
}

/// The most grid nodes a Gauss–Markov current may have (24 MB of nodes).
pub const MAX_NODES: usize = 1_000_000;

/// A standard normal from two uniforms of the stream (Box–Muller, both branches used).
fn normals(r: &mut ChaCha8Rng) -> [f64; 2] {
    let unit = |r: &mut ChaCha8Rng| ((r.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let (u1, u2) = (unit(r), unit(r));
    let rad = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    [rad * c, rad * s]
}

impl GaussMarkov {
    /// The process with stationary standard deviations `sigma` (m/s, per world axis; 0: that
    /// axis still), time constant `time_constant` (s), on the grid of step `step` (s) covering
    /// `[0, duration]` and two steps beyond, from `seed`. Deterministic: the same arguments give
    /// the same nodes, bit for bit.
    ///
    /// ```
    /// use aiauv_model::current::GaussMarkov;
    /// let a = GaussMarkov::generate([0.05, 0.05, 0.0], 60.0, 3.0, 100.0, 7).unwrap();
    /// let b = GaussMarkov::generate([0.05, 0.05, 0.0], 60.0, 3.0, 100.0, 7).unwrap();
    /// assert_eq!(a, b);
    /// assert_eq!(a.eval(10.0).0[2], 0.0);
    /// assert!(a.eval(10.0).0[0] != 0.0);
    /// ```
    ///
    /// # Errors
    /// [`ModelError::Negative`] for a `sigma` below 0, [`ModelError::NotPositive`] for a time
    /// constant, step or duration not > 0, [`ModelError::WrongLength`] when the grid would need
    /// more than [`MAX_NODES`] nodes.
    pub fn generate(
        sigma: [f64; 3],
        time_constant: f64,
        step: f64,
        duration: f64,
        seed: u64,
    ) -> Result<Self, ModelError> {
        for (k, s) in sigma.iter().enumerate() {
            if !(*s >= 0.0 && s.is_finite()) {
                return Err(ModelError::Negative {
                    field: format!("current.gauss_markov.sigma[{k}]"),
                    value: *s,
                });
            }
        }
        for (field, v) in [
            ("current.gauss_markov.time_constant", time_constant),
            ("current.gauss_markov.step", step),
            ("simulation.t_end", duration),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(ModelError::NotPositive {
                    field: field.into(),
                    value: v,
                });
            }
        }
        let count = (duration / step).ceil() + 3.0;
        if !(count <= MAX_NODES as f64) {
            return Err(ModelError::WrongLength {
                field: "current.gauss_markov.step (nodes over the run)".into(),
                expected: MAX_NODES,
                found: count.min(usize::MAX as f64) as usize,
            });
        }
        let count = count as usize;
        let phi = (-step / time_constant).exp();
        let kick = (1.0 - phi * phi).sqrt();
        let mut nodes = vec![[0.0; 3]; count];
        for (axis, &s) in sigma.iter().enumerate() {
            if s == 0.0 {
                continue;
            }
            let mut r = ChaCha8Rng::seed_from_u64(seed);
            r.set_stream(axis as u64);
            let mut pair = normals(&mut r);
            let mut used = 0;
            let mut draw = |r: &mut ChaCha8Rng| {
                if used == 2 {
                    pair = normals(r);
                    used = 0;
                }
                used += 1;
                pair[used - 1]
            };
            let mut x = s * draw(&mut r);
            nodes[0][axis] = x;
            for node in nodes.iter_mut().skip(1) {
                x = phi * x + s * kick * draw(&mut r);
                node[axis] = x;
            }
        }
        Ok(Self { step, nodes })
    }

    /// Grid step `h` (s).
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The node values `x_k = x(k h)`.
    pub fn nodes(&self) -> &[[f64; 3]] {
        &self.nodes
    }

    /// Catmull–Rom slope at node `k` (one-sided at the ends).
    fn slope(&self, k: usize, axis: usize) -> f64 {
        let last = self.nodes.len() - 1;
        let (a, b) = (k.saturating_sub(1), (k + 1).min(last));
        (self.nodes[b][axis] - self.nodes[a][axis]) / ((b - a) as f64 * self.step)
    }

    /// The process and its time derivative at `t` (the cubic Hermite interpolant of the nodes;
    /// held, with zero rate, outside the grid). Allocates nothing.
    pub fn eval(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let last = self.nodes.len() - 1;
        let u = t / self.step;
        if !(u >= 0.0) {
            return (self.nodes[0], [0.0; 3]);
        }
        if u >= last as f64 {
            return (self.nodes[last], [0.0; 3]);
        }
        let k = (u.floor() as usize).min(last - 1);
        let s = u - k as f64;
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        let (d00, d10, d11) = (
            6.0 * s2 - 6.0 * s,
            3.0 * s2 - 4.0 * s + 1.0,
            3.0 * s2 - 2.0 * s,
        );
        let h = self.step;
        let (mut v, mut a) = ([0.0; 3], [0.0; 3]);
        for axis in 0..3 {
            let (x0, x1) = (self.nodes[k][axis], self.nodes[k + 1][axis]);
            let (m0, m1) = (self.slope(k, axis), self.slope(k + 1, axis));
            v[axis] = h00 * x0 + h10 * h * m0 + h01 * x1 + h11 * h * m1;
            a[axis] = d00 * (x0 - x1) / h + d10 * m0 + d11 * m1;
        }
        (v, a)
    }
}

/// An ocean current in the world frame (module docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Current {
    /// Constant velocity `v_0` at the reference height (m/s).
    pub velocity: Vector3<f64>,
    /// Height `z_0` of `v_0` (m, z up).
    pub reference_z: f64,
    /// `∂(v_x, v_y)/∂z` of the linear depth profile (1/s).
    pub gradient: [f64; 2],
    /// The Gauss–Markov part, if any.
    pub gauss_markov: Option<GaussMarkov>,
}

impl Current {
    /// A uniform constant current of world velocity `v`.
    pub fn constant(v: Vector3<f64>) -> Self {
        Self {
            velocity: v,
            ..Self::default()
        }
    }

    /// Whether the current depends on time (has a Gauss–Markov part).
    pub fn varies_in_time(&self) -> bool {
        self.gauss_markov.is_some()
    }

    /// The current a vehicle whose base origin is at height `z`, rising at `z_dot` (m/s),
    /// meets at time `t`. Allocates nothing.
    ///
    /// ```
    /// use aiauv_model::current::Current;
    /// use nalgebra::Vector3;
    /// let c = Current { gradient: [0.01, 0.0], ..Current::constant(Vector3::new(0.2, 0.0, 0.0)) };
    /// let at = c.at(0.0, -10.0, 0.5);
    /// assert!((at.velocity.x - 0.1).abs() < 1e-15); // 0.2 + 0.01 · (−10)
    /// assert!((at.rate.x - 0.005).abs() < 1e-15); // seen while rising at 0.5 m/s
    /// assert_eq!(at.acceleration.x, 0.0); // the water itself does not accelerate
    /// ```
    pub fn at(&self, t: f64, z: f64, z_dot: f64) -> CurrentAt {
        let shear = Vector3::new(self.gradient[0], self.gradient[1], 0.0);
        let (gm, gm_dot) = self
            .gauss_markov
            .as_ref()
            .map_or(([0.0; 3], [0.0; 3]), |g| g.eval(t));
        let velocity = self.velocity + Vector3::from(gm) + shear * (z - self.reference_z);
        let partial = Vector3::from(gm_dot);
        CurrentAt {
            velocity,
            rate: partial + shear * z_dot,
            acceleration: partial + shear * velocity.z,
        }
    }
}
