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
#[derive(Clone)]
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
    /// Sizes `(a, b)` of two independent leading blocks of rows (see [`Ldl::set_split`]).
    split: Option<(usize, usize)>,
}

/// What the pivots of a factorization were (counted by [`Ldl::factor`] and
/// [`Ldl::factor_inertia`]).
#[derive(Clone, Copy, Default)]
struct Tally {
    negative: usize,
    zero: usize,
    regularized: usize,
}

impl Tally {
    fn add(self, o: Self) -> Self {
        Self {
            negative: self.negative + o.negative,
            zero: self.zero + o.zero,
            regularized: self.regularized + o.regularized,
        }
    }
}

/// The symbolic arrays the numeric phase reads.
struct Symbolic<'a> {
    row_ptr: &'a [usize],
    row_pat: &'a [usize],
    row_slot: &'a [usize],
    l_col_ptr: &'a [usize],
    l_row: &'a [usize],
}

/// The numeric arrays an elimination of a range of rows writes, as slices that start at
/// row/column `base` (`d`, `y`) and at factor slot `l_base` (`l_val`).
struct Numeric<'a> {
    base: usize,
    l_base: usize,
    l_val: &'a mut [f64],
    d: &'a mut [f64],
    y: &'a mut [f64],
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
            split: None,
        }
    }

    /// Declares rows `0..a` and `a..a + b` two independent blocks: no row of one has an entry
    /// in a column of the other, so their elimination subtrees are disjoint and the two blocks
    /// are factored (and forward/back substituted) on two threads, the rest after them. The
    /// ordering must put them first ([`OrderedPattern::new_dissected`]). Returns whether the
    /// pattern allows it; if not (or for an empty block), the factorization stays serial.
    pub(crate) fn set_split(&mut self, a: usize, b: usize) -> bool {
        self.split = None;
        if a == 0 || b == 0 || a + b > self.n {
            return false;
        }
        let inside = |rows: std::ops::Range<usize>| {
            rows.clone().all(|k| {
                self.row_pat[self.row_ptr[k]..self.row_ptr[k + 1]]
                    .iter()
                    .all(|i| rows.contains(i))
            })
        };
        // (a column's entries below the diagonal are the rows whose patterns hold it, so this
        // also keeps each block's columns free of the other block's rows)
        if !(inside(0..a) && inside(a..a + b)) {
            return false;
        }
        self.split = Some((a, b));
        true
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
        let tally = self.eliminate(col_ptr, row_idx, vals, &|k, dk| {
            let sg = f64::from(signs[k]);
            if sg * dk <= eps {
                let t = Tally {
                    regularized: 1,
                    ..Tally::default()
                };
                Some((sg * delta, t))
            } else {
                dk.is_finite().then_some((dk, Tally::default()))
            }
        });
        self.regularized = tally.map_or(0, |t| t.regularized);
        tally.is_some()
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
        let tally = self.eliminate(col_ptr, row_idx, vals, &|_, dk| {
            if !dk.is_finite() {
                return None;
            }
            if dk.abs() <= zero_tol {
                let t = Tally {
                    zero: 1,
                    ..Tally::default()
                };
                return Some((zero_tol, t));
            }
            let t = Tally {
                negative: usize::from(dk < 0.0),
                ..Tally::default()
            };
            Some((dk, t))
        })?;
        Some((tally.negative, tally.zero))
    }

    fn symbolic(&self) -> Symbolic<'_> {
        Symbolic {
            row_ptr: &self.row_ptr,
            row_pat: &self.row_pat,
            row_slot: &self.row_slot,
            l_col_ptr: &self.l_col_ptr,
            l_row: &self.l_row,
        }
    }

    /// The elimination both factorizations share (up-looking, row by row over the precomputed
    /// patterns): `pivot(k, d_k)` turns each computed pivot into the one stored (and what it
    /// was), or stops the factorization (`None`). With a split ([`Self::set_split`]) the two
    /// independent blocks run on two threads (the same operations in the same order per row,
    /// so the same numbers as the serial loop), then the remaining rows.
    fn eliminate(
        &mut self,
        col_ptr: &[usize],
        row_idx: &[usize],
        vals: &[f64],
        pivot: &(dyn Fn(usize, f64) -> Option<(f64, Tally)> + Sync),
    ) -> Option<Tally> {
        let n = self.n;
        let split = self.split;
        let (l_val, d, y) = (&mut self.l_val, &mut self.d, &mut self.y);
        let sym = Symbolic {
            row_ptr: &self.row_ptr,
            row_pat: &self.row_pat,
            row_slot: &self.row_slot,
            l_col_ptr: &self.l_col_ptr,
            l_row: &self.l_row,
        };
        let whole = |l_val: &mut [f64], d: &mut [f64], y: &mut [f64], rows| {
            let mut num = Numeric {
                base: 0,
                l_base: 0,
                l_val,
                d,
                y,
            };
            eliminate_rows(&sym, col_ptr, row_idx, vals, rows, &mut num, pivot)
        };
        let Some((a, b)) = split else {
            return whole(l_val, d, y, 0..n);
        };
        let (pa, pb) = (sym.l_col_ptr[a], sym.l_col_ptr[a + b]);
        let (ta, tb) = {
            let (la, lrest) = l_val.split_at_mut(pa);
            let (lb, _) = lrest.split_at_mut(pb - pa);
            let (da, drest) = d.split_at_mut(a);
            let (db, _) = drest.split_at_mut(b);
            let (ya, yrest) = y.split_at_mut(a);
            let (yb, _) = yrest.split_at_mut(b);
            let sym = &sym;
            rayon::join(
                || {
                    let mut num = Numeric {
                        base: 0,
                        l_base: 0,
                        l_val: la,
                        d: da,
                        y: ya,
                    };
                    eliminate_rows(sym, col_ptr, row_idx, vals, 0..a, &mut num, pivot)
                },
                || {
                    let mut num = Numeric {
                        base: a,
                        l_base: pa,
                        l_val: lb,
                        d: db,
                        y: yb,
                    };
                    eliminate_rows(sym, col_ptr, row_idx, vals, a..a + b, &mut num, pivot)
                },
            )
        };
        let rest = whole(l_val, d, y, a + b..n)?;
        Some(ta?.add(tb?).add(rest))
    }

    /// Solve `L D L^T x = v` in place.
    pub(crate) fn solve(&self, v: &mut [f64]) {
        let n = self.n;
        let sym = self.symbolic();
        match self.split {
            None => {
                forward(&sym, &self.l_val, v, 0, 0..n, None);
                for (vj, dj) in v.iter_mut().zip(&self.d) {
                    *vj /= dj;
                }
                backward(&sym, &self.l_val, v, 0, 0..n, (n, &[]));
            }
            Some((a, b)) => {
                let ab = a + b;
                // forward: each block updates its own rows and gathers what it sends to the
                // rest in a buffer of its own; the rest then takes both sums and goes on
                let (mut ra, mut rb) = (vec![0.0; n - ab], vec![0.0; n - ab]);
                {
                    let (va, vrest) = v.split_at_mut(a);
                    let (vb, _) = vrest.split_at_mut(b);
                    let (l, sym) = (&self.l_val, &sym);
                    rayon::join(
                        || forward(sym, l, va, 0, 0..a, Some((ab, &mut ra))),
                        || forward(sym, l, vb, a, a..ab, Some((ab, &mut rb))),
                    );
                }
                for ((vr, x), y) in v[ab..].iter_mut().zip(&ra).zip(&rb) {
                    *vr -= x + y;
                }
                forward(&sym, &self.l_val, v, 0, ab..n, None);
                for (vj, dj) in v.iter_mut().zip(&self.d) {
                    *vj /= dj;
                }
                // backward: the rest first, then both blocks, each reading the rest
                backward(&sym, &self.l_val, v, 0, ab..n, (n, &[]));
                let (va, vrest) = v.split_at_mut(a);
                let (vb, vs) = vrest.split_at_mut(b);
                let (l, sym, vs) = (&self.l_val, &sym, &*vs);
                rayon::join(
                    || backward(sym, l, va, 0, 0..a, (ab, vs)),
                    || backward(sym, l, vb, a, a..ab, (ab, vs)),
                );
            }
        }
    }
}

