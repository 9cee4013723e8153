//! One evaluation of (37): the kinematics of every link, then `M`, `Cζ`, `Dζ`, `g` by composite
//! rigid bodies and Newton–Euler, in still water or relative to a current.

use super::link_terms::{link_drag, link_restoring};
use super::{Dynamics, axis_index, quat_to_matrix};
use crate::spatial::{JointTransform, ad, coadjoint_neg};
use crate::{CurrentAt, Vehicle};
use nalgebra::{Vector3, Vector6};

impl Dynamics {
    /// Evaluates every term of (37) at base attitude `quat = [w, x, y, z]`, joint angles `q` and
    /// generalised velocity `ζ`: `M`, `Cζ`, `Dζ`, `g`. Allocates nothing.
    pub fn evaluate(&mut self, quat: &[f64], q: &[f64], zeta: &[f64]) {
        debug_assert_eq!(q.len(), self.model.n);
        debug_assert_eq!(zeta.len(), self.model.dof);
        self.data.current_on = false;
        self.link_kinematics(quat, q, zeta);
        let nl = self.model.vehicle.links.len();
        let h = self.model.vehicle.hydro;
        let fx = self.model.vehicle.effects;
        for i in 0..nl {
            let mi = &self.model.inertia[i];
            self.data.fc[i] =
                mi * self.data.bias[i] + coadjoint_neg(&self.data.nu[i], &(mi * self.data.nu[i]));
            let l = &self.model.vehicle.links[i];
            self.data.fd[i] = if fx.drag {
                link_drag(l, &h, &self.data.nu[i]) * self.model.drag_scale
            } else {
                Vector6::zeros()
            };
            self.data.fg[i] = if fx.restoring {
                link_restoring(l, &h, &self.data.world[i])
            } else {
                Vector6::zeros()
            };
        }
        self.link_terms_to_joints();
        self.crba();
    }

    /// Transforms, link twists `ν_i`, bias accelerations `J̇_i ζ` and link orientations.
    fn link_kinematics(&mut self, quat: &[f64], q: &[f64], zeta: &[f64]) {
        let nl = self.model.vehicle.links.len();
        self.kinematics(q);
        self.data.world[0] = quat_to_matrix(quat);
        self.data.nu[0] = Vector6::from_column_slice(&zeta[..6]);
        self.data.bias[0] = Vector6::zeros();
        for i in 1..nl {
            let ax = axis_index(self.model.vehicle.axes[i - 1]);
            let qd = zeta[6 + i - 1];
            let mut s = Vector6::zeros();
            s[ax] = qd;
            let nu = self.data.x[i].twist_to_child(&self.data.nu[i - 1]) + s;
            self.data.bias[i] = self.data.x[i].twist_to_child(&self.data.bias[i - 1]) + ad(&nu, &s);
            self.data.nu[i] = nu;
            self.data.world[i] = self.data.world[i - 1] * self.data.x[i].to_transform().r;
        }
    }

