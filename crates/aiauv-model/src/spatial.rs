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
    #[inline]
    pub fn inertia_to_parent(&self, i: &Matrix6<f64>) -> Matrix6<f64> {
        let a = self.ad_inv_matrix();
        a.transpose() * i * a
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
