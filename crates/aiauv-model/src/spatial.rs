//! Spatial algebra for body-frame twists `ν = (v, ω)` and wrenches `f = (F, τ)`, both expressed in
//! a body frame at its origin (linear part first, as in ζ = (v, ω, q̇)).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// `[a]×`, the cross-product matrix.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// A rigid transform: the pose of a child frame in its parent frame (rotation `r`, origin `p`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Orientation of the child frame in the parent frame.
    pub r: Matrix3<f64>,
    /// Origin of the child frame in the parent frame.
    pub p: Vector3<f64>,
}

impl Transform {
    /// The identity.
    pub fn identity() -> Self {
        Self {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        }
    }

    /// `Ad_{g⁻¹} ν`: a twist of the parent, expressed in the child frame at the child origin.
    #[inline]
    pub fn twist_to_child(&self, nu: &Vector6<f64>) -> Vector6<f64> {
        let v = nu.fixed_rows::<3>(0);
        let w = nu.fixed_rows::<3>(3);
        let vc = self.r.tr_mul(&(v + w.cross(&self.p)));
        let wc = self.r.tr_mul(&w.into_owned());
        Vector6::new(vc.x, vc.y, vc.z, wc.x, wc.y, wc.z)
    }

    /// `Ad_{g⁻¹}ᵀ f`: a wrench on the child (child frame), expressed in the parent frame at the
    /// parent origin.
    #[inline]
    pub fn wrench_to_parent(&self, f: &Vector6<f64>) -> Vector6<f64> {
        let fp = self.r * f.fixed_rows::<3>(0);
        let tp = self.r * f.fixed_rows::<3>(3) + self.p.cross(&fp);
        Vector6::new(fp.x, fp.y, fp.z, tp.x, tp.y, tp.z)
    }

    /// The 6×6 matrix of [`Transform::twist_to_child`].
    pub fn ad_inv_matrix(&self) -> Matrix6<f64> {
        let rt = self.r.transpose();
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
        m.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-rt * skew(&self.p)));
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
        m
    }

    /// `Ad_{g⁻¹}ᵀ I Ad_{g⁻¹}`: a child inertia (about the child origin, child frame) expressed about
    /// the parent origin in the parent frame.
    ///
    /// Block form, with `I = [[A, B], [Bᵀ, C]]`, `P = [p]×` and `X̃ = R X Rᵀ`:
    /// `[[Ã, B̃ - Ã P], [P Ã + B̃ᵀ, C̃ + P B̃ - B̃ᵀ P - P Ã P]]`.
    #[inline]
    pub fn inertia_to_parent(&self, i: &Matrix6<f64>) -> Matrix6<f64> {
        let r = &self.r;
        let a = r * i.fixed_view::<3, 3>(0, 0) * r.transpose();
        let b = r * i.fixed_view::<3, 3>(0, 3) * r.transpose();
        let c = r * i.fixed_view::<3, 3>(3, 3) * r.transpose();
        let p = skew(&self.p);
        let ap = a * p;
        let pa = p * a;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(b - ap));
        out.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(pa + b.transpose()));
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(c + p * b - b.transpose() * p - pa * p));
        out
    }
}

/// `ad_ν x`: the motion cross product `ν × x`.
#[inline]
pub fn ad(nu: &Vector6<f64>, x: &Vector6<f64>) -> Vector6<f64> {
    let (v, w) = (nu.fixed_rows::<3>(0), nu.fixed_rows::<3>(3));
    let (xv, xw) = (x.fixed_rows::<3>(0), x.fixed_rows::<3>(3));
    let a = w.cross(&xv) + v.cross(&xw);
    let b = w.cross(&xw);
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// The 6×6 matrix of [`ad`]: `ad_ν = [[ω×, v×], [0, ω×]]` for `ν = (v, ω)`.
pub fn ad_matrix(nu: &Vector6<f64>) -> Matrix6<f64> {
    let v = Vector3::new(nu[0], nu[1], nu[2]);
    let w = Vector3::new(nu[3], nu[4], nu[5]);
    let (wx, vx) = (skew(&w), skew(&v));
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&wx);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&vx);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&wx);
    m
}

/// `-ad_νᵀ h`: for a momentum `h = (P, H) = M ν`, the Kirchhoff term `(ω × P, ω × H + v × P)`.
#[inline]
pub fn coadjoint_neg(nu: &Vector6<f64>, h: &Vector6<f64>) -> Vector6<f64> {
    let (v, w) = (nu.fixed_rows::<3>(0), nu.fixed_rows::<3>(3));
    let (p, hh) = (h.fixed_rows::<3>(0), h.fixed_rows::<3>(3));
    let a = w.cross(&p);
    let b = w.cross(&hh) + v.cross(&p);
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// Spatial inertia about a frame origin of a rigid body of mass `m`, centre of mass `c` and
/// rotational inertia `i_c` about the centre of mass (all in that frame).
pub fn rigid_inertia(m: f64, c: &Vector3<f64>, i_c: &Matrix3<f64>) -> Matrix6<f64> {
    let cx = skew(c);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-cx * m));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx * m));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(i_c - cx * cx * m));
    out
}

/// The transform across one joint of the chain: translate `l` along x, then rotate by `q` about
/// the joint axis. Specialised products (a rotation in one coordinate plane, an offset along x)
/// make the recursions several times cheaper than with a general [`Transform`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTransform {
    c: f64,
    s: f64,
    /// The rotation acts as `[[c, -s], [s, c]]` on coordinates `(i0, i1)`.
    i0: usize,
    i1: usize,
    l: f64,
}

