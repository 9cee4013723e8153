//! From a scenario to the objects of a run, checking every field on the way.

use crate::ode::Method;
use crate::scenario::{IntegratorKind, PerJoint, ScalarOrMatrix, Scenario};
use crate::weights::{BarrierWeights, ObstacleBarrier, WorldContext};
use crate::{DisturbanceMode, FieldProblem, ScenarioError};
use aiauv_model::LinkShape;
use aiauv_model::{Chain, JointAxis, Link, SelfCollision, Thruster, Vehicle};
use h2hinf::{BlockDiag, Design, GameController, H2HinfError};
use nalgebra::DMatrix;
use nalgebra::Vector3;

/// How ξ(0) is chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum XiMode {
    /// ξ(0) as given.
    Fixed(Vec<f64>),
    /// The nearest admissible point to ξ_0.
    Search {
        /// ξ_0.
        from: Vec<f64>,
        /// Evaluation budget.
        max_evaluations: usize,
        /// `(horizon, clearance)` of the predicted run the search constrains.
        predict: Option<(f64, f64)>,
    },
}

/// A validated scenario, ready to run.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The scenario it was built from.
    pub scenario: Scenario,
    /// Number of joints.
    pub n: usize,
    /// The vehicle (for the plant and for export).
    pub vehicle: Vehicle,
    /// The controller (owning the barrier weights).
    pub controller: GameController<BarrierWeights>,
    /// `q(0)`.
    pub q0: Vec<f64>,
    /// `q̇(0)`.
    pub qdot0: Vec<f64>,
    /// `q_d`.
    pub q_d: Vec<f64>,
    /// Physical joint limits.
    pub physical_limit: Vec<f64>,
    /// ξ(0) choice.
    pub xi: XiMode,
    /// Integrator.
    pub method: Method,
    /// Disturbance.
    pub disturbance: DisturbanceMode,
}

impl Prepared {
    /// The barrier weights.
    pub fn weights(&self) -> &BarrierWeights {
        self.controller.weights()
    }
    /// `x(0) = [q(0) - q_d; q̇(0)]`.
    pub fn x0(&self) -> Vec<f64> {
        let n = self.n;
        let mut x = vec![0.0; 2 * n];
        for i in 0..n {
            x[i] = self.q0[i] - self.q_d[i];
            x[n + i] = self.qdot0[i];
        }
        x
    }
}

struct Problems(Vec<FieldProblem>);

impl Problems {
    fn push(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.0.push(FieldProblem {
            field: field.into(),
            message: message.into(),
        });
    }

    fn per_joint(&mut self, field: &str, v: &PerJoint, n: usize) -> Vec<f64> {
        match v {
            PerJoint::Scalar(s) => vec![*s; n],
            PerJoint::Vector(v) if v.len() == n => v.clone(),
            PerJoint::Vector(v) => {
                self.push(field, format!("has {} entries; the vehicle has {n} joints, so give {n} values or one scalar", v.len()));
                vec![f64::NAN; n]
            }
        }
    }

    fn vector(&mut self, field: &str, v: &[f64], len: usize, what: &str) -> Vec<f64> {
        if v.len() != len {
            self.push(
                field,
                format!("has {} entries; it needs {len} ({what})", v.len()),
            );
            return vec![f64::NAN; len];
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            self.push(
                format!("{field}[{i}]"),
                format!("= {} is not a finite number", v[i]),
            );
        }
        v.to_vec()
    }

    fn nonneg(&mut self, field: &str, v: &[f64]) {
        if let Some(i) = v.iter().position(|x| !(*x >= 0.0 && x.is_finite())) {
            self.push(
                format!("{field}[{i}]"),
                format!("= {} must be a finite number ≥ 0", v[i]),
            );
        }
    }

    fn positive(&mut self, field: &str, v: f64) {
        if !(v > 0.0 && v.is_finite()) {
            self.push(field, format!("= {v} must be a finite number > 0"));
        }
    }
}

fn matrix(field: &str, rows: &[Vec<f64>], n: usize, p: &mut Problems) -> Option<DMatrix<f64>> {
    let r = rows.len();
    if rows.iter().any(|row| row.len() != r) {
        p.push(
            field,
            "must be a square matrix (a list of rows of equal length, row-major)",
        );
        return None;
    }
    if r == 2 {
        Some(DMatrix::from_fn(2 * n, 2 * n, |i, j| {
            if i % n == j % n {
                rows[i / n][j / n]
            } else {
                0.0
            }
        }))
    } else if r == 2 * n {
        Some(DMatrix::from_fn(r, r, |i, j| rows[i][j]))
    } else {
        p.push(field, format!("is {r}×{r}; give a 2×2 matrix (applied to every joint, ⊗ I_{n}) or the full {0}×{0} matrix", 2 * n));
        None
    }
}

