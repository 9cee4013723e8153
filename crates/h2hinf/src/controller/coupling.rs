//! The couplings `R1`, `R2` of (9) in the form they were given: `r ⊗ I_n` (a 2 × 2 matrix, the same
//! for every joint) multiplied per joint, or a full `2n × 2n` matrix.

use nalgebra::DMatrix;

/// `R_i` stored for fast products: `r ⊗ I_n` (the paper's form, O(n)) or dense row-major.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum RMatrix {
    Kron([[f64; 2]; 2]),
    Dense(Vec<f64>),
}

impl RMatrix {
    pub(super) fn new(m: &DMatrix<f64>) -> Self {
        let n = m.nrows() / 2;
        let r = [[m[(0, 0)], m[(0, n)]], [m[(n, 0)], m[(n, n)]]];
        let kron = (0..2 * n).all(|i| {
            (0..2 * n).all(|j| m[(i, j)] == if i % n == j % n { r[i / n][j / n] } else { 0.0 })
        });
        if kron {
            return Self::Kron(r);
        }
        let mut v = Vec::with_capacity(m.len());
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                v.push(m[(i, j)]);
            }
        }
        Self::Dense(v)
    }

    #[inline]
    pub(super) fn mul(&self, x: &[f64], out: &mut [f64]) {
        match self {
            Self::Kron(r) => {
                let n = x.len() / 2;
                for k in 0..n {
                    let (a, b) = (x[k], x[n + k]);
                    out[k] = r[0][0] * a + r[0][1] * b;
                    out[n + k] = r[1][0] * a + r[1][1] * b;
                }
            }
            Self::Dense(m) => {
                let d = x.len();
                for (i, o) in out.iter_mut().enumerate() {
                    let row = &m[i * d..(i + 1) * d];
                    *o = row.iter().zip(x).map(|(a, b)| a * b).sum();
                }
            }
        }
    }
}
