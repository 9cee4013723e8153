//! The sliding of closest points along the links' axes: what it takes from a distance's `ḧ`
//! (shared by the pair and the obstacle rows).

use nalgebra::Vector3;

/// How much the sliding of closest points lowers ḧ below its value for the points held on their
/// bodies. With `r = r₀ + Σ_k σ_k G_k` over the parameters `σ_k` free inside their segments
/// (`free[k] = (G_k, Ġ_k)`), `Π = I − nnᵀ`, the distance's Hessian in σ is
/// `H_kl = (Π G_k)·(Π G_l) / d` and its rate `g_k = (Π ṙ)·G_k / d + n·Ġ_k`; the minimiser moves
/// at `σ̇ = −H⁻¹ g`, so `ḧ = ḧ_held − gᵀ H⁻¹ g` (returned: `gᵀ H⁻¹ g ≥ 0`). Two parallel axes
/// leave the minimiser a line and `H` singular: the second parameter's Schur complement is
/// regularised by 1e-12 of its diagonal.
pub(super) fn sliding(
    nrm: &Vector3<f64>,
    d: f64,
    rdot: &Vector3<f64>,
    free: &[Option<(Vector3<f64>, Vector3<f64>)>; 2],
) -> f64 {
    match Slide::of(nrm, d, rdot, free) {
        Slide::Held => 0.0,
        Slide::One { g, h, .. } => g * g / h,
        Slide::Two {
            g0, h00, e, schur, ..
        } => g0 * g0 / h00 + e * e / schur,
    }
}

/// The gradient of [`sliding`] in `ṙ`: the turning term `κ_t(ṙ) = ‖Πṙ‖²/d − gᵀH⁻¹g` is a
/// convex quadratic in `ṙ` (its Hessian `2(Π − P(PᵀP)⁻¹Pᵀ)/d ⪰ 0`, `P = [ΠG_k]`), so for a true
/// relative velocity `ṙ − δ`, `κ_t(ṙ − δ) ≥ κ_t(ṙ) − ‖∇κ_t‖‖δ‖` with `∇κ_t = 2Πṙ/d − ∇(gᵀH⁻¹g)`:
/// the obstacle row's bound over a velocity error `‖δ‖ ≤ δ̄`. `∇κ_t` lies in the tangent plane
/// (`κ_t` sees `ṙ` only through `Πṙ`), so only the tangential part of `δ` enters; it is within
/// `δ̄²/d` of the worst case (`δᵀ(Hessian/2)δ ≤ ‖δ‖²/d`).
pub(super) fn sliding_gradient(
    nrm: &Vector3<f64>,
    d: f64,
    rdot: &Vector3<f64>,
    free: &[Option<(Vector3<f64>, Vector3<f64>)>; 2],
) -> Vector3<f64> {
    // g = (Πṙ)·G/d + n·Ġ = ṙ·(ΠG)/d + n·Ġ: ∂g/∂ṙ = ΠG/d; H does not depend on ṙ.
    match Slide::of(nrm, d, rdot, free) {
        Slide::Held => Vector3::zeros(),
        Slide::One { p, g, h } => p * (2.0 * g / (h * d)),
        Slide::Two {
            p0,
            g0,
            h00,
            p1,
            h01,
            e,
            schur,
        } => {
            // ∂e/∂ṙ = (ΠG₁ − h01/h00 ΠG₀)/d.
            p0 * (2.0 * g0 / (h00 * d)) + (p1 - p0 * (h01 / h00)) * (2.0 * e / (d * schur))
        }
    }
}

/// The free closest-point parameters of [`sliding`], reduced: `p = ΠG` of each, its rate `g`
/// and Hessian `h`; a parameter whose `h` is not positive moves nothing and is dropped. Two
/// carry the Schur form `e = g₁ − h01 g₀/h00`, `schur` its complement regularised by 1e-12 of
/// the diagonal: exact (to rounding) for axes more than about 1e-5 rad from parallel, bounded
/// and continuous as they become parallel.
enum Slide {
    Held,
    One {
        p: Vector3<f64>,
        g: f64,
        h: f64,
    },
    Two {
        p0: Vector3<f64>,
        g0: f64,
        h00: f64,
        p1: Vector3<f64>,
        h01: f64,
        e: f64,
        schur: f64,
    },
}

impl Slide {
    fn of(
        nrm: &Vector3<f64>,
        d: f64,
        rdot: &Vector3<f64>,
        free: &[Option<(Vector3<f64>, Vector3<f64>)>; 2],
    ) -> Self {
        let proj = |x: &Vector3<f64>| x - nrm * nrm.dot(x);
        let prd = proj(rdot);
        let term = |(g, gd): &(Vector3<f64>, Vector3<f64>)| {
            let pg = proj(g);
            (pg, prd.dot(g) / d + nrm.dot(gd), pg.norm_squared() / d)
        };
        let one = |(p, g, h): (Vector3<f64>, f64, f64)| {
            if h > 0.0 {
                Slide::One { p, g, h }
            } else {
                Slide::Held
            }
        };
        match (free[0].as_ref().map(term), free[1].as_ref().map(term)) {
            (None, None) => Slide::Held,
            (Some(t), None) | (None, Some(t)) => one(t),
            (Some((p0, g0, h00)), Some(t1)) => {
                if h00 <= 0.0 {
                    return one(t1);
                }
                let (p1, g1, h11) = t1;
                let h01 = p0.dot(&p1) / d;
                let schur = (h11 - h01 * h01 / h00).max(0.0) + 1e-12 * h11;
                let e = g1 - h01 * g0 / h00;
                Slide::Two {
                    p0,
                    g0,
                    h00,
                    p1,
                    h01,
                    e,
                    schur,
                }
            }
        }
    }
}