fn design_field(e: &H2HinfError) -> &'static str {
    match e {
        H2HinfError::GammaTooSmall { .. } => "controller.gamma",
        H2HinfError::NotPositive { name: "b1", .. } => "controller.b1",
        H2HinfError::NotPositive { name: "b2", .. } => "controller.b2",
        H2HinfError::NotPositive { .. } => "controller.kappa",
        H2HinfError::NotSymmetric { which: "R1", .. } => "controller.r1",
        H2HinfError::NotSymmetric { .. } => "controller.r2",
        H2HinfError::NotPositiveDefinite { which: "R1", .. } => "controller.r1",
        _ => "controller.r1, controller.r2",
    }
}

/// Describes the barrier state of a configuration: `None` if admissible.
pub(crate) fn configuration_problem(
    w: &BarrierWeights,
    q: &[f64],
    limit: &[f64],
    strict_limit: bool,
) -> Option<String> {
    for i in 0..q.len() {
        let bad = if strict_limit {
            q[i].abs() >= limit[i]
        } else {
            q[i].abs() > limit[i] * (1.0 + 1e-12)
        };
        if bad || !q[i].is_finite() {
            return Some(format!(
                "joint {} is at {:.6} rad, outside the limit ±{:.6} rad",
                i + 1,
                q[i],
                limit[i]
            ));
        }
    }
    let mut pose = w.chain.new_pose();
    w.chain.pose_into(q, &mut pose);
    let mut margins = vec![0.0; w.collision.pairs().len()];
    w.collision.margins(&pose, &mut margins);
    let mut clear = vec![0.0; margins.len()];
    w.collision.clearances(&pose, &mut clear);
    for (k, m) in margins.iter().enumerate() {
        if !(*m > 0.0) {
            let pr = w.collision.pairs()[k];
            return Some(format!(
                "puts links {} and {} in collision: their cores are {:.4} m apart, less than the {:.4} m the two link shapes need (clearance {:.4} m)",
                pr.i + 1,
                pr.j + 1,
                clear[k] + w.collision.radius_sq()[k].sqrt(),
                w.collision.radius_sq()[k].sqrt(),
                clear[k]
            ));
        }
    }
    None
}

