//! Up-looking sparse `L D L^T` factorization of a quasi-definite matrix with a fixed pattern.
//!
//! The symbolic phase (elimination tree, the pattern of every row of `L` sorted ascending, and
//! the storage slot of every entry) runs once; each numeric factorization is then a plain loop
//! over precomputed index lists, without the per-column reach search of a general-purpose
//! simplicial code (QDLDL's algorithm with the symbolic work hoisted out). Pivots whose sign
//! disagrees with the expected one (primal `+`, dual `-`) or that are too small are replaced by
//! `sign * delta` (dynamic regularization).

/// Symbolic structure and numeric values of `K = L D L^T` (`K` given as its upper triangle in
/// CSC, rows sorted within each column, diagonal present).
pub(crate) struct Ldl {
    n: usize,
    /// Row pattern of L per row `k` (columns `i < k`, ascending): `row_pat[row_ptr[k]..row_ptr[k+1]]`.
    row_ptr: Vec<usize>,
    row_pat: Vec<usize>,
    /// Storage slot in `l_val` of each row-pattern entry.
    row_slot: Vec<usize>,
    /// L by columns (strictly lower, unit diagonal implied).
    l_col_ptr: Vec<usize>,
    l_row: Vec<usize>,
    l_val: Vec<f64>,
    d: Vec<f64>,
    y: Vec<f64>,
    /// Pivots replaced by the dynamic regularization in the last factorization.
    pub(crate) regularized: usize,
}

impl Ldl {
    /// Symbolic analysis of the upper-triangular pattern `(col_ptr, row_idx)`.
    pub(crate) fn new(col_ptr: &[usize], row_idx: &[usize]) -> Self {
        const NONE: usize = usize::MAX;
        let n = col_ptr.len().saturating_sub(1);
        // elimination tree
        let mut parent = vec![NONE; n];
        let mut ancestor = vec![NONE; n];
        for k in 0..n {
            for &r in &row_idx[col_ptr[k]..col_ptr[k + 1]] {
                let mut i = r;
                while i != NONE && i < k {
                    let next = ancestor[i];
                    ancestor[i] = k;
                    if next == NONE {
                        parent[i] = k;
                    }
                    i = next;
                }
            }
        }
        // row patterns: the etree paths from the entries of column k up to k
        let mut mark = vec![NONE; n];
        let mut row_ptr = Vec::with_capacity(n + 1);
        let mut row_pat = Vec::new();
        let mut col_count = vec![0usize; n];
        row_ptr.push(0);
        for k in 0..n {
            mark[k] = k;
            let start = row_pat.len();
            for &r in &row_idx[col_ptr[k]..col_ptr[k + 1]] {
                let mut i = r;
                while i < k && mark[i] != k {
                    mark[i] = k;
                    row_pat.push(i);
                    i = parent[i];
                    if i == NONE {
                        break;
                    }
                }
            }
            row_pat[start..].sort_unstable();
            for &i in &row_pat[start..] {
                col_count[i] += 1;
            }
            row_ptr.push(row_pat.len());
        }
        let mut l_col_ptr = Vec::with_capacity(n + 1);
        l_col_ptr.push(0);
        for &c in &col_count {
            l_col_ptr.push(l_col_ptr[l_col_ptr.len() - 1] + c);
        }
        let mut fill = l_col_ptr[..n].to_vec();
        let mut l_row = vec![0; row_pat.len()];
        let mut row_slot = vec![0; row_pat.len()];
        for k in 0..n {
            for t in row_ptr[k]..row_ptr[k + 1] {
                let i = row_pat[t];
                row_slot[t] = fill[i];
                l_row[fill[i]] = k;
                fill[i] += 1;
            }
        }
        Self {
            n,
            l_val: vec![0.0; row_pat.len()],
            row_ptr,
            row_pat,
            row_slot,
            l_col_ptr,
            l_row,
            d: vec![0.0; n],
            y: vec![0.0; n],
            regularized: 0,
        }
    }

    /// Entries of `L` (strictly lower).
    pub(crate) fn factor_nnz(&self) -> usize {
        self.l_val.len()
    }

    /// Multiply-adds of one numeric factorization: `sum_j c_j (c_j + 1) / 2` over the column
    /// counts `c_j` of `L`.
    pub(crate) fn factor_flops(&self) -> usize {
        self.l_col_ptr
            .windows(2)
            .map(|w| {
                let c = w[1] - w[0];
                c * (c + 1) / 2
            })
            .sum()
    }

