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

use crate::spatial::{JointTransform, Transform, ad, ad_matrix, coadjoint_neg, rigid_inertia};
use crate::{CurrentAt, Link, ModelError, Vehicle};
use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3, Vector6};

/// 12-point Gauss–Legendre nodes (positive half) and weights on [-1, 1].
const GL_X: [f64; 6] = [
    0.125_233_408_511_468_9,
    0.367_831_498_998_180_2,
    0.587_317_954_286_617_5,
    0.769_902_674_194_304_7,
    0.904_117_256_370_474_9,
    0.981_560_634_246_719_2,
];
const GL_W: [f64; 6] = [
    0.249_147_045_813_402_77,
    0.233_492_536_538_354_8,
    0.203_167_426_723_065_92,
    0.160_078_328_543_346_22,
    0.106_939_325_995_318_43,
    0.047_175_336_386_511_83,
];

/// The cross-flow integral is evaluated by Gauss–Legendre when the complex zeros `s* ± i e` of
/// `|v⊥(s)|²` lie outside the Bernstein ellipse of `[0, L]` with semi-major axis `FAR` (in half
/// lengths; ellipse parameter `FAR + √(FAR² − 1)` ≈ 5.83, so 12 points are exact to
/// ≈ 5.83⁻²⁴ ≈ 1e-18), and by the closed form inside it (where its cancellations are bounded).
const FAR: f64 = 3.0;

/// Rigid-body inertia of a link about its frame origin: a uniform solid cylinder about its
/// centre of mass (axis x) moved to `cg` by the parallel-axis theorem.
pub fn link_rigid_inertia(l: &Link) -> Matrix6<f64> {
    let (m, r, len) = (l.mass, l.radius, l.length);
    let ixx = 0.5 * m * r * r;
    let iyy = m * (3.0 * r * r + len * len) / 12.0;
    rigid_inertia(
        m,
        &l.cg,
        &Matrix3::from_diagonal(&Vector3::new(ixx, iyy, iyy)),
    )
}

/// Strip-theory added mass of a link about its frame origin (MODEL.md), `ρ π r² C_a` times the
/// integral over the physical length.
pub fn link_added_mass(l: &Link, rho: f64, ca: f64, alpha: f64) -> Matrix6<f64> {
    let k = rho * std::f64::consts::PI * l.radius * l.radius * ca;
    let (a, b, c) = (l.length, 0.5 * l.length * l.length, l.length.powi(3) / 3.0);
    let mut m = Matrix6::zeros();
    m[(0, 0)] = alpha * a;
    m[(1, 1)] = a;
    m[(2, 2)] = a;
    m[(1, 5)] = b;
    m[(5, 1)] = b;
    m[(2, 4)] = -b;
    m[(4, 2)] = -b;
    m[(4, 4)] = c;
    m[(5, 5)] = c;
    m * k
}

/// The restoring wrench of link `l` in its own frame (orientation `r` in the world, z up):
/// gravity `m g` at the centre of gravity and buoyancy `ρ V g` at the centre of buoyancy.
fn link_restoring(l: &Link, h: &crate::Hydro, r: &Matrix3<f64>) -> Vector6<f64> {
    let e = r.tr_mul(&Vector3::new(0.0, 0.0, -1.0));
    let (w, b) = (l.mass * h.gravity, h.rho * l.volume * h.gravity);
    let f = e * (b - w);
    let t = (l.cb * b - l.cg * w).cross(&e);
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

/// The resistive drag wrench `d(ν)` of one link (MODEL.md), in the link frame at its origin.
///
/// The cross-flow part `ρ r C_dC ∫_0^L (v⊥, s v⊥) |v⊥| ds` is [`cross_flow_integrals`]: exact
/// to rounding, kinks and near-kinks of `|v⊥| v⊥` included (measured against a high-precision
/// integration: within 8e-15 of the cross-flow wrench over 10⁶ random states). Allocates
/// nothing.
pub fn link_drag(l: &Link, h: &crate::Hydro, nu: &Vector6<f64>) -> Vector6<f64> {
    let (u, v, w, p, q, r) = (nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]);
    let (len, rad, rho) = (l.length, l.radius, h.rho);
    let pi = std::f64::consts::PI;
    let mut f = Vector6::zeros();
    f[0] += 0.5 * rho * pi * rad * rad * h.cd1 * u.abs() * u;
    f[3] += 0.5 * rho * pi * len * rad.powi(4) * h.cd4 * p.abs() * p;
    // Cross flow: v⊥(s) = (v + s r, w - s q) = a + s b.
    let (force, moment) = cross_flow_integrals(len, [v, w], [r, -q]);
    let k = rho * rad * h.cdc;
    f[1] += k * force[0];
    f[2] += k * force[1];
    f[4] -= k * moment[1];
    f[5] += k * moment[0];
    let kl = rho * rad * len * h.cdl * h.v_ref;
    f[0] += kl * h.beta * u;
    f[1] += kl * (v + 0.5 * len * r);
    f[2] += kl * (w - 0.5 * len * q);
    f[3] += kl * h.gamma * rad * rad * p;
    f[4] += kl * (-0.5 * len * w + len * len * q / 3.0);
    f[5] += kl * (0.5 * len * v + len * len * r / 3.0);
    f
}

