//! Smooth, state-dependent test weights with hand-derived gradients, coupling all joints.
#![allow(dead_code, missing_docs)]

use h2hinf::{BlockDiag, Design, StateWeights, WeightBlocks};
use nalgebra::DMatrix;

#[derive(Debug, Clone)]
pub struct SmoothWeights {
    pub a1: Vec<f64>,
    pub a2: Vec<f64>,
    pub a3: Vec<f64>,
    pub a4: Vec<f64>,
    pub m: Vec<f64>,
    pub c12: Vec<f64>,
    pub c22: Vec<f64>,
}

impl SmoothWeights {
    pub fn example(n: usize) -> Self {
        let f = |s: f64| {
            (0..n)
                .map(|k| s * (1.0 + 0.37 * k as f64))
                .collect::<Vec<_>>()
        };
        Self {
            a1: f(0.8),
            a2: f(0.6),
            a3: f(0.5),
            a4: f(0.4),
            m: (0..n).map(|k| 0.3 - 0.11 * k as f64).collect(),
            c12: (0..n).map(|k| 0.05 * (k as f64 - 1.0)).collect(),
            c22: (0..n).map(|k| -0.07 * k as f64).collect(),
        }
    }
}

impl StateWeights for SmoothWeights {
    type Cache = Vec<f64>;
    fn n(&self) -> usize {
        self.a1.len()
    }
    fn new_cache(&self) -> Vec<f64> {
        vec![0.0; 2 * self.n()]
    }
    fn eval(&self, x: &[f64], out: &mut WeightBlocks, cache: &mut Vec<f64>) {
        let n = self.n();
        cache.copy_from_slice(x);
        let s: f64 = (0..n).map(|j| self.m[j] * x[j]).sum();
        for k in 0..n {
            out.q1.q11[k] = self.a1[k] * (1.5 + x[k].sin());
            out.q1.q22[k] = self.a2[k] + 0.1 * x[n + k] * x[n + k];
            out.q1.q12[k] = self.c12[k];
            out.q2.q11[k] = self.a3[k] + s * s;
            out.q2.q22[k] = self.a4[k] * (0.1 * x[k]).exp();
            out.q2.q12[k] = self.c22[k];
        }
    }
    fn pullback(&self, x: &Vec<f64>, cot: &WeightBlocks, grad: &mut [f64]) {
        let n = self.n();
        let s: f64 = (0..n).map(|j| self.m[j] * x[j]).sum();
        let csum: f64 = cot.q2.q11.iter().sum();
        for k in 0..n {
            grad[k] += cot.q1.q11[k] * self.a1[k] * x[k].cos();
            grad[n + k] += cot.q1.q22[k] * 0.2 * x[n + k];
            grad[k] += cot.q2.q22[k] * 0.1 * self.a4[k] * (0.1 * x[k]).exp();
            grad[k] += csum * 2.0 * s * self.m[k];
        }
    }
}

/// `r ⊗ I_n` for a 2×2 `r`.
pub fn kron_i(r: [[f64; 2]; 2], n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(2 * n, 2 * n, |i, j| {
        if i % n == j % n { r[i / n][j / n] } else { 0.0 }
    })
}

/// The paper's design constants (Sec. IV-B) for `n` joints.
pub fn paper_design(n: usize) -> Design {
    Design::new(
        n,
        1.2,
        4.5,
        1.5,
        1.0,
        kron_i([[1.1, -1.0], [-1.0, 1.1]], n),
        kron_i([[1.2, -1.0], [-1.0, 1.2]], n),
    )
    .unwrap()
}

pub fn blocks(n: usize, mut f: impl FnMut(usize, usize) -> f64) -> BlockDiag {
    let q11 = (0..n).map(|k| f(0, k)).collect();
    let q12 = (0..n).map(|k| f(1, k)).collect();
    let q22 = (0..n).map(|k| f(2, k)).collect();
    BlockDiag { q11, q12, q22 }
}

/// The paper's design with R1, R2 perturbed off the Kronecker form (dense products).
pub fn dense_r_design(n: usize) -> Design {
    let bump = |m: DMatrix<f64>| {
        let mut m = m;
        for i in 0..2 * n {
            for j in 0..2 * n {
                if i != j {
                    m[(i, j)] += 0.003 * (((i * 7 + j * 7) % 5) as f64 - 2.0);
                }
            }
        }
        m
    };
    Design::new(
        n,
        1.2,
        4.5,
        1.5,
        1.0,
        bump(kron_i([[1.1, -1.0], [-1.0, 1.1]], n)),
        bump(kron_i([[1.2, -1.0], [-1.0, 1.2]], n)) + DMatrix::identity(2 * n, 2 * n) * 0.05,
    )
    .unwrap()
}
