//! The terms of the equations of motion (37),
//! `M(q) ζ̇ + C(q,ζ) ζ + D(q,ζ) ζ + g(q, Q) = τ`,
//! by recursions over the chain: composite rigid bodies for `M`, Newton–Euler for `Cζ`, `Dζ`, `g`,
//! and a Cholesky factorisation for the forward dynamics. One evaluation allocates nothing.
//!
//! Per link `i` (frame at its back end, x along the link): inertia `M_i = M_RB,i + M_A,i` about the
//! frame origin, twist `ν_i = J_i ζ`, `J_1 = [I_6 0]`, `J_{i+1} = Ad_{g_i⁻¹} J_i + s_i e_{6+i}ᵀ`.
//! `M = Σ J_iᵀ M_i J_i`, `Cζ = Σ J_iᵀ (M_i J̇_i ζ - ad_{ν_i}ᵀ M_i ν_i)` (Kirchhoff form, with Munk
//! moments), `Dζ = Σ J_iᵀ d_i(ν_i)`, `g = Σ J_iᵀ g_i`. The matrix `C(q, ζ)` itself, with
//! `Ṁ − 2C` skew-symmetric, is [`Dynamics::coriolis_matrix`].
//!
//! In an ocean current ([`Dynamics::evaluate_in_current`], derived in `docs/current.md` after
//! Fossen 2021, Sec. 10.3) the rigid-body terms keep `ν_i` and the hydrodynamic ones (added mass,
//! its Kirchhoff term, drag) take the twist relative to the water `ν_r,i = ν_i − (R_iᵀ v_c, 0)`;
//! the accelerating water adds the generalised force `f_c` (the added mass on the current's
//! rate and the Froude–Krylov force). `M` is unchanged.

use crate::spatial::JointTransform;
use crate::{ModelError, Vehicle};
use nalgebra::{Matrix3, Matrix6, Vector6};
use std::sync::Arc;

mod coriolis;
mod evaluate;
mod link_terms;
mod quantities;
mod solve;

pub use link_terms::{cross_flow_integrals, link_added_mass, link_drag, link_rigid_inertia};

/// Rotation matrix of a unit quaternion `[w, x, y, z]` (normalised here): [`crate::quaternion::to_matrix`].
pub use crate::quaternion::to_matrix as quat_to_matrix;

/// The equations of motion of one vehicle: its static description ([`DynamicsModel`], built once
/// and shared by every clone) and what an evaluation computes, with its workspace
/// (`DynamicsData`, one per instance) — Pinocchio's Model/Data split.
#[derive(Debug, Clone)]
pub struct Dynamics {
    model: Arc<DynamicsModel>,
    data: DynamicsData,
}

/// What [`Dynamics`] is built from and never changes: the vehicle, its sizes, and every link's
/// inertia with the effects and the scales applied.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicsModel {
    vehicle: Vehicle,
    n: usize,
    dof: usize,
    inertia: Vec<Matrix6<f64>>,
    /// The rigid and added-mass parts of `inertia` (each scaled), for the relative-velocity
    /// terms in a current.
    rigid: Vec<Matrix6<f64>>,
    added: Vec<Matrix6<f64>>,
    drag_scale: f64,
}

impl DynamicsModel {
    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }
    /// Number of joints.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Degrees of freedom `6 + n`.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// Link inertias `M_i` about the link frame origins (with the effects and scale applied).
    pub fn link_inertias(&self) -> &[Matrix6<f64>] {
        &self.inertia
    }
}

/// The terms of the last evaluation and the workspace of the recursions, sized once.
#[derive(Debug, Clone)]
struct DynamicsData {
    /// Whether the last evaluation was in a current (`az` holds its force).
    current_on: bool,
    fa: Vec<Vector6<f64>>,
    az: Vec<f64>,
    x: Vec<JointTransform>,
    world: Vec<Matrix3<f64>>,
    nu: Vec<Vector6<f64>>,
    bias: Vec<Vector6<f64>>,
    fc: Vec<Vector6<f64>>,
    fd: Vec<Vector6<f64>>,
    fg: Vec<Vector6<f64>>,
    ic: Vec<Matrix6<f64>>,
    m: Vec<f64>,
    chol: Vec<f64>,
    cz: Vec<f64>,
    dz: Vec<f64>,
    gz: Vec<f64>,
    tmp: Vec<f64>,
    // Workspace of `coriolis_matrix`: the columns of J_i, J̇_i and of the link term N_i.
    jac: Vec<Vector6<f64>>,
    jac_dot: Vec<Vector6<f64>>,
    n_cols: Vec<Vector6<f64>>,
    /// `B(q)` of the current transforms, once computed (`thruster_matrix` is asked for it by
    /// several users of one evaluation); cleared whenever the transforms change.
    thrusters_b: Vec<f64>,
    thrusters_b_current: bool,
}

