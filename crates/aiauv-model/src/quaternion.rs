//! Unit quaternions `[w, x, y, z]` of the base attitude: the one place they are normalised and
//! turned into rotation matrices. Every consumer (the plant, the controller, the recorder, the
//! station-keeping and the exports) reads them through here, so a quaternion normalised in one
//! place is the same, bit for bit, as in another.
//!
//! ```
//! use aiauv_model::quaternion::{norm, normalised, to_matrix};
//! let q = [2.0, 0.0, 0.0, 2.0]; // a quarter turn about z, not normalised
//! assert_eq!(norm(&q), 8.0_f64.sqrt());
//! let u = normalised(&q);
//! assert!((u[0] - 0.5_f64.sqrt()).abs() <= f64::EPSILON && u[1] == 0.0 && u[0] == u[3]);
//! let r = to_matrix(&q); // x goes to y
//! assert!((r[(1, 0)] - 1.0).abs() < 1e-15 && r[(0, 0)].abs() < 1e-15);
//! ```

use nalgebra::Matrix3;

/// `|q|`, the sum of squares taken in the order w, x, y, z.
pub fn norm(q: &[f64]) -> f64 {
    (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt()
}

/// `q / |q|` (not finite when `|q|` = 0: callers that take user input check [`norm`] first).
pub fn normalised(q: &[f64]) -> [f64; 4] {
    let n = norm(q);
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}

/// Rotation matrix of the quaternion `q` (normalised here): body to world.
pub fn to_matrix(q: &[f64]) -> Matrix3<f64> {
    let [w, x, y, z] = normalised(q);
    Matrix3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}
