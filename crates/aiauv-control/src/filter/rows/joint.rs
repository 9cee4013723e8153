//! The row of a joint's physical limit (47): `h = limit_i ∓ q_i`, of the joint alone.

use super::RowGeometry;
use crate::filter::FilterState;

/// The row of joint `i`'s upper (`upper`) or lower limit `limit`: `j_q = ∓e_i` into `jq`,
/// no base part, no kinematic rest.
pub(in crate::filter) fn joint_row(
    st: &FilterState<'_>,
    i: usize,
    upper: bool,
    limit: f64,
    jq: &mut [f64],
) -> RowGeometry {
    let sign = if upper { -1.0 } else { 1.0 };
    jq.fill(0.0);
    jq[i] = sign;
    RowGeometry {
        base: [0.0; 6],
        kinematic: 0.0,
        hdot: sign * st.qdot[i],
        h: limit + sign * st.q[i],
    }
}