impl DynamicsData {
    /// The workspace of `model`, every term zero.
    fn new(model: &DynamicsModel) -> Self {
        let (nl, dof) = (model.vehicle.links.len(), model.dof);
        let z6 = Vector6::zeros();
        Self {
            current_on: false,
            fa: vec![z6; nl],
            az: vec![0.0; dof],
            x: vec![JointTransform::new(crate::JointAxis::Z, 0.0, 0.0); nl],
            world: vec![Matrix3::identity(); nl],
            nu: vec![z6; nl],
            bias: vec![z6; nl],
            fc: vec![z6; nl],
            fd: vec![z6; nl],
            fg: vec![z6; nl],
            ic: vec![Matrix6::zeros(); nl],
            m: vec![0.0; dof * dof],
            chol: vec![0.0; dof * dof],
            cz: vec![0.0; dof],
            dz: vec![0.0; dof],
            gz: vec![0.0; dof],
            tmp: vec![0.0; dof],
            jac: vec![z6; dof],
            jac_dot: vec![z6; dof],
            n_cols: vec![z6; dof],
            thrusters_b: vec![0.0; dof * model.vehicle.thrusters.len()],
            thrusters_b_current: false,
        }
    }
}

/// Index of the rotation axis (3 + axis) in a twist.
fn axis_index(a: crate::JointAxis) -> usize {
    match a {
        crate::JointAxis::Y => 4,
        crate::JointAxis::Z => 5,
    }
}

impl Dynamics {
    /// Dynamics of a validated vehicle, with the effects it switches on.
    ///
    /// # Errors
    /// What [`Vehicle::validate`] reports.
    pub fn new(vehicle: Vehicle) -> Result<Self, ModelError> {
        Self::with_scales(vehicle, 1.0, 1.0)
    }

    /// Dynamics with every link inertia (rigid and added mass) scaled by `inertia` and every drag
    /// term by `drag`: a controller's estimates `M̂ = s M` (so `Ĉ` follows from `M̂`), `D̂ = s D`.
    ///
    /// # Errors
    /// What [`Vehicle::validate`] reports, or [`ModelError::NotPositive`] for a scale ≤ 0.
    pub fn with_scales(vehicle: Vehicle, inertia: f64, drag: f64) -> Result<Self, ModelError> {
        vehicle.validate()?;
        if !(inertia > 0.0 && inertia.is_finite()) {
            return Err(ModelError::NotPositive {
                field: "inertia scale".into(),
                value: inertia,
            });
        }
        if !(drag >= 0.0 && drag.is_finite()) {
            return Err(ModelError::NotPositive {
                field: "drag scale".into(),
                value: drag,
            });
        }
        let h = vehicle.hydro;
        let inertia_m = vehicle
            .links
            .iter()
            .map(|l| {
                let mut m = link_rigid_inertia(l);
                if vehicle.effects.added_mass {
                    m += link_added_mass(l, h.rho, h.ca, h.alpha);
                }
                m * inertia
            })
            .collect();
        let rigid = vehicle
            .links
            .iter()
            .map(|l| link_rigid_inertia(l) * inertia)
            .collect();
        let added = vehicle
            .links
            .iter()
            .map(|l| {
                if vehicle.effects.added_mass {
                    link_added_mass(l, h.rho, h.ca, h.alpha) * inertia
                } else {
                    Matrix6::zeros()
                }
            })
            .collect();
        let nl = vehicle.links.len();
        let n = nl - 1;
        let dof = 6 + n;
        Ok(Self::from_model(Arc::new(DynamicsModel {
            n,
            dof,
            inertia: inertia_m,
            rigid,
            added,
            drag_scale: drag,
            vehicle,
        })))
    }

