//! The error type of the crate.

/// An invalid vehicle description or barrier specification.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// Fewer than two links.
    #[error("a vehicle needs at least 2 links (1 joint); {found} given")]
    TooFewLinks {
        /// Links given.
        found: usize,
    },
    /// A per-link or per-joint list has the wrong length.
    #[error("{field} has {found} entries where {expected} are needed")]
    WrongLength {
        /// Field name.
        field: String,
        /// Entries needed.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// A quantity that must be positive and finite is not.
    #[error("{field} = {value} is invalid: it must be a finite number greater than zero")]
    NotPositive {
        /// Field name, with index.
        field: String,
        /// Value given.
        value: f64,
    },
    /// A quantity that must be non-negative and finite is not.
    #[error("{field} = {value} is invalid: it must be a finite number ≥ 0")]
    Negative {
        /// Field name, with index.
        field: String,
        /// Value given.
        value: f64,
    },
    /// A joint axis other than `y` or `z`.
    #[error("{field} = {value:?} is not a joint axis: use \"y\" or \"z\"")]
    UnknownAxis {
        /// Field name, with index.
        field: String,
        /// Value given.
        value: String,
    },
    /// A thruster that names a missing link or has a bad direction.
    #[error("vehicle.thrusters[{index}] {message}")]
    BadThruster {
        /// Thruster index (0-based).
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// A collision pair that names a missing link, or a link with itself.
    #[error(
        "collision pair ({i}, {j}) is invalid: links are numbered 1..={links} and a pair needs two different links"
    )]
    BadPair {
        /// First link, 1-based.
        i: usize,
        /// Second link, 1-based.
        j: usize,
        /// Number of links.
        links: usize,
    },
    /// A number that must be finite is not: an input, or a result the model could not evaluate
    /// in floating point.
    #[error("{field} = {value} is not finite: {why}")]
    NonFinite {
        /// What, with its index.
        field: String,
        /// The value.
        value: f64,
        /// Why, and what would be valid.
        why: String,
    },
    /// A plant in a time-varying ocean current evaluated without its time.
    #[error(
        "{field} varies in time, so the plant must be evaluated at a time (its derivative at t, not without one)"
    )]
    NeedsTime {
        /// What varies (the scenario field).
        field: String,
    },
}