impl JointTransform {
    /// Offset `l` along x, rotation `q` about `axis`.
    #[inline]
    pub fn new(axis: crate::JointAxis, q: f64, l: f64) -> Self {
        let (s, c) = q.sin_cos();
        let (i0, i1) = match axis {
            crate::JointAxis::Z => (0, 1),
            crate::JointAxis::Y => (2, 0),
        };
        Self { c, s, i0, i1, l }
    }

    /// The general transform.
    pub fn to_transform(&self) -> Transform {
        let mut r = Matrix3::identity();
        r[(self.i0, self.i0)] = self.c;
        r[(self.i0, self.i1)] = -self.s;
        r[(self.i1, self.i0)] = self.s;
        r[(self.i1, self.i1)] = self.c;
        Transform {
            r,
            p: Vector3::new(self.l, 0.0, 0.0),
        }
    }

    /// `R v`.
    #[inline]
    fn rot(&self, v: &mut [f64; 3]) {
        if self.i0 == 0 {
            rot_plane::<0, 1>(self.c, self.s, v)
        } else {
            rot_plane::<2, 0>(self.c, self.s, v)
        }
    }

    /// `Rᵀ v`.
    #[inline]
    fn rot_t(&self, v: &mut [f64; 3]) {
        if self.i0 == 0 {
            rot_plane::<0, 1>(self.c, -self.s, v)
        } else {
            rot_plane::<2, 0>(self.c, -self.s, v)
        }
    }

    /// `R X Rᵀ`.
    #[inline]
    fn sandwich(&self, x: &Matrix3<f64>) -> Matrix3<f64> {
        // Constant plane indices let the compiler drop every bounds check.
        if self.i0 == 0 {
            sandwich_plane::<0, 1>(self.c, self.s, x)
        } else {
            sandwich_plane::<2, 0>(self.c, self.s, x)
        }
    }

    /// As [`Transform::twist_to_child`].
    #[inline]
    pub fn twist_to_child(&self, nu: &Vector6<f64>) -> Vector6<f64> {
        // v + ω × p with p = (l, 0, 0): (v0, v1 + ω2 l, v2 - ω1 l)
        let mut v = [nu[0], nu[1] + nu[5] * self.l, nu[2] - nu[4] * self.l];
        let mut w = [nu[3], nu[4], nu[5]];
        self.rot_t(&mut v);
        self.rot_t(&mut w);
        Vector6::new(v[0], v[1], v[2], w[0], w[1], w[2])
    }

    /// As [`Transform::wrench_to_parent`].
    #[inline]
    pub fn wrench_to_parent(&self, f: &Vector6<f64>) -> Vector6<f64> {
        let mut fp = [f[0], f[1], f[2]];
        let mut tp = [f[3], f[4], f[5]];
        self.rot(&mut fp);
        self.rot(&mut tp);
        // τ + p × F with p = (l, 0, 0): (τ0, τ1 - l F2, τ2 + l F1)
        Vector6::new(
            fp[0],
            fp[1],
            fp[2],
            tp[0],
            tp[1] - self.l * fp[2],
            tp[2] + self.l * fp[1],
        )
    }

    /// As [`Transform::inertia_to_parent`].
    #[inline]
    pub fn inertia_to_parent(&self, i: &Matrix6<f64>) -> Matrix6<f64> {
        let a = self.sandwich(&i.fixed_view::<3, 3>(0, 0).into_owned());
        let b = self.sandwich(&i.fixed_view::<3, 3>(0, 3).into_owned());
        let c = self.sandwich(&i.fixed_view::<3, 3>(3, 3).into_owned());
        let l = self.l;
        // M P and P M for P = [p]×, p = (l, 0, 0).
        let mp = |m: &Matrix3<f64>| {
            Matrix3::from_fn(|r, col| match col {
                1 => l * m[(r, 2)],
                2 => -l * m[(r, 1)],
                _ => 0.0,
            })
        };
        let pm = |m: &Matrix3<f64>| {
            Matrix3::from_fn(|row, c| match row {
                1 => -l * m[(2, c)],
                2 => l * m[(1, c)],
                _ => 0.0,
            })
        };
        let pa = pm(&a);
        let bt = b.transpose();
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(b - mp(&a)));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(pa + bt));
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(c + pm(&b) - mp(&bt) - mp(&pa)));
        out
    }
}

#[inline(always)]
fn sandwich_plane<const I0: usize, const I1: usize>(
    c: f64,
    s: f64,
    x: &Matrix3<f64>,
) -> Matrix3<f64> {
    let mut y = *x;
    for j in 0..3 {
        let (a, b) = (y[(I0, j)], y[(I1, j)]);
        y[(I0, j)] = c * a - s * b;
        y[(I1, j)] = s * a + c * b;
    }
    for i in 0..3 {
        let (a, b) = (y[(i, I0)], y[(i, I1)]);
        y[(i, I0)] = c * a - s * b;
        y[(i, I1)] = s * a + c * b;
    }
    y
}

#[inline(always)]
fn rot_plane<const I0: usize, const I1: usize>(c: f64, s: f64, v: &mut [f64; 3]) {
    let (a, b) = (v[I0], v[I1]);
    v[I0] = c * a - s * b;
    v[I1] = s * a + c * b;
}
