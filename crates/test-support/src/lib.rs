//! Test support of the workspace: a global allocator that counts allocations, for the tests
//! that prove a hot path allocates nothing, the seeded generator of the randomised tests, and
//! the reading of the workspace's sources for the tests of the code's shape.
//!
//! The allocator:
//!
//! ```
//! #[global_allocator]
//! static A: test_support::Counting = test_support::Counting;
//!
//! fn main() {
//!     let mut v = Vec::with_capacity(4);
//!     // A hot path: pushes within the capacity allocate nothing.
//!     let n = test_support::count(|| v.extend_from_slice(&[1.0, 2.0]));
//!     assert_eq!(n, 0);
//!     // Growing past it does.
//!     let m = test_support::count(|| v.extend_from_slice(&[0.0; 8]));
//!     assert_eq!(m, 1);
//! }
//! ```
//!
//! The generator: the same seed gives the same stream, on every platform.
//!
//! ```
//! let (mut a, mut b) = (test_support::lcg(7), test_support::lcg(7));
//! let xs: Vec<f64> = (0..1000).map(|_| a()).collect();
//! assert!(xs.iter().all(|x| (-1.0..1.0).contains(x)));
//! assert!(xs.iter().zip((0..1000).map(|_| b())).all(|(x, y)| *x == y));
//! // Roughly uniform: the mean of 1000 draws within 4 standard errors (4 × 0.0183) of 0.
//! let mean = xs.iter().sum::<f64>() / 1000.0;
//! assert!(mean.abs() < 0.073);
//! ```

mod alloc;
mod rng;
mod source;

pub use alloc::{Counting, count};
pub use rng::{lcg, lcg_from_state};
pub use source::{before_test_module, rust_files};