/// Validates a scenario and builds its run objects. Every problem found is reported at once.
///
/// # Errors
/// [`ScenarioError::Invalid`] listing each invalid field with its value and what would be valid.
pub fn prepare(s: &Scenario) -> Result<Prepared, ScenarioError> {
    let mut p = Problems(Vec::new());
    let links = s.vehicle.link_lengths.len();
    let axes: Vec<JointAxis> = s
        .vehicle
        .joint_axes
        .iter()
        .enumerate()
        .filter_map(
            |(i, a)| match JointAxis::parse(&format!("vehicle.joint_axes[{i}]"), a) {
                Ok(a) => Some(a),
                Err(e) => {
                    p.push(format!("vehicle.joint_axes[{i}]"), e.to_string());
                    None
                }
            },
        )
        .collect();
    let chain = match Chain::new(s.vehicle.link_lengths.clone(), axes.clone()) {
        Ok(c) => Some(c),
        Err(e) => {
            if p.0.is_empty() {
                p.push("vehicle", e.to_string());
            }
            None
        }
    };
    let n = links.saturating_sub(1).max(1);
    let vehicle = build_vehicle(&s.vehicle, &axes, &mut p);
    let q0 = p.vector(
        "goal.q_initial",
        &s.goal.q_initial,
        n,
        "one angle per joint",
    );
    let qdot0 = p.per_joint("goal.qdot_initial", &s.goal.qdot_initial, n);
    let q_d = p.vector(
        "goal.q_desired",
        &s.goal.q_desired,
        n,
        "one angle per joint",
    );
    let q_lim = p.per_joint("barriers.q_lim", &s.barriers.q_lim, n);
    let phys = p.per_joint("barriers.physical_limit", &s.barriers.physical_limit, n);
    for i in 0..n {
        if !(q_lim[i] > 0.0) && q_lim[i].is_finite() {
            p.push(
                format!("barriers.q_lim[{i}]"),
                format!("= {} must be > 0", q_lim[i]),
            );
        }
        if q_lim[i].is_finite() && phys[i].is_finite() && !(phys[i] > 0.0 && phys[i] < q_lim[i]) {
            p.push(
                format!("barriers.physical_limit[{i}]"),
                format!(
                    "= {} must be > 0 and below the barrier pole barriers.q_lim = {}",
                    phys[i], q_lim[i]
                ),
            );
        }
    }
    let alpha = p.per_joint("weights.alpha", &s.weights.alpha, n);
    let beta_l = p.per_joint("weights.beta_l", &s.weights.beta_l, n);
    let beta_c = p.per_joint("weights.beta_c", &s.weights.beta_c, n);
    let beta_o = p.per_joint("weights.beta_o", &s.weights.beta_o, n);
    let q212 = p.per_joint("weights.q212", &s.weights.q212, n);
    let q222 = p.per_joint("weights.q222", &s.weights.q222, n);
    for (f, v) in [
        ("weights.alpha", &alpha),
        ("weights.beta_l", &beta_l),
        ("weights.beta_c", &beta_c),
        ("weights.beta_o", &beta_o),
        ("weights.q222", &q222),
    ] {
        p.nonneg(f, v);
    }
    let q1 = match &s.weights.q1 {
        ScalarOrMatrix::Scalar(v) => {
            p.nonneg("weights.q1", &[*v]);
            Some(BlockDiag::scaled_identity(n, *v))
        }
        ScalarOrMatrix::Matrix(rows) => {
            if rows.len() != 2 * n || rows.iter().any(|r| r.len() != 2 * n) {
                p.push(
                    "weights.q1",
                    format!("must be a scalar or a {0}×{0} matrix", 2 * n),
                );
                None
            } else {
                match BlockDiag::from_dense(
                    "weights.q1",
                    &DMatrix::from_fn(2 * n, 2 * n, |i, j| rows[i][j]),
                ) {
                    Ok(b) => Some(b),
                    Err(e) => {
                        p.push("weights.q1", e.to_string());
                        None
                    }
                }
            }
        }
    };
    let design = match (
        matrix("controller.r1", &s.controller.r1, n, &mut p),
        matrix("controller.r2", &s.controller.r2, n, &mut p),
    ) {
        (Some(r1), Some(r2)) => {
            match Design::new(
                n,
                s.controller.gamma,
                s.controller.b1,
                s.controller.b2,
                s.controller.kappa,
                r1,
                r2,
            ) {
                Ok(d) => Some(d),
                Err(e) => {
                    p.push(design_field(&e), e.to_string());
                    None
                }
            }
        }
        _ => None,
    };
    if let (Some(d), Some(q1)) = (&design, &q1) {
        let bound = d.b1() * d.b2();
        for (name, v) in [
            ("weights.q1 (block Q112)", &q1.q12),
            ("weights.q212", &q212),
        ] {
            for (i, x) in v.iter().enumerate() {
                if !(x * x < bound) {
                    p.push(
                        format!("{name}[{i}]"),
                        format!(
                            "= {x}: Assumption 2 (eq. 15) needs its square below b1·b2 = {bound}"
                        ),
                    );
                }
            }
        }
        for k in 0..n {
            if q1.q11[k] * q1.q22[k] < q1.q12[k] * q1.q12[k] {
                p.push(
                    "weights.q1",
                    format!("is not positive semidefinite at joint {}", k + 1),
                );
            }
        }
    }
    let xi = match (&s.xi.initial, &s.xi.search_from) {
        (Some(v), None) => {
            if let Some(h) = s.xi.predict_horizon {
                p.push(
                    "xi.predict_horizon",
                    format!(
                        "= {h} s applies to the search: give `search_from` instead of `initial`"
                    ),
                );
            }
            XiMode::Fixed(p.vector("xi.initial", v, 2 * n, "2n entries: ξ_q then ξ_q̇"))
        }
        (None, Some(v)) => XiMode::Search {
            from: p.vector("xi.search_from", v, 2 * n, "2n entries: ξ_q then ξ_q̇"),
            max_evaluations: s.xi.search_max_evaluations,
            predict: s.xi.predict_horizon.map(|h| {
                if !(h > 0.0 && h <= s.simulation.t_end) {
                    p.push(
                        "xi.predict_horizon",
                        format!(
                            "= {h} s must be > 0 and at most simulation.t_end = {} s",
                            s.simulation.t_end
                        ),
                    );
                }
                if !(s.xi.predict_clearance >= 0.0 && s.xi.predict_clearance.is_finite()) {
                    p.push(
                        "xi.predict_clearance",
                        format!("= {} m must be a finite number ≥ 0", s.xi.predict_clearance),
                    );
                }
                if let Some(tau) = s.xi.predict_max_torque {
                    if !(tau > 0.0 && tau.is_finite()) {
                        p.push(
                            "xi.predict_max_torque",
                            format!("= {tau} N·m must be a finite number > 0"),
                        );
                    }
                    if s.plant.model != crate::PlantModel::Aiauv {
                        p.push(
                            "xi.predict_max_torque",
                            "applies to the AIAUV plant (plant.model = \"aiauv\"): the double integrator has no torques",
                        );
                    }
                }
                (h, s.xi.predict_clearance)
            }),
        },
        _ => {
            p.push("xi", "give exactly one of `initial = [...]` (ξ(0) fixed) or `search_from = [...]` (ξ_0 of the search)");
            XiMode::Fixed(vec![0.0; 2 * n])
        }
    };
    let pl = &s.plant;
    p.positive("plant.inertia_estimate", pl.inertia_estimate);
    if !(pl.drag_estimate >= 0.0 && pl.drag_estimate.is_finite()) {
        p.push(
            "plant.drag_estimate",
            format!("= {} must be a finite number ≥ 0", pl.drag_estimate),
        );
    }
    if let Some(v) = &vehicle {
        let m = v.thrusters.len();
        if !pl.thrust.is_empty() && pl.thrust.len() != m {
            p.push(
                "plant.thrust",
                format!(
                    "has {} entries; the vehicle has {m} thrusters (or leave it empty)",
                    pl.thrust.len()
                ),
            );
        }
        for (k, f) in pl.thrust.iter().enumerate() {
            if let Some(t) = v.thrusters.get(k)
                && !(f.abs() <= t.max_force)
            {
                p.push(
                    format!("plant.thrust[{k}]"),
                    format!("= {f} N exceeds the thruster's limit of {} N", t.max_force),
                );
            }
        }
    }
    let sim = &s.simulation;
    p.positive("simulation.t_end", sim.t_end);
    p.positive("simulation.dt_out", sim.dt_out);
    p.positive("simulation.rtol", sim.rtol);
    p.positive("simulation.atol", sim.atol);
    p.positive("simulation.rk4_step", sim.rk4_step);
    p.positive("simulation.divergence_limit", sim.divergence_limit);
    if sim.max_steps == 0 {
        p.push("simulation.max_steps", "= 0 must be at least 1");
    }
    if sim.dt_out > sim.t_end {
        p.push(
            "simulation.dt_out",
            format!(
                "= {} is longer than simulation.t_end = {}",
                sim.dt_out, sim.t_end
            ),
        );
    }
    let collision = chain.as_ref().and_then(|c| {
        let pairs: Vec<(usize, usize)> = s
            .barriers
            .collision_pairs
            .iter()
            .map(|&[i, j]| (i, j))
            .collect();
        let shape = if s.barriers.link_shape == "capsule" {
            LinkShape::Capsule
        } else {
            LinkShape::Sphere
        };
        let radii: Vec<f64> = vehicle
            .as_ref()
            .map(|v| v.links.iter().map(|l| l.radius).collect())
            .unwrap_or_default();
        SelfCollision::with_shape(c, &pairs, shape, &radii)
            .map_err(|e| p.push("barriers.collision_pairs", e.to_string()))
            .ok()
    });
    if !p.0.is_empty() {
        return Err(ScenarioError::Invalid(p.0));
    }
    let (chain, collision, design, q1) = (
        chain.unwrap(),
        collision.unwrap(),
        design.unwrap(),
        q1.unwrap(),
    );
    let vehicle = vehicle.expect("no problems were reported");
    let obstacles = match build_obstacles(s, &vehicle, beta_o, &mut p) {
        Some(o) => o,
        None => return Err(ScenarioError::Invalid(p.0)),
    };
    let weights = BarrierWeights {
        chain,
        collision,
        q_lim: q_lim.clone(),
        q_d: q_d.clone(),
        alpha,
        beta_l,
        beta_c,
        q1,
        q212,
        q222,
        obstacles,
        context: WorldContext::default(),
    };
    let t_end = s.simulation.t_end;
    for (field, q, times) in [
        ("goal.q_initial", &q0, vec![0.0]),
        ("goal.q_desired", &q_d, vec![0.0, t_end]),
    ] {
        for t in times {
            if let Some(m) = obstacle_problem(&weights, q, t) {
                p.push(field, m);
            }
        }
    }
    if let Some(m) = configuration_problem(&weights, &q0, &phys, false) {
        p.push("goal.q_initial", m);
    }
    if let Some(m) = configuration_problem(&weights, &q_d, &phys, false) {
        p.push("goal.q_desired", m);
    }
    if let XiMode::Fixed(xi0) = &xi {
        let q: Vec<f64> = (0..n).map(|i| xi0[i] + q_d[i]).collect();
        if let Some(m) = configuration_problem(&weights, &q, &q_lim, true) {
            p.push(
                "xi.initial",
                format!("the ξ configuration ξ_q + q_d {m}: the weights have a pole there"),
            );
        }
    }
    if !p.0.is_empty() {
        return Err(ScenarioError::Invalid(p.0));
    }
    let controller = GameController::new(design, weights).expect("dimensions checked above");
    let method = match sim.integrator {
        IntegratorKind::Dopri5 => Method::Dopri5 {
            rtol: sim.rtol,
            atol: sim.atol,
        },
        IntegratorKind::Rk4 => Method::Rk4 { h: sim.rk4_step },
    };
    Ok(Prepared {
        scenario: s.clone(),
        n,
        vehicle,
        controller,
        q0,
        qdot0,
        q_d,
        physical_limit: phys,
        xi,
        method,
        disturbance: sim.disturbance,
    })
}