/// Eliminates `rows` (in order) into `num`; `None` if a pivot stops it.
fn eliminate_rows(
    sym: &Symbolic<'_>,
    col_ptr: &[usize],
    row_idx: &[usize],
    vals: &[f64],
    rows: std::ops::Range<usize>,
    num: &mut Numeric<'_>,
    pivot: &(dyn Fn(usize, f64) -> Option<(f64, Tally)> + Sync),
) -> Option<Tally> {
    let (base, l_base) = (num.base, num.l_base);
    let mut tally = Tally::default();
    for k in rows {
        let mut dk = 0.0;
        for p in col_ptr[k]..col_ptr[k + 1] {
            let r = row_idx[p];
            if r < k {
                num.y[r - base] = vals[p];
            } else {
                dk = vals[p];
            }
        }
        for t in sym.row_ptr[k]..sym.row_ptr[k + 1] {
            let i = sym.row_pat[t];
            let slot = sym.row_slot[t];
            let yi = num.y[i - base];
            num.y[i - base] = 0.0;
            let start = sym.l_col_ptr[i];
            let (rws, ls) = (
                &sym.l_row[start..slot],
                &num.l_val[start - l_base..slot - l_base],
            );
            for (&r, &l) in rws.iter().zip(ls) {
                num.y[r - base] -= l * yi;
            }
            let lki = yi / num.d[i - base];
            dk -= lki * yi;
            num.l_val[slot - l_base] = lki;
        }
        let (d, t) = pivot(k, dk)?;
        num.d[k - base] = d;
        tally = tally.add(t);
    }
    Some(tally)
}

