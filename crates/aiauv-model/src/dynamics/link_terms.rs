//! The hydrostatic and hydrodynamic terms of one link in its own frame: rigid-body inertia,
//! added mass (slender-body strip theory), gravity and buoyancy, and the strip drag in closed
//! form (the cross-flow integrals, with a Gauss–Legendre rule where the closed form loses
//! digits).

use crate::Link;
use crate::spatial::rigid_inertia;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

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
pub(super) fn link_restoring(l: &Link, h: &crate::Hydro, r: &Matrix3<f64>) -> Vector6<f64> {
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