/// `(∫_0^L |g(s)| g(s) ds, ∫_0^L s |g(s)| g(s) ds)` for the plane vector field `g(s) = a + s b`
/// (the strip velocity of a link), exact to rounding for every `a`, `b` and `L > 0`.
///
/// In the normalised station `x = s/L` and units `σ = |a|₁ + L |b|₁`, `g = σ (α + x β)` and
/// `|α + x β| = |β| ρ(t)` with `ρ(t) = √(t² + e²)`, `t = x − x*`: `x* = −α·β/|β|²` is the station
/// of minimum speed and `e = |α×β|/|β|²` the distance of the complex zeros `x* ± i e` of the
/// speed² from the real axis. Then (`I_k = ∫ t^k ρ dt` over `t ∈ [t₀, t₁] = [−x*, 1 − x*]`)
///
/// - `I₀ = ½ [t ρ] + ½ e² (asinh(t₁/e) − asinh(t₀/e))`,
/// - `I₁ = ⅓ [ρ³]`,
/// - `I₂ = ¼ [t ρ³] − ¼ e² I₀`,
///
/// and, with `g = c₀ + t β` (`c₀ = α − t₀ β` the part of `α` normal to `β`),
/// `∫ |g| g dx = |β| (c₀ I₀ + β I₁)` and `∫ x |g| g dx = |β| (c₀ (I₁ − t₀ I₀) + β (I₂ − t₀ I₁))`.
/// The differences are written without cancellation: the asinh difference as one asinh
/// (`(t₁ρ₀ − t₀ρ₁)/e²` of two same-sign terms when `x*` is on the link, the rationalised
/// `(t₁ + t₀)/(t₁ρ₀ + t₀ρ₁)` otherwise), `[ρ³]` and `[t ρ]` through `ρ₁² − ρ₀² = t₁ + t₀`; `e = 0`
/// (`g` passes through zero: the kink) gives `e² asinh(·/e) = 0`. What cancellation remains
/// (moments about `x*` shifted to the back end, `e²`-terms of `I₂`) grows with `|x*|` and `e`,
/// so the closed form is used only when the zeros are near the link, `ρ₀ + ρ₁ < 3` (inside the
/// Bernstein ellipse of semi-major axis 3 half-lengths); farther out the integrand is analytic
/// well beyond the link and 12-point Gauss–Legendre is exact to rounding. Pure translation
/// (`b = 0`) takes the quadrature branch. Allocates nothing.
pub fn cross_flow_integrals(len: f64, a: [f64; 2], b: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    let sigma = a[0].abs() + a[1].abs() + len * (b[0].abs() + b[1].abs());
    if sigma == 0.0 {
        return ([0.0; 2], [0.0; 2]);
    }
    let inv = 1.0 / sigma;
    let al = [a[0] * inv, a[1] * inv];
    let be = [b[0] * (len * inv), b[1] * (len * inv)];
    // Unit-interval integrals of |g| g and x |g| g (g = α + x β).
    let (fx, mx) = unit_cross_flow(al, be);
    let sf = sigma * sigma * len;
    let sm = sf * len;
    ([fx[0] * sf, fx[1] * sf], [mx[0] * sm, mx[1] * sm])
}