/// `v <- L^-1 v` over the columns `cols` (`v` starts at row `base`). With `spill = (from, buf)`
/// the entries of rows `>= from` (outside `v`) are summed into `buf[r - from]` instead.
fn forward(
    sym: &Symbolic<'_>,
    l_val: &[f64],
    v: &mut [f64],
    base: usize,
    cols: std::ops::Range<usize>,
    mut spill: Option<(usize, &mut Vec<f64>)>,
) {
    let (cp, ri) = (sym.l_col_ptr, sym.l_row);
    for j in cols {
        let vj = v[j - base];
        if vj == 0.0 {
            continue;
        }
        let (a, b) = (cp[j], cp[j + 1]);
        let (rows, ls) = (&ri[a..b], &l_val[a..b]);
        // a column's rows ascend: those inside `v` first, then the spilled ones
        let inside = match &spill {
            Some((from, _)) => rows.partition_point(|&r| r < *from),
            None => rows.len(),
        };
        for (&r, &lk) in rows[..inside].iter().zip(&ls[..inside]) {
            v[r - base] -= lk * vj;
        }
        if let Some((from, buf)) = &mut spill {
            for (&r, &lk) in rows[inside..].iter().zip(&ls[inside..]) {
                buf[r - *from] += lk * vj;
            }
        }
    }
}