    /// Dynamics of a model built before (by [`Dynamics::new`] or [`Dynamics::with_scales`]),
    /// shared with it: a fresh workspace, nothing evaluated.
    ///
    /// ```
    /// use aiauv_model::{Dynamics, Vehicle};
    /// use std::sync::Arc;
    /// let mut a = Dynamics::new(Vehicle::paper(0.0)).unwrap();
    /// let mut b = Dynamics::from_model(Arc::clone(a.model()));
    /// assert!(Arc::ptr_eq(a.model(), b.model()));
    /// let q = [0.1; 8];
    /// assert_eq!(a.mass_matrix(&q).to_vec(), b.mass_matrix(&q).to_vec());
    /// ```
    pub fn from_model(model: Arc<DynamicsModel>) -> Self {
        let data = DynamicsData::new(&model);
        Self { model, data }
    }

    /// The static description, shared by every clone of these dynamics.
    pub fn model(&self) -> &Arc<DynamicsModel> {
        &self.model
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        self.model.vehicle()
    }
    /// Number of joints.
    pub fn n(&self) -> usize {
        self.model.n()
    }
    /// Degrees of freedom `6 + n`.
    pub fn dof(&self) -> usize {
        self.model.dof()
    }
    /// Link inertias `M_i` about the link frame origins (with the effects and scale applied).
    pub fn link_inertias(&self) -> &[Matrix6<f64>] {
        self.model.link_inertias()
    }

    /// Link twists `ν_i` (filled by [`Dynamics::evaluate`]).
    pub fn twists(&self) -> &[Vector6<f64>] {
        &self.data.nu
    }
    /// `J̇_i ζ` per link (filled by [`Dynamics::evaluate`]).
    pub fn bias_accelerations(&self) -> &[Vector6<f64>] {
        &self.data.bias
    }
    /// Absolute orientation of each link (filled by [`Dynamics::evaluate`]).
    pub fn link_orientations(&self) -> &[Matrix3<f64>] {
        &self.data.world
    }

    fn kinematics(&mut self, q: &[f64]) {
        self.data.thrusters_b_current = false;
        for i in 1..self.model.vehicle.links.len() {
            self.data.x[i] = JointTransform::new(
                self.model.vehicle.axes[i - 1],
                q[i - 1],
                self.model.vehicle.links[i - 1].length,
            );
        }
    }

    /// `M(q)` by composite rigid bodies, row-major `dof × dof`. Allocates nothing.
    pub fn mass_matrix(&mut self, q: &[f64]) -> &[f64] {
        self.kinematics(q);
        self.crba();
        &self.data.m
    }

    fn crba(&mut self) {
        let nl = self.model.vehicle.links.len();
        let dof = self.model.dof;
        self.data.ic.copy_from_slice(&self.model.inertia);
        for i in (1..nl).rev() {
            let up = self.data.x[i].inertia_to_parent(&self.data.ic[i]);
            self.data.ic[i - 1] += up;
        }
        for a in 0..6 {
            for b in 0..6 {
                self.data.m[a * dof + b] = self.data.ic[0][(a, b)];
            }
        }
        for i in 1..nl {
            let j = i - 1; // joint of body i
            let ax = axis_index(self.model.vehicle.axes[j]);
            let mut f: Vector6<f64> = self.data.ic[i].column(ax).into_owned();
            self.data.m[(6 + j) * dof + 6 + j] = f[ax];
            let mut k = i;
            while k > 0 {
                f = self.data.x[k].wrench_to_parent(&f);
                k -= 1;
                if k >= 1 {
                    let v = f[axis_index(self.model.vehicle.axes[k - 1])];
                    self.data.m[(6 + k - 1) * dof + 6 + j] = v;
                    self.data.m[(6 + j) * dof + 6 + k - 1] = v;
                }
            }
            for a in 0..6 {
                self.data.m[a * dof + 6 + j] = f[a];
                self.data.m[(6 + j) * dof + a] = f[a];
            }
        }
    }

    /// `M(q)` of the last evaluation, row-major.
    pub fn m(&self) -> &[f64] {
        &self.data.m
    }
    /// `C(q,ζ)ζ` of the last evaluation.
    pub fn c_zeta(&self) -> &[f64] {
        &self.data.cz
    }
    /// `D(q,ζ)ζ` of the last evaluation.
    pub fn d_zeta(&self) -> &[f64] {
        &self.data.dz
    }
    /// `g(q, Q)` of the last evaluation.
    pub fn g(&self) -> &[f64] {
        &self.data.gz
    }
}