    /// Evaluates every term of the equations of motion in an ocean current `c` (world frame, at
    /// this instant): the rigid-body terms on the link twists `ν_i`, the hydrodynamic ones on
    /// the twists relative to the water `ν_r,i = ν_i − (R_iᵀ v_c, 0)`, and the force of the
    /// accelerating water (docs/current.md, after Fossen 2021, Sec. 10.3):
    ///
    /// `M ζ̇ + C_r ζ + D_r ζ + g = τ + f_c`, with `M` as in still water and, per link,
    ///
    /// - `C_r`: `Σ J_iᵀ ( M_i J̇_i ζ − ad_{ν_i}ᵀ M_RB,i ν_i − ad_{ν_r,i}ᵀ M_A,i ν_r,i )`
    ///   ([`Dynamics::c_zeta`]),
    /// - `D_r`: `Σ J_iᵀ d_i(ν_r,i)` ([`Dynamics::d_zeta`]),
    /// - `f_c = Σ J_iᵀ ( M_A,i ċ_i + ρ V_i (a_i, r_b,i × a_i) )` ([`Dynamics::current_force`]):
    ///   `ċ_i = (R_iᵀ v̇_c − ω_i × R_iᵀ v_c, 0)` the rate of the current twist in the link frame
    ///   (so that `M_A,i ν̇_r,i = M_A,i (J_i ζ̇ + J̇_i ζ − ċ_i)`), and the Froude–Krylov force of
    ///   the pressure gradient `−∇p = ρ Dv_c/Dt` that accelerates the displaced water,
    ///   `a_i = R_iᵀ Dv_c/Dt`, acting at the centre of buoyancy.
    ///
    /// Still water ([`CurrentAt::is_still`]) is [`Dynamics::evaluate`] itself: the same
    /// numbers, bit for bit. [`Dynamics::forward`] then solves with `f_c`. Allocates nothing.
    ///
    /// ```
    /// use aiauv_model::{CurrentAt, Dynamics, Vehicle};
    /// use nalgebra::Vector3;
    /// let mut d = Dynamics::new(Vehicle::paper(0.0)).unwrap();
    /// let quat = [1.0, 0.0, 0.0, 0.0];
    /// // The vehicle straight and drifting with a 0.2 m/s current along x: no relative motion,
    /// // so no hydrodynamic force at all (and, neutrally buoyant with z_g = 0, no restoring).
    /// let mut zeta = [0.0; 14];
    /// zeta[0] = 0.2;
    /// let c = CurrentAt::uniform(Vector3::new(0.2, 0.0, 0.0), Vector3::zeros());
    /// d.evaluate_in_current(&quat, &[0.0; 8], &zeta, &c);
    /// let mut acc = [1.0; 14];
    /// d.forward(&[0.0; 14], &mut acc).unwrap();
    /// assert!(acc.iter().all(|a| a.abs() < 1e-12));
    /// ```
    pub fn evaluate_in_current(&mut self, quat: &[f64], q: &[f64], zeta: &[f64], c: &CurrentAt) {
        if c.is_still() {
            self.evaluate(quat, q, zeta);
            return;
        }
        debug_assert_eq!(q.len(), self.model.n);
        debug_assert_eq!(zeta.len(), self.model.dof);
        self.data.current_on = true;
        self.link_kinematics(quat, q, zeta);
        let nl = self.model.vehicle.links.len();
        let h = self.model.vehicle.hydro;
        let fx = self.model.vehicle.effects;
        for i in 0..nl {
            let rt = self.data.world[i].transpose();
            let (vc, rate, acc) = (rt * c.velocity, rt * c.rate, rt * c.acceleration);
            let nu = self.data.nu[i];
            let omega = Vector3::new(nu[3], nu[4], nu[5]);
            let nu_r = nu - Vector6::new(vc.x, vc.y, vc.z, 0.0, 0.0, 0.0);
            let cdot = rate - omega.cross(&vc);
            let cdot = Vector6::new(cdot.x, cdot.y, cdot.z, 0.0, 0.0, 0.0);
            let (mi, mrb, ma) = (
                &self.model.inertia[i],
                &self.model.rigid[i],
                &self.model.added[i],
            );
            self.data.fc[i] = mi * self.data.bias[i]
                + coadjoint_neg(&nu, &(mrb * nu))
                + coadjoint_neg(&nu_r, &(ma * nu_r));
            let l = &self.model.vehicle.links[i];
            let fk = acc * (h.rho * l.volume);
            let mk = l.cb.cross(&fk);
            self.data.fa[i] = ma * cdot + Vector6::new(fk.x, fk.y, fk.z, mk.x, mk.y, mk.z);
            self.data.fd[i] = if fx.drag {
                link_drag(l, &h, &nu_r) * self.model.drag_scale
            } else {
                Vector6::zeros()
            };
            self.data.fg[i] = if fx.restoring {
                link_restoring(l, &h, &self.data.world[i])
            } else {
                Vector6::zeros()
            };
        }
        self.link_terms_to_joints();
        Self::backward(
            &self.model.vehicle,
            &self.data.x,
            &mut self.data.fa,
            &mut self.data.az,
        );
        self.crba();
    }

    /// The generalised force `f_c` of the accelerating current at the last evaluation (zero
    /// after [`Dynamics::evaluate`], in still water).
    pub fn current_force(&self) -> Option<&[f64]> {
        self.data.current_on.then_some(&self.data.az[..])
    }

    /// The link wrenches of `Cζ`, `Dζ` and `g` carried down the chain onto the generalised
    /// coordinates (`backward` each).
    fn link_terms_to_joints(&mut self) {
        let (v, d) = (&self.model.vehicle, &mut self.data);
        Self::backward(v, &d.x, &mut d.fc, &mut d.cz);
        Self::backward(v, &d.x, &mut d.fd, &mut d.dz);
        Self::backward(v, &d.x, &mut d.fg, &mut d.gz);
    }

    /// `Σ J_iᵀ f_i` by accumulating the wrenches towards the base (overwrites `f`).
    fn backward(v: &Vehicle, x: &[JointTransform], f: &mut [Vector6<f64>], out: &mut [f64]) {
        for i in (1..f.len()).rev() {
            out[6 + i - 1] = f[i][axis_index(v.axes[i - 1])];
            let up = x[i].wrench_to_parent(&f[i]);
            f[i - 1] += up;
        }
        out[..6].copy_from_slice(f[0].as_slice());
    }
}