/// `v <- L^-T v` over the columns `cols`, descending (`v` starts at row `base`); entries in rows
/// past `v` read `rest.1` (which starts at row `rest.0`).
fn backward(
    sym: &Symbolic<'_>,
    l_val: &[f64],
    v: &mut [f64],
    base: usize,
    cols: std::ops::Range<usize>,
    rest: (usize, &[f64]),
) {
    let (cp, ri) = (sym.l_col_ptr, sym.l_row);
    let end = base + v.len();
    let (rest_from, rest) = rest;
    for j in cols.rev() {
        let (a, b) = (cp[j], cp[j + 1]);
        let mut acc = v[j - base];
        for (&r, &lk) in ri[a..b].iter().zip(&l_val[a..b]) {
            let vr = if r < end {
                v[r - base]
            } else {
                rest[r - rest_from]
            };
            acc -= lk * vr;
        }
        v[j - base] = acc;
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

/// The column-compressed pattern of `entries` (`dim x dim`; each column's rows sorted, duplicates
/// merged): what `SymbolicSparseColMat::try_new_from_indices` builds, by a counting pass per
/// column instead of a sort of all the entries.
///
/// # Errors
/// [`crate::Error::QpSetup`] for an entry outside the matrix.
pub(crate) fn pattern_csc(
    dim: usize,
    entries: &[faer::sparse::Pair<usize, usize>],
) -> crate::error::Result<faer::sparse::SymbolicSparseColMat<usize>> {
    if let Some(p) = entries.iter().find(|p| p.row >= dim || p.col >= dim) {
        return Err(crate::error::Error::QpSetup {
            reason: format!(
                "KKT pattern: entry ({}, {}) outside {dim} x {dim}",
                p.row, p.col
            ),
        });
    }
    let mut start = vec![0usize; dim + 1];
    for p in entries {
        start[p.col + 1] += 1;
    }
    for j in 0..dim {
        start[j + 1] += start[j];
    }
    let mut next = start.clone();
    let mut rows = vec![0usize; entries.len()];
    for p in entries {
        rows[next[p.col]] = p.row;
        next[p.col] += 1;
    }
    let mut col_ptr = Vec::with_capacity(dim + 1);
    let mut row_idx = Vec::with_capacity(entries.len());
    col_ptr.push(0);
    for j in 0..dim {
        let col = &mut rows[start[j]..start[j + 1]];
        col.sort_unstable();
        let mut last = usize::MAX;
        for &r in col.iter() {
            if r != last {
                row_idx.push(r);
                last = r;
            }
        }
        col_ptr.push(row_idx.len());
    }
    Ok(faer::sparse::SymbolicSparseColMat::new_checked(
        dim, dim, col_ptr, None, row_idx,
    ))
}

/// The AMD order of the `dim x dim` symmetric pattern of `entries` (original indices, upper
/// triangle; duplicates allowed): `(perm_fwd, perm_inv)`, the order faer's symbolic Cholesky
/// takes with `SymmetricOrdering::Amd` and default parameters, without its symbolic analysis
/// (this crate's [`Ldl`] does its own).
fn amd_order(
    dim: usize,
    entries: &[faer::sparse::Pair<usize, usize>],
) -> crate::error::Result<(Vec<usize>, Vec<usize>)> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::sparse::linalg::amd;
    let setup = |reason: String| crate::error::Error::QpSetup { reason };
    let sym = pattern_csc(dim, entries)?;
    let mut perm_fwd = vec![0usize; dim];
    let mut perm_inv = vec![0usize; dim];
    let nnz = sym.row_idx().len();
    let mut mem = MemBuffer::try_new(amd::order_maybe_unsorted_scratch::<usize>(dim, nnz))
        .map_err(|e| setup(format!("AMD workspace: {e:?}")))?;
    amd::order_maybe_unsorted(
        &mut perm_fwd,
        &mut perm_inv,
        sym.as_ref(),
        amd::Control::default(),
        MemStack::new(&mut mem),
    )
    .map_err(|e| setup(format!("AMD ordering: {e:?}")))?;
    Ok((perm_fwd, perm_inv))
}

impl OrderedPattern {
    /// Orders the `dim x dim` pattern of `entries` (original indices, upper triangle, the
    /// diagonal included) once with AMD.
    ///
    /// # Errors
    /// [`crate::Error::QpSetup`] for an entry outside the matrix, or if faer's AMD fails.
    pub(crate) fn new(
        dim: usize,
        entries: &[faer::sparse::Pair<usize, usize>],
    ) -> crate::error::Result<Self> {
        use faer::sparse::Pair;
        let (perm_fwd, perm_inv) = amd_order(dim, entries)?;
        let permuted: Vec<Pair<usize, usize>> = entries
            .iter()
            .map(|p| upper(&perm_inv, p.row, p.col))
            .collect();
        let symbolic = pattern_csc(dim, &permuted)?;
        Ok(Self {
            symbolic,
            perm_fwd,
            perm_inv,
        })
    }

    /// A one-level nested dissection: `side[i]` puts every node in a first or a second half
    /// (e.g. by time along a trajectory); the first half's nodes with an entry to the second
    /// half become the separator. The order is the first half, the second half, then the
    /// separator, each block in its own AMD order, so the first two blocks are independent
    /// (nodes `0..n_primal` are primal, the rest dual rows; see the separator rule below)
    /// ([`Ldl::set_split`] with the returned sizes). Falls back to [`Self::new`] (sizes `None`)
    /// when a block would be empty.
    pub(crate) fn new_dissected(
        dim: usize,
        entries: &[faer::sparse::Pair<usize, usize>],
        side: &[bool],
        n_primal: usize,
    ) -> crate::error::Result<(Self, Option<(usize, usize)>)> {
        use faer::sparse::Pair;
        let setup = |reason: String| crate::error::Error::QpSetup { reason };
        if side.len() != dim {
            return Err(setup(format!("{} sides for {dim} nodes", side.len())));
        }
        // 0: first half, 1: second half, 2: separator
        let mut part: Vec<u8> = side.iter().map(|&s| u8::from(s)).collect();
        for p in entries {
            if side[p.row] != side[p.col] {
                let first = if side[p.row] { p.col } else { p.row };
                part[first] = 2;
            }
        }
        // A primal node may have a zero diagonal (a variable that enters only linear rows): its
        // pivot is only nonzero once one of its dual rows is eliminated. A primal node whose
        // dual neighbours all went to the separator would be eliminated first in its half (a
        // zero pivot, a wrong inertia), so it goes to the very end instead.
        let mut own_dual = vec![false; n_primal];
        let mut any_dual = vec![false; n_primal];
        for p in entries {
            for (a, b) in [(p.row, p.col), (p.col, p.row)] {
                if a < n_primal && b >= n_primal {
                    any_dual[a] = true;
                    own_dual[a] |= part[b] == part[a];
                }
            }
        }
        // (3: such a node, ordered after the whole separator, so after its dual rows)
        for i in 0..n_primal {
            if part[i] != 2 && any_dual[i] && !own_dual[i] {
                part[i] = 3;
            }
        }
        let mut blocks: [Vec<usize>; 4] = Default::default();
        for (i, &b) in part.iter().enumerate() {
            blocks[usize::from(b)].push(i);
        }
        if blocks[0].is_empty() || blocks[1].is_empty() {
            return Ok((Self::new(dim, entries)?, None));
        }
        let mut local = vec![usize::MAX; dim];
        for nodes in &blocks {
            for (li, &i) in nodes.iter().enumerate() {
                local[i] = li;
            }
        }
        // each block's own AMD order (the two halves on two threads)
        let order = |b: usize| -> crate::error::Result<Vec<usize>> {
            let nodes = &blocks[b];
            let sub: Vec<Pair<usize, usize>> = entries
                .iter()
                .filter(|p| usize::from(part[p.row]) == b && usize::from(part[p.col]) == b)
                .map(|p| Pair {
                    row: local[p.row],
                    col: local[p.col],
                })
                .chain((0..nodes.len()).map(|i| Pair { row: i, col: i }))
                .collect();
            let (fwd, _) = amd_order(nodes.len(), &sub)?;
            Ok(fwd.iter().map(|&li| nodes[li]).collect())
        };
        let (first, second) = rayon::join(|| order(0), || order(1));
        let mut perm_fwd = Vec::with_capacity(dim);
        perm_fwd.extend(first?);
        perm_fwd.extend(second?);
        perm_fwd.extend(order(2)?);
        perm_fwd.extend(order(3)?);
        let mut perm_inv = vec![0; dim];
        for (k, &i) in perm_fwd.iter().enumerate() {
            perm_inv[i] = k;
        }
        let permuted: Vec<Pair<usize, usize>> = entries
            .iter()
            .map(|p| upper(&perm_inv, p.row, p.col))
            .collect();
        let symbolic = pattern_csc(dim, &permuted)?;
        Ok((
            Self {
                symbolic,
                perm_fwd,
                perm_inv,
            },
            Some((blocks[0].len(), blocks[1].len())),
        ))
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

#[cfg(test)]
mod dissection_tests {
    use super::*;
    use faer::sparse::Pair;

    #[test]
    fn the_amd_order_is_the_one_faers_symbolic_cholesky_takes() {
        // the order `OrderedPattern` used before it called AMD directly
        use faer::sparse::linalg::cholesky::{SymmetricOrdering, factorize_symbolic_cholesky};
        let dim = 60;
        let mut e: Vec<Pair<usize, usize>> = (0..dim).map(|i| Pair { row: i, col: i }).collect();
        for k in 0..400usize {
            let (a, b) = ((k * 7919 + 3) % dim, (k * 104_729 + k / 7) % dim);
            e.push(Pair {
                row: a.min(b),
                col: a.max(b),
            });
        }
        let (fwd, inv) = amd_order(dim, &e).unwrap();
        let (sym, _) =
            faer::sparse::SymbolicSparseColMat::<usize>::try_new_from_indices(dim, dim, &e)
                .unwrap();
        let chol = factorize_symbolic_cholesky(
            sym.as_ref(),
            faer::Side::Upper,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .unwrap();
        let (f, i) = chol.perm().unwrap().arrays();
        assert_eq!((fwd.as_slice(), inv.as_slice()), (f, i));
        assert_ne!(fwd, (0..dim).collect::<Vec<_>>(), "a pattern AMD reorders");
    }

    #[test]
    fn the_counted_pattern_equals_faers_sorted_one_and_refuses_entries_outside() {
        // a scattered pattern with duplicates and an empty column
        let dim = 40;
        let mut e = Vec::new();
        for k in 0..600usize {
            let (a, b) = ((k * 7919) % dim, (k * 104_729 + k / 3) % dim);
            if a == 17 || b == 17 {
                continue;
            }
            e.push(Pair {
                row: a.min(b),
                col: a.max(b),
            });
        }
        let ours = pattern_csc(dim, &e).unwrap();
        let (faers, _) =
            faer::sparse::SymbolicSparseColMat::<usize>::try_new_from_indices(dim, dim, &e)
                .unwrap();
        assert_eq!(ours.col_ptr(), faers.col_ptr());
        assert_eq!(ours.row_idx(), faers.row_idx());
        assert!(ours.row_idx().len() < e.len(), "the duplicates were merged");
        let bad = [Pair { row: 3, col: dim }];
        let err = pattern_csc(dim, &bad).unwrap_err().to_string();
        assert!(err.contains("(3, 40) outside 40 x 40"), "{err}");
    }

    /// A trajectory-like quasi-definite KKT pattern with values: per block `b` three primal
    /// nodes `p, q, x` and, after all primal nodes, one dual row `d_b` linking the block to the
    /// next (a collocation row). Block `zero_x`'s `x` has a zero diagonal and enters only the
    /// previous block's row (a variable that enters only linear rows).
    fn chain(blocks: usize, zero_x: usize) -> (usize, usize, Vec<Pair<usize, usize>>, Vec<f64>) {
        let n_primal = 3 * blocks;
        let n = n_primal + blocks;
        let mut e = Vec::new();
        let mut v = Vec::new();
        let mut push = |i: usize, j: usize, x: f64| {
            e.push(Pair {
                row: i.min(j),
                col: i.max(j),
            });
            v.push(x);
        };
        for b in 0..blocks {
            let (p, q, x, d) = (3 * b, 3 * b + 1, 3 * b + 2, n_primal + b);
            let t = b as f64;
            push(p, p, 4.0 + (t * 0.7).sin());
            push(q, q, 3.0 + (t * 1.3).cos());
            push(x, x, if b == zero_x { 0.0 } else { 2.0 });
            push(p, q, 0.5 + 0.1 * (t * 0.3).sin());
            push(d, d, -1e-8);
            push(p, d, 1.0);
            push(q, d, -0.7 + 0.2 * (t * 0.9).cos());
            if b != zero_x {
                push(x, d, 1.0);
            }
            if b + 1 < blocks {
                push(3 * (b + 1), d, 0.8);
                push(3 * (b + 1) + 2, d, -1.0);
                push(q, 3 * (b + 1) + 1, 0.05);
            }
        }
        (n, n_primal, e, v)
    }

    /// The permuted CSC upper triangle (rows sorted) of `(entries, vals)` under `pat`.
    fn csc(
        pat: &OrderedPattern,
        e: &[Pair<usize, usize>],
        v: &[f64],
    ) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let cp = pat.symbolic.col_ptr().to_vec();
        let ri = pat.symbolic.row_idx().to_vec();
        let mut vals = vec![0.0; ri.len()];
        for (p, &x) in e.iter().zip(v) {
            vals[pat.slot(p.row, p.col).unwrap()] += x;
        }
        (cp, ri, vals)
    }

    fn solve_original(pat: &OrderedPattern, ldl: &Ldl, b: &[f64]) -> Vec<f64> {
        let mut x: Vec<f64> = pat.perm_fwd.iter().map(|&i| b[i]).collect();
        ldl.solve(&mut x);
        let mut out = vec![0.0; b.len()];
        for (k, &i) in pat.perm_fwd.iter().enumerate() {
            out[i] = x[k];
        }
        out
    }

    #[test]
    fn a_dissected_factorization_on_two_threads_solves_like_the_serial_one() {
        let (n, n_primal, e, v) = chain(40, 20);
        // primal nodes by position, dual rows by their block
        let side: Vec<bool> = (0..n)
            .map(|i| {
                if i < n_primal {
                    i >= n_primal / 2
                } else {
                    i - n_primal >= 20
                }
            })
            .collect();
        let (pat, split) = OrderedPattern::new_dissected(n, &e, &side, n_primal).unwrap();
        let (a, b) = split.expect("both halves are non-empty");
        assert!(n - a - b <= 6, "separator of {} nodes", n - a - b);
        let (cp, ri, vals) = csc(&pat, &e, &v);
        let mut par = Ldl::new(&cp, &ri);
        assert!(par.set_split(a, b));
        let mut ser = Ldl::new(&cp, &ri);
        let (i_par, i_ser) = (
            par.factor_inertia(&cp, &ri, &vals, 1e-300).unwrap(),
            ser.factor_inertia(&cp, &ri, &vals, 1e-300).unwrap(),
        );
        assert_eq!(i_par, i_ser);
        // one negative pivot per dual row and no zero pivot: the zero-diagonal `x` of the first
        // block of the second half (whose only row is in the separator) went after it
        assert_eq!(i_par, (n - n_primal, 0), "(negative, zero) pivots");
        let rhs: Vec<f64> = (0..n).map(|i| ((i * 7 % 11) as f64) - 5.0).collect();
        let (xp, xs) = (
            solve_original(&pat, &par, &rhs),
            solve_original(&pat, &ser, &rhs),
        );
        for i in 0..n {
            assert!(
                (xp[i] - xs[i]).abs() <= 1e-12 * (1.0 + xs[i].abs()),
                "x[{i}]: {} vs {}",
                xp[i],
                xs[i]
            );
        }
        // and the residual of the original system is small
        let mut kx = vec![0.0; n];
        for (p, &x) in e.iter().zip(&v) {
            kx[p.row] += x * xp[p.col];
            if p.row != p.col {
                kx[p.col] += x * xp[p.row];
            }
        }
        // (the -1e-8 dual diagonals make the system ill-conditioned: a loose bound)
        for i in 0..n {
            assert!(
                (kx[i] - rhs[i]).abs() < 1e-6,
                "row {i}: {} vs {}",
                kx[i],
                rhs[i]
            );
        }
    }

    #[test]
    fn a_split_the_pattern_does_not_allow_is_refused() {
        let (n, _, e, _) = chain(10, 10);
        let pat = OrderedPattern::new(n, &e).unwrap();
        let cp = pat.symbolic.col_ptr().to_vec();
        let ri = pat.symbolic.row_idx().to_vec();
        let mut ldl = Ldl::new(&cp, &ri);
        // AMD's order interleaves the chain, so its first half is not independent of the second
        assert!(!ldl.set_split(n / 2, n / 2));
        assert!(!ldl.set_split(0, n));
    }
}