    /// Numeric factorization of the values `vals` (pattern of [`Self::new`]); `signs[k]` is the
    /// expected pivot sign. Returns false on a non-finite pivot.
    pub(crate) fn factor(
        &mut self,
        col_ptr: &[usize],
        row_idx: &[usize],
        vals: &[f64],
        signs: &[i8],
        delta: f64,
        eps: f64,
    ) -> bool {
        let mut regularized = 0;
        let ok = self.eliminate(col_ptr, row_idx, vals, |k, dk| {
            let sg = f64::from(signs[k]);
            let dk = if sg * dk <= eps {
                regularized += 1;
                sg * delta
            } else {
                dk
            };
            dk.is_finite().then_some(dk)
        });
        self.regularized = regularized;
        ok
    }

    /// Numeric factorization without pivot substitution, for inertia detection (the NLP
    /// interior point): returns `(negative, zero)` pivot counts (a pivot with `|d| <= zero_tol`
    /// counts as zero and is replaced by `zero_tol` so the loop can finish), or `None` on a
    /// non-finite pivot.
    pub(crate) fn factor_inertia(
        &mut self,
        col_ptr: &[usize],
        row_idx: &[usize],
        vals: &[f64],
        zero_tol: f64,
    ) -> Option<(usize, usize)> {
        self.regularized = 0;
        let (mut neg, mut zero) = (0, 0);
        let ok = self.eliminate(col_ptr, row_idx, vals, |_, dk| {
            if !dk.is_finite() {
                return None;
            }
            if dk.abs() <= zero_tol {
                zero += 1;
                return Some(zero_tol);
            }
            if dk < 0.0 {
                neg += 1;
            }
            Some(dk)
        });
        ok.then_some((neg, zero))
    }

    /// The elimination both factorizations share (up-looking, row by row over the precomputed
    /// patterns): `pivot(k, d_k)` turns each computed pivot into the one stored, or stops the
    /// factorization (`None`, then false).
    fn eliminate(
        &mut self,
        col_ptr: &[usize],
        row_idx: &[usize],
        vals: &[f64],
        mut pivot: impl FnMut(usize, f64) -> Option<f64>,
    ) -> bool {
        for k in 0..self.n {
            let mut dk = 0.0;
            for p in col_ptr[k]..col_ptr[k + 1] {
                let r = row_idx[p];
                if r < k {
                    self.y[r] = vals[p];
                } else {
                    dk = vals[p];
                }
            }
            for t in self.row_ptr[k]..self.row_ptr[k + 1] {
                let i = self.row_pat[t];
                let slot = self.row_slot[t];
                let yi = self.y[i];
                self.y[i] = 0.0;
                let start = self.l_col_ptr[i];
                let (rows, vals) = (&self.l_row[start..slot], &self.l_val[start..slot]);
                for (&r, &l) in rows.iter().zip(vals) {
                    self.y[r] -= l * yi;
                }
                let lki = yi / self.d[i];
                dk -= lki * yi;
                self.l_val[slot] = lki;
            }
            match pivot(k, dk) {
                Some(d) => self.d[k] = d,
                None => return false,
            }
        }
        true
    }

    /// Solve `L D L^T x = v` in place.
    pub(crate) fn solve(&self, v: &mut [f64]) {
        let (cp, ri, l) = (&self.l_col_ptr, &self.l_row, &self.l_val);
        for j in 0..self.n {
            let vj = v[j];
            if vj != 0.0 {
                let (a, b) = (cp[j], cp[j + 1]);
                for (&r, &lk) in ri[a..b].iter().zip(&l[a..b]) {
                    v[r] -= lk * vj;
                }
            }
        }
        for (vj, dj) in v.iter_mut().zip(&self.d) {
            *vj /= dj;
        }
        for j in (0..self.n).rev() {
            let (a, b) = (cp[j], cp[j + 1]);
            let mut acc = v[j];
            for (&r, &lk) in ri[a..b].iter().zip(&l[a..b]) {
                acc -= lk * v[r];
            }
            v[j] = acc;
        }
    }
}

/// A symmetric KKT pattern stored in a fill-reducing (AMD) order, as both interior-point
/// solvers use it: the upper triangle of the permuted matrix, column-compressed, so numeric
/// factorizations and solves need no permutation.
pub(crate) struct OrderedPattern {
    /// The permuted upper-triangular pattern.
    pub(crate) symbolic: faer::sparse::SymbolicSparseColMat<usize>,
    /// Position `k` holds original unknown `perm_fwd[k]`.
    pub(crate) perm_fwd: Vec<usize>,
    /// Original unknown `i` sits at position `perm_inv[i]`.
    pub(crate) perm_inv: Vec<usize>,
}

