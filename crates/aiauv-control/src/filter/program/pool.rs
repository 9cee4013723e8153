//! The shared pool of slacks: a relaxable row is given a slot when one is free, rows beyond the
//! pool share a last slot, and a program too large for the pool is solved with the shared slack.

use super::{CLASSES, HARD, MAX_RELAXED_ITERATIONS, NONE, POOL, Program, row_holds};
use crate::qp::QpError;

impl Program {
    /// Gives row `k` a slot when it may relax and one is free.
    fn give(&mut self, k: usize, class: &[u8]) {
        if class[k] != HARD && self.slot[k] == NONE && self.slot_rows.len() < POOL {
            self.slot[k] = self.slot_rows.len();
            self.slot_rows.push(k);
        }
    }

    /// Slots for the row the hard program could not add and the rows that held against it.
    pub(super) fn assign(&mut self, row: usize, class: &[u8]) {
        self.give(row, class);
        for i in 0..self.small.active_rows().len() {
            let k = self.small.active_rows()[i];
            self.give(k, class);
        }
    }

    /// The same after a failed solve of the program with slots (its active rows past `rows`
    /// are slack bounds).
    pub(super) fn assign_big(&mut self, row: usize, class: &[u8]) {
        self.give(row, class);
        for i in 0..self.big.active_rows().len() {
            let k = self.big.active_rows()[i];
            if k < self.rows {
                self.give(k, class);
            }
        }
    }

    /// Slots for rows the hard program's last iterate violates.
    pub(super) fn assign_violated(&mut self, g: &[f64], b: &[f64], class: &[u8]) {
        let nin = self.nin;
        let zs = self.small.solution();
        for k in 0..self.rows {
            let gk = &g[k * nin..(k + 1) * nin];
            if !row_holds(gk, b[k], zs)
                && class[k] != HARD
                && self.slot[k] == NONE
                && self.slot_rows.len() < POOL
            {
                self.slot[k] = self.slot_rows.len();
                self.slot_rows.push(k);
            }
        }
    }

    /// The program with the slots given (and, once `shared`, a class slack for every other row
    /// that may relax).
    pub(super) fn solve_big(
        &mut self,
        h: &[f64],
        f: &[f64],
        g: &[f64],
        b: &[f64],
        class: &[u8],
        rho: &[f64; CLASSES],
    ) -> Result<(), QpError> {
        let (nin, rows) = (self.nin, self.rows);
        let nz = nin + POOL + CLASSES;
        let mb = rows + POOL + CLASSES;
        self.g_big[..mb * nz].fill(0.0);
        self.h_big[..nin].copy_from_slice(h);
        self.h_big[nin..].fill(1.0);
        self.f_big[..nin].copy_from_slice(f);
        self.f_big[nin..].fill(0.0);
        for k in 0..rows {
            let row = &mut self.g_big[k * nz..(k + 1) * nz];
            row[..nin].copy_from_slice(&g[k * nin..(k + 1) * nin]);
            if self.slot[k] != NONE {
                row[nin + self.slot[k]] = 1.0;
            } else if self.shared && class[k] != HARD {
                row[nin + POOL + class[k] as usize] = 1.0;
            }
            self.b_big[k] = b[k];
        }
        for (s, &k) in self.slot_rows.iter().enumerate() {
            self.f_big[nin + s] = -rho[class[k] as usize];
        }
        if self.shared {
            for c in 0..CLASSES {
                self.f_big[nin + POOL + c] = -rho[c];
            }
        }
        // s ≥ 0 for every slack column (unused ones sit at 0: their bound never binds).
        for s in 0..POOL + CLASSES {
            let r = rows + s;
            self.g_big[r * nz + nin + s] = 1.0;
            self.b_big[r] = 0.0;
        }
        // Cold: a warm start from the last relaxed active set was tried and cost more (its
        // degenerate programs ran to the iteration cap before the cold solve).
        self.big
            .set_max_iterations(MAX_RELAXED_ITERATIONS.min(self.left()));
        let solved = self
            .big
            .solve(
                &self.h_big,
                &self.f_big,
                &self.g_big[..mb * nz],
                &self.b_big[..mb],
            )
            .map(|_| ());
        self.work += self.big.work();
        solved?;
        let z = self.big.solution();
        self.z.copy_from_slice(&z[..nin]);
        for k in 0..rows {
            self.slack[k] = if self.slot[k] != NONE {
                z[nin + self.slot[k]].max(0.0)
            } else if self.shared && class[k] != HARD {
                z[nin + POOL + class[k] as usize].max(0.0)
            } else {
                0.0
            };
        }
        self.multipliers[..rows].copy_from_slice(&self.big.multipliers()[..rows]);
        Ok(())
    }
}
