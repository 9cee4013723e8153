//! A run of numbered columns (`q1..qn`, `thrust1..thrust_m`): where it starts and how many, so a
//! reader takes column `i` of the run, or the run out of a row, instead of adding offsets.

use std::ops::Range;

/// The columns `prefix1..prefix_len` of a trajectory, from column `start`.
///
/// ```
/// use aiauv_sim::record::Run;
/// let q = Run::new(1, 3);
/// let row = [0.5, 1.0, 2.0, 3.0, 9.0];
/// assert_eq!(q.of(&row), &[1.0, 2.0, 3.0]);
/// assert_eq!(q.col(2), 3);
/// assert_eq!(q.end(), 4);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Run {
    start: usize,
    len: usize,
}

impl Run {
    /// The `len` columns from column `start`.
    pub const fn new(start: usize, len: usize) -> Self {
        Self { start, len }
    }

    /// The first column.
    pub const fn start(&self) -> usize {
        self.start
    }

    /// The column after the last.
    pub const fn end(&self) -> usize {
        self.start + self.len
    }

    /// Number of columns.
    pub const fn len(&self) -> usize {
        self.len
    }

    /// Whether it has none.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The columns, as indices into a row.
    pub const fn range(&self) -> Range<usize> {
        self.start..self.start + self.len
    }

    /// Column `i` (0-based) of the run, as an index into a row.
    ///
    /// # Panics
    /// When `i` is not below [`Run::len`]: the column would belong to the next group.
    pub fn col(&self, i: usize) -> usize {
        assert!(
            i < self.len,
            "column {i} of a run of {} columns from column {}",
            self.len,
            self.start
        );
        self.start + i
    }

    /// The run's values in `row`.
    pub fn of<'a>(&self, row: &'a [f64]) -> &'a [f64] {
        &row[self.range()]
    }

    /// The run's values in `row`, to write.
    pub fn of_mut<'a>(&self, row: &'a mut [f64]) -> &'a mut [f64] {
        &mut row[self.range()]
    }
}

#[cfg(test)]
mod tests {
    use super::Run;

    /// A column past the run's end is refused: it would read the next group's first column.
    #[test]
    #[should_panic(expected = "column 3 of a run of 3 columns from column 5")]
    fn a_column_past_the_end_is_refused() {
        Run::new(5, 3).col(3);
    }

    /// The run's slice of a row is exactly its columns.
    #[test]
    fn the_slice_is_the_columns() {
        let row: Vec<f64> = (0..10).map(f64::from).collect();
        let r = Run::new(4, 3);
        assert_eq!(r.of(&row), &[4.0, 5.0, 6.0]);
        assert_eq!(r.range(), 4..7);
        let mut row = row;
        r.of_mut(&mut row).fill(-1.0);
        assert_eq!(&row[3..8], &[3.0, -1.0, -1.0, -1.0, 7.0]);
        assert!(Run::new(2, 0).is_empty());
    }
}