/// `(∫_0^1 |g| g dx, ∫_0^1 x |g| g dx)`, `g = α + x β`, for `|α|₁ + |β|₁ = 1`.
#[inline]
fn unit_cross_flow(al: [f64; 2], be: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    let aa = be[0] * be[0] + be[1] * be[1];
    // |α|, |β| ≤ 1: plain square roots cannot overflow (an underflowing square is far below
    // the rounding of the result).
    let f0 = (al[0] * al[0] + al[1] * al[1]).sqrt();
    let (g1, g2) = (al[0] + be[0], al[1] + be[1]);
    let f1 = (g1 * g1 + g2 * g2).sqrt();
    let sb = aa.sqrt();
    if f0 + f1 >= FAR * sb {
        // Zeros far from the link (or none): Gauss–Legendre on [0, 1].
        let (mut fy, mut fz, mut my, mut mz) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..GL_X.len() {
            for x in [0.5 - 0.5 * GL_X[k], 0.5 + 0.5 * GL_X[k]] {
                let (gy, gz) = (al[0] + x * be[0], al[1] + x * be[1]);
                let ws = 0.5 * GL_W[k] * (gy * gy + gz * gz).sqrt();
                fy += ws * gy;
                fz += ws * gz;
                my += ws * x * gy;
                mz += ws * x * gz;
            }
        }
        return ([fy, fz], [my, mz]);
    }
    // Closed form about the station of minimum speed (here aa > 0).
    let p = al[0] * be[0] + al[1] * be[1];
    let x = al[0] * be[1] - al[1] * be[0];
    let t0 = p / aa;
    let t1 = 1.0 + t0;
    let e = x.abs() / aa;
    let e2 = e * e;
    let (r0, r1) = (f0 / sb, f1 / sb);
    let sum = t1 + t0; // = ρ₁² − ρ₀², with t₁ − t₀ = 1
    let (trho, lam) = if t0 <= 0.0 && t1 >= 0.0 {
        // x* on the link: every term has one sign.
        let z = e2_asinh(e2, t1 * r0 - t0 * r1);
        (t1 * r1 - t0 * r0, z)
    } else {
        let z = e2 * (sum / (t1 * r0 + t0 * r1)).asinh();
        (sum * (t1 * t1 + t0 * t0 + e2) / (t1 * r1 + t0 * r0), z)
    };
    let i0 = 0.5 * (trho + lam);
    let i1 = sum * (r1 * r1 + r1 * r0 + r0 * r0) / (3.0 * (r1 + r0));
    let i2 = 0.25 * (t1 * r1 * r1 * r1 - t0 * r0 * r0 * r0) - 0.25 * e2 * i0;
    // g = c₀ + t β with c₀ = α − t₀ β ⊥ β, written as the exact perpendicular part of α.
    let c = [x / aa * be[1], -x / aa * be[0]];
    let j1 = sb * (i1 - t0 * i0); // ∫ x ρ
    let j2 = sb * (i2 - t0 * i1); // ∫ x t ρ
    let (i0, i1) = (sb * i0, sb * i1);
    (
        [c[0] * i0 + be[0] * i1, c[1] * i0 + be[1] * i1],
        [c[0] * j1 + be[0] * j2, c[1] * j1 + be[1] * j2],
    )
}

/// `e² asinh(n / e²)` for `n ≥ 0`, continuous at `e² = 0` (where it is 0).
#[inline]
fn e2_asinh(e2: f64, n: f64) -> f64 {
    let z = n / e2;
    if z.is_finite() { e2 * z.asinh() } else { 0.0 }
}

/// Rotation matrix of a unit quaternion `[w, x, y, z]` (normalised here): [`crate::quaternion::to_matrix`].
pub use crate::quaternion::to_matrix as quat_to_matrix;

