//! Small dense Cholesky routines on row-major slices (no allocation).

/// Factorises the symmetric positive definite `n × n` row-major matrix `a` in place: its lower
/// triangle becomes `L` with `L Lᵀ = A` (the strict upper triangle is left as it was).
///
/// # Errors
/// `(j, pivot)` of the first non-positive pivot.
pub fn cholesky_in_place(a: &mut [f64], n: usize) -> Result<(), (usize, f64)> {
    debug_assert!(a.len() >= n * n, "a holds n × n values");
    // The same operations in the same order as the textbook loops (the results are identical),
    // on row slices so that the bounds are checked once per row.
    for j in 0..n {
        let (above, rest) = a.split_at_mut(j * n + n);
        let row_j = &mut above[j * n..j * n + n];
        let mut s = row_j[j];
        for &l in &row_j[..j] {
            s -= l * l;
        }
        if !(s > 0.0) {
            return Err((j, s));
        }
        let l = s.sqrt();
        row_j[j] = l;
        let lj = &row_j[..j];
        for row_i in rest[..(n - j - 1) * n].chunks_exact_mut(n) {
            let mut s = row_i[j];
            for (x, y) in row_i[..j].iter().zip(lj) {
                s -= x * y;
            }
            row_i[j] = s / l;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place, `l` from [`cholesky_in_place`].
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    debug_assert!(
        l.len() >= n * n && b.len() >= n,
        "l holds n × n values and b n"
    );
    for i in 0..n {
        let row = &l[i * n..i * n + n];
        let mut s = b[i];
        for (x, y) in row[..i].iter().zip(&b[..i]) {
            s -= x * y;
        }
        b[i] = s / row[i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}
