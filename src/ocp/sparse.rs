//! A sparse matrix whose pattern is fixed once and whose values are refilled: the subproblems of
//! the sequential convex programming stage all share one pattern, so clarabel is set up once and
//! only its data are updated ([`clarabel::solver::DefaultSolver::update_A`]).
//!
//! The matrix is assembled as a list of `(row, column, value)` triplets in a fixed order; the
//! first assembly builds the compressed-column (CSC) matrix and remembers where each triplet
//! went, later assemblies in the same order only scatter their values.

use clarabel::algebra::CscMatrix;

/// Triplets in assembly order.
#[derive(Debug, Clone, Default)]
pub struct Triplets {
    /// `(row, column)` of each entry.
    pub at: Vec<(usize, usize)>,
    /// Its value.
    pub values: Vec<f64>,
}

impl Triplets {
    /// Append one entry (explicit zeros are kept: they hold a place in the pattern).
    pub fn push(&mut self, row: usize, col: usize, v: f64) {
        self.at.push((row, col));
        self.values.push(v);
    }

    /// Drop the entries, keep the memory.
    pub fn clear(&mut self) {
        self.at.clear();
        self.values.clear();
    }
}

/// A fixed CSC pattern and the position of each triplet in its values.
#[derive(Debug, Clone)]
pub struct Pattern {
    /// The matrix with the values of the first assembly.
    pub matrix: CscMatrix<f64>,
    /// `slot[t]`: index into `matrix.nzval` of triplet `t`.
    slot: Vec<usize>,
}

impl Pattern {
    /// Build the pattern of an `m x n` matrix from triplets; no `(row, column)` may repeat.
    pub fn new(m: usize, n: usize, t: &Triplets) -> Self {
        let mut order: Vec<usize> = (0..t.at.len()).collect();
        order.sort_by_key(|&k| (t.at[k].1, t.at[k].0));
        let mut colptr = vec![0usize; n + 1];
        let mut rowval = Vec::with_capacity(order.len());
        let mut nzval = Vec::with_capacity(order.len());
        let mut slot = vec![0usize; order.len()];
        for (pos, &k) in order.iter().enumerate() {
            let (r, c) = t.at[k];
            debug_assert!(r < m && c < n, "entry ({r}, {c}) outside {m} x {n}");
            colptr[c + 1] += 1;
            rowval.push(r);
            nzval.push(t.values[k]);
            slot[k] = pos;
        }
        for c in 0..n {
            colptr[c + 1] += colptr[c];
        }
        debug_assert!(
            order.windows(2).all(|w| t.at[w[0]] != t.at[w[1]]),
            "repeated entry"
        );
        Self {
            matrix: CscMatrix::new(m, n, colptr, rowval, nzval),
            slot,
        }
    }

    /// The CSC values of triplets assembled in the same order as the pattern's.
    pub fn values(&self, t: &Triplets) -> Vec<f64> {
        debug_assert_eq!(t.values.len(), self.slot.len());
        let mut out = vec![0.0; self.slot.len()];
        for (k, v) in t.values.iter().enumerate() {
            out[self.slot[k]] = *v;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refilled_values_land_where_the_pattern_put_them() {
        let mut t = Triplets::default();
        for (r, c, v) in [(1, 2, 5.0), (0, 0, 1.0), (2, 0, 3.0), (0, 2, 0.0)] {
            t.push(r, c, v);
        }
        let p = Pattern::new(3, 3, &t);
        assert_eq!(p.matrix.colptr, vec![0, 2, 2, 4]);
        assert_eq!(p.matrix.rowval, vec![0, 2, 0, 1]);
        assert_eq!(p.matrix.nzval, vec![1.0, 3.0, 0.0, 5.0]);
        t.values = vec![50.0, 10.0, 30.0, 7.0];
        assert_eq!(p.values(&t), vec![10.0, 30.0, 7.0, 50.0]);
    }
}