/// The equations of motion of one vehicle, with their workspace.
#[derive(Debug, Clone)]
pub struct Dynamics {
    vehicle: Vehicle,
    n: usize,
    dof: usize,
    inertia: Vec<Matrix6<f64>>,
    /// The rigid and added-mass parts of `inertia` (each scaled), for the relative-velocity
    /// terms in a current.
    rigid: Vec<Matrix6<f64>>,
    added: Vec<Matrix6<f64>>,
    drag_scale: f64,
    /// Whether the last evaluation was in a current (`az` holds its force).
    current_on: bool,
    fa: Vec<Vector6<f64>>,
    az: Vec<f64>,
    // Workspace.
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
        let z6 = Vector6::zeros();
        Ok(Self {
            n,
            dof,
            inertia: inertia_m,
            rigid,
            added,
            drag_scale: drag,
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
            thrusters_b: vec![0.0; dof * vehicle.thrusters.len()],
            thrusters_b_current: false,
            vehicle,
        })
    }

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

    /// Frame of link `i` relative to link `i - 1` at the last evaluation (`i ≥ 1`).
    pub fn transform(&self, i: usize) -> Transform {
        self.x[i].to_transform()
    }
    /// Link twists `ν_i` (filled by [`Dynamics::evaluate`]).
    pub fn twists(&self) -> &[Vector6<f64>] {
        &self.nu
    }
    /// `J̇_i ζ` per link (filled by [`Dynamics::evaluate`]).
    pub fn bias_accelerations(&self) -> &[Vector6<f64>] {
        &self.bias
    }
    /// Absolute orientation of each link (filled by [`Dynamics::evaluate`]).
    pub fn link_orientations(&self) -> &[Matrix3<f64>] {
        &self.world
    }

    fn kinematics(&mut self, q: &[f64]) {
        self.thrusters_b_current = false;
        for i in 1..self.vehicle.links.len() {
            self.x[i] = JointTransform::new(
                self.vehicle.axes[i - 1],
                q[i - 1],
                self.vehicle.links[i - 1].length,
            );
        }
    }

    /// `M(q)` by composite rigid bodies, row-major `dof × dof`. Allocates nothing.
    pub fn mass_matrix(&mut self, q: &[f64]) -> &[f64] {
        self.kinematics(q);
        self.crba();
        &self.m
    }

    fn crba(&mut self) {
        let nl = self.vehicle.links.len();
        let dof = self.dof;
        self.ic.copy_from_slice(&self.inertia);
        for i in (1..nl).rev() {
            let up = self.x[i].inertia_to_parent(&self.ic[i]);
            self.ic[i - 1] += up;
        }
        for a in 0..6 {
            for b in 0..6 {
                self.m[a * dof + b] = self.ic[0][(a, b)];
            }
        }
        for i in 1..nl {
            let j = i - 1; // joint of body i
            let ax = axis_index(self.vehicle.axes[j]);
            let mut f: Vector6<f64> = self.ic[i].column(ax).into_owned();
            self.m[(6 + j) * dof + 6 + j] = f[ax];
            let mut k = i;
            while k > 0 {
                f = self.x[k].wrench_to_parent(&f);
                k -= 1;
                if k >= 1 {
                    let v = f[axis_index(self.vehicle.axes[k - 1])];
                    self.m[(6 + k - 1) * dof + 6 + j] = v;
                    self.m[(6 + j) * dof + 6 + k - 1] = v;
                }
            }
            for a in 0..6 {
                self.m[a * dof + 6 + j] = f[a];
                self.m[(6 + j) * dof + a] = f[a];
            }
        }
    }

    /// Evaluates every term of (37) at base attitude `quat = [w, x, y, z]`, joint angles `q` and
    /// generalised velocity `ζ`: `M`, `Cζ`, `Dζ`, `g`. Allocates nothing.
    pub fn evaluate(&mut self, quat: &[f64], q: &[f64], zeta: &[f64]) {
        debug_assert_eq!(q.len(), self.n);
        debug_assert_eq!(zeta.len(), self.dof);
        self.current_on = false;
        self.link_kinematics(quat, q, zeta);
        let nl = self.vehicle.links.len();
        let h = self.vehicle.hydro;
        let fx = self.vehicle.effects;
        for i in 0..nl {
            let mi = &self.inertia[i];
            self.fc[i] = mi * self.bias[i] + coadjoint_neg(&self.nu[i], &(mi * self.nu[i]));
            let l = &self.vehicle.links[i];
            self.fd[i] = if fx.drag {
                link_drag(l, &h, &self.nu[i]) * self.drag_scale
            } else {
                Vector6::zeros()
            };
            self.fg[i] = if fx.restoring {
                link_restoring(l, &h, &self.world[i])
            } else {
                Vector6::zeros()
            };
        }
        Self::backward(&self.vehicle, &self.x, &mut self.fc, &mut self.cz);
        Self::backward(&self.vehicle, &self.x, &mut self.fd, &mut self.dz);
        Self::backward(&self.vehicle, &self.x, &mut self.fg, &mut self.gz);
        self.crba();
    }

    /// Transforms, link twists `ν_i`, bias accelerations `J̇_i ζ` and link orientations.
    fn link_kinematics(&mut self, quat: &[f64], q: &[f64], zeta: &[f64]) {
        let nl = self.vehicle.links.len();
        self.kinematics(q);
        self.world[0] = quat_to_matrix(quat);
        self.nu[0] = Vector6::from_column_slice(&zeta[..6]);
        self.bias[0] = Vector6::zeros();
        for i in 1..nl {
            let ax = axis_index(self.vehicle.axes[i - 1]);
            let qd = zeta[6 + i - 1];
            let mut s = Vector6::zeros();
            s[ax] = qd;
            let nu = self.x[i].twist_to_child(&self.nu[i - 1]) + s;
            self.bias[i] = self.x[i].twist_to_child(&self.bias[i - 1]) + ad(&nu, &s);
            self.nu[i] = nu;
            self.world[i] = self.world[i - 1] * self.x[i].to_transform().r;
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
        debug_assert_eq!(q.len(), self.n);
        debug_assert_eq!(zeta.len(), self.dof);
        self.current_on = true;
        self.link_kinematics(quat, q, zeta);
        let nl = self.vehicle.links.len();
        let h = self.vehicle.hydro;
        let fx = self.vehicle.effects;
        for i in 0..nl {
            let rt = self.world[i].transpose();
            let (vc, rate, acc) = (rt * c.velocity, rt * c.rate, rt * c.acceleration);
            let nu = self.nu[i];
            let omega = Vector3::new(nu[3], nu[4], nu[5]);
            let nu_r = nu - Vector6::new(vc.x, vc.y, vc.z, 0.0, 0.0, 0.0);
            let cdot = rate - omega.cross(&vc);
            let cdot = Vector6::new(cdot.x, cdot.y, cdot.z, 0.0, 0.0, 0.0);
            let (mi, mrb, ma) = (&self.inertia[i], &self.rigid[i], &self.added[i]);
            self.fc[i] = mi * self.bias[i]
                + coadjoint_neg(&nu, &(mrb * nu))
                + coadjoint_neg(&nu_r, &(ma * nu_r));
            let l = &self.vehicle.links[i];
            let fk = acc * (h.rho * l.volume);
            let mk = l.cb.cross(&fk);
            self.fa[i] = ma * cdot + Vector6::new(fk.x, fk.y, fk.z, mk.x, mk.y, mk.z);
            self.fd[i] = if fx.drag {
                link_drag(l, &h, &nu_r) * self.drag_scale
            } else {
                Vector6::zeros()
            };
            self.fg[i] = if fx.restoring {
                link_restoring(l, &h, &self.world[i])
            } else {
                Vector6::zeros()
            };
        }
        Self::backward(&self.vehicle, &self.x, &mut self.fc, &mut self.cz);
        Self::backward(&self.vehicle, &self.x, &mut self.fd, &mut self.dz);
        Self::backward(&self.vehicle, &self.x, &mut self.fg, &mut self.gz);
        Self::backward(&self.vehicle, &self.x, &mut self.fa, &mut self.az);
        self.crba();
    }

    /// The generalised force `f_c` of the accelerating current at the last evaluation (zero
    /// after [`Dynamics::evaluate`], in still water).
    pub fn current_force(&self) -> Option<&[f64]> {
        self.current_on.then_some(&self.az[..])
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

    /// The matrix `C(q, ζ)` of (37) (left-hand-side convention, `M ζ̇ + C ζ + D ζ + g = τ`),
    /// row-major `dof × dof` into `out`, at joint angles `q` and generalised velocity
    /// `ζ = (v, ω, q̇)`:
    ///
    /// `C(q, ζ) = Σ_i J_iᵀ ( M_i J̇_i + (M_i ad_{ν_i} − ad_{ν_i}ᵀ M_i) J_i )`,
    ///
    /// with `J_i` the Jacobian of link `i` (`ν_i = J_i ζ`), `J̇_i = Σ_k (∂J_i/∂q_k) q̇_k` its rate
    /// along `q̇`, `M_i` the link inertia (rigid + added mass, with the scale of
    /// [`Dynamics::with_scales`]) and `ad_ν x = ν × x` the motion cross product
    /// ([`crate::spatial::ad`]: `ad_ν = [[ω×, v×], [0, ω×]]` for `ν = (v, ω)`). Because
    /// `ad_ν ν = 0`,
    ///
    /// - `C(q, ζ) ζ = Σ_i J_iᵀ (M_i J̇_i ζ − ad_{ν_i}ᵀ M_i ν_i)`, the Kirchhoff form of MODEL.md,
    ///   i.e. [`Dynamics::c_zeta`] (Munk moments of the added mass included);
    /// - `Ṁ − 2C = Σ_i (J̇_iᵀ M_i J_i − J_iᵀ M_i J̇_i) − 2 Σ_i J_iᵀ (M_i ad_{ν_i} − (M_i ad_{ν_i})ᵀ) J_i`
    ///   is skew-symmetric as a matrix (with `Ṁ = dM(q)/dt = Σ_i (J̇_iᵀ M_i J_i + J_iᵀ M_i J̇_i)`),
    ///   not only along `ζ`;
    /// - `C` is linear in `ζ` (both `J̇_i` and `ad_{ν_i}` are) and in the link inertias, so the
    ///   estimate `M̂ = s M` gives `Ĉ = s C`.
    ///
    /// `C` with these properties is not unique; this is the factorisation above. `J_i` and `J̇_i`
    /// are built by the recursion `J_{i+1} = X_i J_i + s_i e_{6+i}ᵀ`,
    /// `J̇_{i+1} = X_i J̇_i − q̇_i ad_{s_i} J_{i+1}` (`X_i = Ad_{g_i⁻¹}`, `s_i` the joint's unit
    /// twist), in O(n³) work. Needs no prior [`Dynamics::evaluate`] and leaves the results of the
    /// last one untouched. Allocates nothing (workspace in `self`).
    ///
    /// ```
    /// use aiauv_model::{Dynamics, Vehicle};
    /// let mut d = Dynamics::new(Vehicle::paper(-0.0425)).unwrap();
    /// let quat = [0.9, 0.1, -0.3, 0.2];
    /// let q = [0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6, -0.1];
    /// let zeta = [
    ///     0.1, -0.2, 0.3, 0.05, -0.1, 0.2, 0.3, -0.3, 0.2, 0.1, -0.2, 0.4, 0.1, -0.1,
    /// ];
    /// d.evaluate(&quat, &q, &zeta);
    /// let dof = d.dof();
    /// let mut c = vec![0.0; dof * dof];
    /// d.coriolis_matrix(&q, &zeta, &mut c);
    /// let scale = d.c_zeta().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    /// for r in 0..dof {
    ///     let c_zeta_r: f64 = (0..dof).map(|k| c[r * dof + k] * zeta[k]).sum();
    ///     assert!((c_zeta_r - d.c_zeta()[r]).abs() <= 1e-13 * scale);
    /// }
    /// ```
    pub fn coriolis_matrix(&mut self, q: &[f64], zeta: &[f64], out: &mut [f64]) {
        let (nl, dof) = (self.vehicle.links.len(), self.dof);
        assert_eq!(q.len(), self.n, "coriolis_matrix: q has the wrong length");
        assert_eq!(zeta.len(), dof, "coriolis_matrix: ζ has the wrong length");
        assert_eq!(
            out.len(),
            dof * dof,
            "coriolis_matrix: out is not dof × dof"
        );
        out.iter_mut().for_each(|v| *v = 0.0);
        let (jac, jac_dot, n_cols) = (&mut self.jac, &mut self.jac_dot, &mut self.n_cols);
        // Link 1: J = [I_6 0], J̇ = 0.
        for (c, (j, jd)) in jac.iter_mut().zip(jac_dot.iter_mut()).enumerate() {
            *j = Vector6::zeros();
            if c < 6 {
                j[c] = 1.0;
            }
            *jd = Vector6::zeros();
        }
        let mut nu = Vector6::from_column_slice(&zeta[..6]);
        for i in 0..nl {
            // Columns beyond the joints of links 1..=i are zero.
            let m = 6 + i;
            if i >= 1 {
                let axis = self.vehicle.axes[i - 1];
                let x = JointTransform::new(axis, q[i - 1], self.vehicle.links[i - 1].length);
                let mut s = Vector6::zeros();
                s[axis_index(axis)] = 1.0;
                let qd = zeta[6 + i - 1];
                for c in 0..m - 1 {
                    jac[c] = x.twist_to_child(&jac[c]);
                    jac_dot[c] = x.twist_to_child(&jac_dot[c]) - ad(&s, &jac[c]) * qd;
                }
                // The new column s: ad_s s = 0, and s is constant.
                jac[m - 1] = s;
                jac_dot[m - 1] = Vector6::zeros();
                nu = x.twist_to_child(&nu) + s * qd;
            }
            let mi = &self.inertia[i];
            let mad = mi * ad_matrix(&nu);
            let k = mad - mad.transpose();
            for c in 0..m {
                n_cols[c] = mi * jac_dot[c] + k * jac[c];
            }
            for r in 0..m {
                let row = &mut out[r * dof..r * dof + m];
                for (c, o) in row.iter_mut().enumerate() {
                    *o += jac[r].dot(&n_cols[c]);
                }
            }
        }
    }

    /// `M(q)` of the last evaluation, row-major.
    pub fn m(&self) -> &[f64] {
        &self.m
    }
    /// `C(q,ζ)ζ` of the last evaluation.
    pub fn c_zeta(&self) -> &[f64] {
        &self.cz
    }
    /// `D(q,ζ)ζ` of the last evaluation.
    pub fn d_zeta(&self) -> &[f64] {
        &self.dz
    }
    /// `g(q, Q)` of the last evaluation.
    pub fn g(&self) -> &[f64] {
        &self.gz
    }

    /// Cholesky factor of `M` into the workspace.
    fn factor(&mut self) -> Result<(), ModelError> {
        self.chol.copy_from_slice(&self.m);
        crate::linalg::cholesky_in_place(&mut self.chol, self.dof).map_err(|(j, value)| {
            ModelError::NotPositive {
                field: format!("pivot {j} of the mass matrix"),
                value,
            }
        })
    }

    fn solve_in_place(&self, b: &mut [f64]) {
        crate::linalg::cholesky_solve(&self.chol, self.dof, b);
    }

    /// Forward dynamics at the last evaluation: `ζ̇ = M⁻¹ (τ - Cζ - Dζ - g)` with the generalised
    /// force `τ` (length `6 + n`), plus `f_c` after [`Dynamics::evaluate_in_current`] in a
    /// current. Allocates nothing.
    ///
    /// # Errors
    /// [`ModelError::NotPositive`] if `M` is not numerically positive definite.
    pub fn forward(&mut self, tau: &[f64], zeta_dot: &mut [f64]) -> Result<(), ModelError> {
        self.factor()?;
        for i in 0..self.dof {
            zeta_dot[i] = tau[i] - self.cz[i] - self.dz[i] - self.gz[i];
        }
        if self.current_on {
            for i in 0..self.dof {
                zeta_dot[i] += self.az[i];
            }
        }
        self.solve_in_place(zeta_dot);
        Ok(())
    }

    /// Solves `M x = b` in place with `M` of the last evaluation (after [`Dynamics::forward`] or
    /// [`Dynamics::factorize`]).
    pub fn solve(&self, b: &mut [f64]) {
        self.solve_in_place(b);
    }

    /// Factorises `M` of the last evaluation.
    ///
    /// # Errors
    /// As [`Dynamics::forward`].
    pub fn factorize(&mut self) -> Result<(), ModelError> {
        self.factor()
    }

    /// The lower-right `n × n` block of `M⁻¹` (row-major into `out`), after [`Dynamics::factorize`].
    pub fn minv_qq(&mut self, out: &mut [f64]) {
        let n = self.n;
        for j in 0..n {
            self.tmp.iter_mut().for_each(|v| *v = 0.0);
            self.tmp[6 + j] = 1.0;
            let mut t = std::mem::take(&mut self.tmp);
            self.solve_in_place(&mut t);
            for i in 0..n {
                out[i * n + j] = t[6 + i];
            }
            self.tmp = t;
        }
    }

    /// The Schur complement `S = M_qq - M_qb M_bb⁻¹ M_bq` of the base block of `M` (row-major
    /// `n × n` into `out`), at the last evaluation. `S⁻¹` is the lower-right block of `M⁻¹`, so
    /// `M_inv,q⁻¹ = S` needs no inversion. Allocates nothing.
    ///
    /// # Errors
    /// [`ModelError::NotPositive`] if the base block is singular.
    pub fn joint_schur_complement(&self, out: &mut [f64]) -> Result<(), ModelError> {
        let (d, n) = (self.dof, self.n);
        let mbb = nalgebra::Matrix6::from_fn(|a, b| self.m[a * d + b]);
        let ch = mbb.cholesky().ok_or_else(|| ModelError::NotPositive {
            field: "base block of the mass matrix".into(),
            value: 0.0,
        })?;
        for j in 0..n {
            let col = Vector6::from_fn(|a, _| self.m[a * d + 6 + j]);
            let z = ch.solve(&col);
            for i in 0..n {
                let mut s = self.m[(6 + i) * d + 6 + j];
                for a in 0..6 {
                    s -= self.m[(6 + i) * d + a] * z[a];
                }
                out[i * n + j] = s;
            }
        }
        Ok(())
    }

    /// `S x` with `S = M_qq - M_qb M_bb⁻¹ M_bq`, from the Cholesky factor of the last
    /// [`Dynamics::factorize`]: the joint block `L_qq` of `L` satisfies `S = L_qq L_qqᵀ`, so no
    /// further factorisation is needed. Allocates nothing.
    pub fn apply_joint_schur(&self, x: &[f64], out: &mut [f64]) {
        let (d, n) = (self.dof, self.n);
        let l = |i: usize, j: usize| self.chol[(6 + i) * d + 6 + j];
        // t = L_qqᵀ x, then out = L_qq t.
        for i in 0..n {
            out[i] = (i..n).map(|k| l(k, i) * x[k]).sum();
        }
        for i in (0..n).rev() {
            out[i] = (0..=i).map(|k| l(i, k) * out[k]).sum();
        }
    }

    /// `B(q)`: column `k` is the generalised force of a unit thrust of thruster `k`
    /// (row-major `dof × m` into `out`). Uses the transforms of the last evaluation, and is
    /// computed once for them. Allocates nothing.
    pub fn thruster_matrix(&mut self, out: &mut [f64]) {
        if !self.thrusters_b_current {
            let mut b = std::mem::take(&mut self.thrusters_b);
            self.compute_thruster_matrix(&mut b);
            self.thrusters_b = b;
            self.thrusters_b_current = true;
        }
        out[..self.thrusters_b.len()].copy_from_slice(&self.thrusters_b);
    }

    fn compute_thruster_matrix(&self, out: &mut [f64]) {
        let m = self.vehicle.thrusters.len();
        let d = self.dof;
        for (k, t) in self.vehicle.thrusters.iter().enumerate() {
            let mo = t.position.cross(&t.direction);
            let mut f = Vector6::new(
                t.direction.x,
                t.direction.y,
                t.direction.z,
                mo.x,
                mo.y,
                mo.z,
            );
            for row in 0..d {
                out[row * m + k] = 0.0;
            }
            let mut i = t.link;
            while i > 0 {
                out[(6 + i - 1) * m + k] = f[axis_index(self.vehicle.axes[i - 1])];
                f = self.x[i].wrench_to_parent(&f);
                i -= 1;
            }
            for a in 0..6 {
                out[a * m + k] = f[a];
            }
        }
    }

    /// Total momentum (rigid + added mass) in the inertial frame: `(P, L)` with `L` about the
    /// inertial origin, for base position `p` and the state of the last evaluation.
    pub fn momentum_world(&self, p: &Vector3<f64>, zeta: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        let d = self.dof;
        let mut h = [0.0; 6];
        for (a, ha) in h.iter_mut().enumerate() {
            *ha = (0..d).map(|b| self.m[a * d + b] * zeta[b]).sum();
        }
        let r = self.world[0];
        let pw = r * Vector3::new(h[0], h[1], h[2]);
        let lw = r * Vector3::new(h[3], h[4], h[5]) + p.cross(&pw);
        (pw, lw)
    }

    /// Kinetic energy `½ ζᵀ M ζ` of the last evaluation.
    pub fn kinetic_energy(&self, zeta: &[f64]) -> f64 {
        let d = self.dof;
        let mut e = 0.0;
        for a in 0..d {
            for b in 0..d {
                e += zeta[a] * self.m[a * d + b] * zeta[b];
            }
        }
        0.5 * e
    }

    /// Joint torques that give the joint accelerations `qdd` at the state of the last evaluation
    /// with no thrust (in the current of the last evaluation, if any), and the resulting base
    /// acceleration (floating-base inverse dynamics:
    /// `M_bb v̇_b = -(M_bq q̈ + h_b)`, `τ_q = M_qb v̇_b + M_qq q̈ + h_q`). Allocates nothing.
    ///
    /// # Errors
    /// [`ModelError::NotPositive`] if the base block of `M` is singular.
    pub fn joint_torques_for(
        &self,
        qdd: &[f64],
        tau_q: &mut [f64],
        base_acc: &mut [f64],
    ) -> Result<(), ModelError> {
        let (d, n) = (self.dof, self.n);
        let mbb = nalgebra::Matrix6::from_fn(|a, b| self.m[a * d + b]);
        let mut rhs = Vector6::zeros();
        for a in 0..6 {
            let mut s = self.cz[a] + self.dz[a] + self.gz[a];
            if self.current_on {
                s -= self.az[a];
            }
            for j in 0..n {
                s += self.m[a * d + 6 + j] * qdd[j];
            }
            rhs[a] = -s;
        }
        let ch = mbb.cholesky().ok_or_else(|| ModelError::NotPositive {
            field: "base block of the mass matrix".into(),
            value: 0.0,
        })?;
        let ab = ch.solve(&rhs);
        base_acc.copy_from_slice(ab.as_slice());
        for i in 0..n {
            let r = 6 + i;
            let mut s = self.cz[r] + self.dz[r] + self.gz[r];
            if self.current_on {
                s -= self.az[r];
            }
            for a in 0..6 {
                s += self.m[r * d + a] * ab[a];
            }
            for j in 0..n {
                s += self.m[r * d + 6 + j] * qdd[j];
            }
            tau_q[i] = s;
        }
        Ok(())
    }

    /// The link Jacobians `J_i` (6 × dof) at `q`, from their definition (diagnostics; allocates).
    pub fn jacobians(&mut self, q: &[f64]) -> Vec<DMatrix<f64>> {
        self.kinematics(q);
        let nl = self.vehicle.links.len();
        let mut out = Vec::with_capacity(nl);
        let mut j = DMatrix::zeros(6, self.dof);
        for a in 0..6 {
            j[(a, a)] = 1.0;
        }
        out.push(j.clone());
        for i in 1..nl {
            let ad = self.x[i].to_transform().ad_inv_matrix();
            let mut next = DMatrix::from_fn(6, 6, |r, c| ad[(r, c)]) * &j;
            next[(axis_index(self.vehicle.axes[i - 1]), 6 + i - 1)] += 1.0;
            out.push(next.clone());
            j = next;
        }
        out
    }
}