impl OrderedPattern {
    /// Orders the `dim x dim` pattern of `entries` (original indices, upper triangle, the
    /// diagonal included) once with AMD.
    ///
    /// # Errors
    /// [`crate::Error::QpSetup`] if faer rejects the pattern.
    pub(crate) fn new(
        dim: usize,
        entries: &[faer::sparse::Pair<usize, usize>],
    ) -> crate::error::Result<Self> {
        use faer::sparse::linalg::cholesky::{SymmetricOrdering, factorize_symbolic_cholesky};
        use faer::sparse::{Pair, SymbolicSparseColMat};
        let setup = |reason: String| crate::error::Error::QpSetup { reason };
        let (sym0, _) = SymbolicSparseColMat::try_new_from_indices(dim, dim, entries)
            .map_err(|e| setup(format!("KKT pattern: {e:?}")))?;
        let amd = factorize_symbolic_cholesky(
            sym0.as_ref(),
            faer::Side::Upper,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| setup(format!("AMD ordering: {e:?}")))?;
        let (perm_fwd, perm_inv): (Vec<usize>, Vec<usize>) = match amd.perm() {
            Some(pm) => {
                let (f, i) = pm.arrays();
                (f.to_vec(), i.to_vec())
            }
            None => ((0..dim).collect(), (0..dim).collect()),
        };
        let permuted: Vec<Pair<usize, usize>> = entries
            .iter()
            .map(|p| upper(&perm_inv, p.row, p.col))
            .collect();
        let (symbolic, _) = SymbolicSparseColMat::try_new_from_indices(dim, dim, &permuted)
            .map_err(|e| setup(format!("KKT pattern: {e:?}")))?;
        Ok(Self {
            symbolic,
            perm_fwd,
            perm_inv,
        })
    }

    /// Storage slot of the original entry `(i, j)` (either order), if the pattern has it.
    pub(crate) fn slot(&self, i: usize, j: usize) -> Option<usize> {
        let p = upper(&self.perm_inv, i, j);
        let col_ptr = self.symbolic.col_ptr();
        let rows = &self.symbolic.row_idx()[col_ptr[p.col]..col_ptr[p.col + 1]];
        rows.binary_search(&p.row).ok().map(|k| col_ptr[p.col] + k)
    }
}

/// `(i, j)` in the permuted order, in the upper triangle.
fn upper(perm_inv: &[usize], i: usize, j: usize) -> faer::sparse::Pair<usize, usize> {
    let (a, b) = (perm_inv[i], perm_inv[j]);
    faer::sparse::Pair {
        row: a.min(b),
        col: a.max(b),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quasi-definite 5x5 `[H A^T; A -d I]` against a dense solve by the residual.
    #[test]
    fn quasi_definite_solve_has_small_residual() {
        // upper triangle, columns: H (3x3, SPD), then A rows as columns 3, 4
        let dense = [
            [4.0, 1.0, 0.0, 1.0, 0.0],
            [1.0, 3.0, 0.5, 0.0, 2.0],
            [0.0, 0.5, 2.0, 1.0, 1.0],
            [1.0, 0.0, 1.0, -1e-8, 0.0],
            [0.0, 2.0, 1.0, 0.0, -1e-8],
        ];
        let (mut cp, mut ri, mut v) = (vec![0], Vec::new(), Vec::new());
        for j in 0..5 {
            for i in 0..=j {
                if dense[i][j] != 0.0 {
                    ri.push(i);
                    v.push(dense[i][j]);
                }
            }
            cp.push(ri.len());
        }
        let mut ldl = Ldl::new(&cp, &ri);
        assert!(ldl.factor(&cp, &ri, &v, &[1, 1, 1, -1, -1], 1e-7, 1e-13));
        assert_eq!(ldl.regularized, 0);
        let b = [1.0, -2.0, 0.5, 3.0, 1.0];
        let mut x = b;
        ldl.solve(&mut x);
        for i in 0..5 {
            let kx: f64 = (0..5).map(|j| dense[i][j] * x[j]).sum();
            assert!((kx - b[i]).abs() < 1e-9, "row {i}: {kx} vs {}", b[i]);
        }
    }
}