/// The vehicle of a scenario, or `None` with the problems recorded.
fn build_vehicle(v: &crate::VehicleSpec, axes: &[JointAxis], p: &mut Problems) -> Option<Vehicle> {
    let links = v.link_lengths.len();
    let before = p.0.len();
    let radius = p.per_joint("vehicle.link_radius", &v.link_radius, links);
    let cg_z = p.per_joint("vehicle.cg_z", &v.cg_z, links);
    if v.link_masses.len() != links {
        p.push(
            "vehicle.link_masses",
            format!(
                "has {} entries; the vehicle has {links} links",
                v.link_masses.len()
            ),
        );
    }
    let volumes = match &v.link_volumes {
        Some(vol) if vol.len() != links => {
            p.push(
                "vehicle.link_volumes",
                format!("has {} entries; the vehicle has {links} links", vol.len()),
            );
            None
        }
        other => other.clone(),
    };
    if p.0.len() > before || axes.len() + 1 != links {
        return None;
    }
    let hydro = v.hydro;
    let vehicle = Vehicle {
        links: (0..links)
            .map(|i| {
                let l = v.link_lengths[i];
                Link {
                    length: l,
                    radius: radius[i],
                    mass: v.link_masses[i],
                    volume: volumes
                        .as_ref()
                        .map_or(v.link_masses[i] / hydro.rho, |vol| vol[i]),
                    cg: Vector3::new(0.5 * l, 0.0, cg_z[i]),
                    cb: Vector3::new(0.5 * l, 0.0, 0.0),
                }
            })
            .collect(),
        axes: axes.to_vec(),
        hydro,
        thrusters: v
            .thrusters
            .iter()
            .map(|t| Thruster {
                link: t.link.wrapping_sub(1),
                position: Vector3::from(t.position),
                direction: Vector3::from(t.direction),
                max_force: t.max_force,
            })
            .collect(),
        effects: aiauv_model::Effects::ALL,
    };
    match vehicle.validate() {
        Ok(()) => Some(vehicle),
        Err(e) => {
            p.push("vehicle", e.to_string());
            None
        }
    }
}

/// The obstacles of a scenario, validated.
fn build_obstacles(
    s: &Scenario,
    vehicle: &Vehicle,
    beta_o: Vec<f64>,
    p: &mut Problems,
) -> Option<ObstacleBarrier> {
    use crate::scenario::{MotionSpec, ShapeSpec};
    use aiauv_model::geometry::{Motion, Obstacle, Shape};
    let before = p.0.len();
    let v3 = |a: &[f64; 3]| Vector3::new(a[0], a[1], a[2]);
    let mut obstacles = Vec::new();
    for (k, o) in s.obstacles.iter().enumerate() {
        let f = format!("obstacles[{k}] ({:?})", o.name);
        if s.obstacles[..k].iter().any(|x| x.name == o.name) {
            p.push(
                &f,
                "has the name of an earlier obstacle; names must be unique",
            );
        }
        let shape = match &o.shape {
            ShapeSpec::Sphere { centre, radius } => {
                p.positive(&format!("{f}.shape.radius"), *radius);
                Shape::Sphere {
                    centre: v3(centre),
                    radius: *radius,
                }
            }
            ShapeSpec::Capsule { a, b, radius } => {
                p.positive(&format!("{f}.shape.radius"), *radius);
                Shape::Capsule {
                    a: v3(a),
                    b: v3(b),
                    radius: *radius,
                }
            }
            ShapeSpec::HalfSpace { point, normal } => {
                let n = v3(normal);
                if !(n.norm() > 0.0) {
                    p.push(format!("{f}.shape.normal"), "must be a non-zero vector");
                }
                Shape::HalfSpace {
                    point: v3(point),
                    normal: n / n.norm(),
                }
            }
        };
        let motion = match &o.motion {
            MotionSpec::Static => Motion::Static,
            MotionSpec::ConstantVelocity { velocity } => Motion::ConstantVelocity(v3(velocity)),
            MotionSpec::Waypoints { times, offsets } => {
                if times.len() != offsets.len() || times.is_empty() {
                    p.push(
                        format!("{f}.motion"),
                        format!(
                            "needs as many offsets as times (got {} and {})",
                            offsets.len(),
                            times.len()
                        ),
                    );
                }
                if times.windows(2).any(|w| !(w[1] > w[0])) {
                    p.push(format!("{f}.motion.times"), "must be strictly increasing");
                }
                Motion::Waypoints(
                    times
                        .iter()
                        .zip(offsets)
                        .map(|(t, o)| (*t, v3(o)))
                        .collect(),
                )
            }
            MotionSpec::Periodic {
                amplitude,
                period,
                phase,
            } => {
                p.positive(&format!("{f}.motion.period"), *period);
                Motion::Periodic {
                    amplitude: v3(amplitude),
                    period: *period,
                    phase: *phase,
                }
            }
        };
        obstacles.push(Obstacle {
            name: o.name.clone(),
            shape,
            motion,
        });
    }
    let shape = match s.barriers.link_shape.as_str() {
        "sphere" => LinkShape::Sphere,
        "capsule" => LinkShape::Capsule,
        other => {
            p.push(
                "barriers.link_shape",
                format!("= {other:?}; use \"sphere\" or \"capsule\""),
            );
            LinkShape::Sphere
        }
    };
    let nl = vehicle.links.len();
    let links: Vec<usize> = match &s.barriers.obstacle_links {
        None => (0..nl).collect(),
        Some(l) => {
            if let Some(bad) = l.iter().find(|j| **j == 0 || **j > nl) {
                p.push(
                    "barriers.obstacle_links",
                    format!("names link {bad}; links are 1..={nl}"),
                );
            }
            l.iter().map(|j| j.saturating_sub(1).min(nl - 1)).collect()
        }
    };
    let weights = s
        .obstacles
        .iter()
        .enumerate()
        .map(|(k, o)| {
            if !(o.weight >= 0.0 && o.weight.is_finite()) {
                p.push(
                    format!("obstacles[{k}] ({:?}).weight", o.name),
                    format!("= {} must be a finite number ≥ 0", o.weight),
                );
            }
            o.weight
        })
        .collect();
    if p.0.len() > before {
        return None;
    }
    Some(ObstacleBarrier {
        obstacles,
        weights,
        beta_o,
        links,
        shape,
        radii: vehicle.links.iter().map(|l| l.radius).collect(),
    })
}

/// Names the first obstacle a configuration overlaps at time `t` (base at the origin, level).
pub(crate) fn obstacle_problem(w: &BarrierWeights, q: &[f64], t: f64) -> Option<String> {
    let ob = &w.obstacles;
    if ob.obstacles.is_empty() {
        return None;
    }
    let mut pose = w.chain.new_pose();
    w.chain.pose_into(q, &mut pose);
    let ctx = WorldContext {
        t,
        ..WorldContext::default()
    };
    let mut c = vec![0.0; ob.obstacles.len() * ob.links.len()];
    ob.clearances(&w.chain, &pose, &ctx, &mut c);
    let k = c.iter().position(|v| !(*v > 0.0))?;
    let (o, l) = (k / ob.links.len(), ob.links[k % ob.links.len()]);
    Some(format!(
        "puts link {} inside obstacle {:?} at t = {t} s (clearance {:.4} m, base at the origin)",
        l + 1,
        ob.obstacles[o].name,
        c[k]
    ))
}
