//! A primal-dual interior-point QP solver (Mehrotra predictor-corrector) for the SQP subproblems.
//!
//! Problem, in clarabel's form (so both backends take the same data):
//! `min 1/2 x^T P x + q^T x` s.t. `A x + s = b`, `s` in `{0}^nz x R+^(m - nz)`: the first `nz` rows
//! are equalities (`A_z x = b_z`), the others inequalities `G x + s = h`, `s >= 0`.
//!
//! Each iteration eliminates the inequality slacks and multipliers and solves the reduced,
//! quasi-definite KKT system
//! `[P + G^T W G + dp I, A_z^T; A_z, -dd I] [dx; dy] = r` with `W = diag(z / s)`.
//! In the SQP every inequality row (bounds, friction, voltage, clearance) lies inside one knot,
//! so `G^T W G` adds nothing outside the per-knot Hessian blocks and the KKT pattern is the same
//! at every iteration of every QP: it is analysed once (faer's AMD ordering, then the symbolic
//! phase of [`super::ldl::Ldl`] on the permuted pattern) and only refactorized numerically
//! (`L D L^T` with static and dynamic regularization, then iterative refinement against the
//! unregularized system). The data are Ruiz-equilibrated per solve.
//!
//! Warm start (SQP): the step `x = 0`, the previous QP's multipliers (rescaled to this QP's
//! equilibration) and the slacks `h` of the current point, slacks and inequality multipliers
//! floored at `warm_start_floor`; this halves the interior-point iterations per SQP iteration
//! (about 28 -> 12-16 on the jump QPs), the first QP starts from Mehrotra's heuristic point.
//!
//! Statuses: solved; almost solved (tolerances x100 when the iteration limit or a vanishing step
//! ends the run); primal infeasible (a Farkas certificate `A^T z = 0`, `b^T z < 0`, `z` in the
//! dual cone, found to tolerance on the normalized multipliers); stalled (the rows are linear,
//! so three long steps that do not cut the primal residual mean inconsistent linearized
//! equalities: the SQP then falls back to its elastic QP); iteration limit; numerical failure.
//! It never loops beyond `max_iter`.

use faer::sparse::{Pair, SymbolicSparseColMat};

use super::ldl::{Ldl, OrderedPattern};
use crate::error::{Error, Result};

/// Tolerances and limits of [`Ipm`].
#[derive(Clone, Debug)]
pub(crate) struct IpmSettings {
    /// Iteration limit.
    pub(crate) max_iter: u32,
    /// Relative primal and dual residual tolerance (equilibrated data).
    pub(crate) tol_feas: f64,
    /// Absolute duality-gap tolerance `s^T z`.
    pub(crate) tol_gap_abs: f64,
    /// Relative duality-gap tolerance.
    pub(crate) tol_gap_rel: f64,
    /// Tolerance of the primal infeasibility certificate.
    pub(crate) tol_infeas: f64,
    /// Static regularization of the primal KKT diagonal (`+dp`).
    pub(crate) static_reg: f64,
    /// Static regularization of the dual (equality) KKT diagonal (`-dd`).
    pub(crate) static_reg_dual: f64,
    /// Iterative refinement steps per KKT solve (at most).
    pub(crate) refine_steps: usize,
    /// Refinement stops when the KKT residual is below this, relative to the right-hand side.
    pub(crate) refine_tol: f64,
    /// Ruiz equilibration passes.
    pub(crate) equilibrate_passes: usize,
    /// Start from the previous QP's multipliers and a zero step (SQP warm start).
    pub(crate) warm_start: bool,
    /// Smallest initial slack and inequality multiplier of a warm start (equilibrated units).
    pub(crate) warm_start_floor: f64,
}

impl Default for IpmSettings {
    fn default() -> Self {
        Self {
            max_iter: 100,
            tol_feas: 1e-8,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            tol_infeas: 1e-8,
            static_reg: 1e-8,
            static_reg_dual: 1e-8,
            refine_steps: 2,
            refine_tol: 1e-10,
            equilibrate_passes: 10,
            warm_start: true,
            warm_start_floor: 1e-2,
        }
    }
}

/// Why [`Ipm::solve`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum IpmStatus {
    /// All tolerances met.
    Solved,
    /// Tolerances met within a factor 100 when the run had to stop.
    AlmostSolved,
    /// A primal infeasibility certificate was found.
    PrimalInfeasible,
    /// The iteration limit was reached far from the tolerances.
    MaxIterations,
    /// The duality gap closed but the primal residual stays above tolerance (inconsistent
    /// linearized equalities, to the accuracy of the regularization).
    Stalled,
    /// The KKT factorization failed or produced non-finite values.
    NumericalError,
}

/// The result of [`Ipm::solve`] (in the unscaled variables).
#[derive(Clone, Debug)]
pub(crate) struct IpmSolution {
    /// Status.
    pub(crate) status: IpmStatus,
    /// Primal solution.
    pub(crate) x: Vec<f64>,
    /// Multipliers of all `m` rows (equalities first), clarabel's sign convention:
    /// `P x + q + A^T z = 0`.
    pub(crate) z: Vec<f64>,
    /// Iterations.
    pub(crate) iterations: u32,
}

/// One product `w_r G_ra G_rb` of `G^T W G` and where it goes in the KKT values.
#[derive(Clone, Copy, Debug)]
struct GwgTerm {
    row: usize,
    a: usize,
    b: usize,
    pos: usize,
}

/// The interior-point solver for one fixed pattern of `P` (upper CSC) and `A` (CSC).
pub(crate) struct Ipm {
    n: usize,
    m: usize,
    nz: usize,
    settings: IpmSettings,
    p_col_ptr: Vec<usize>,
    p_row_idx: Vec<usize>,
    a_col_ptr: Vec<usize>,
    a_row_idx: Vec<usize>,
    /// KKT position of each P value.
    p_pos: Vec<usize>,
    /// KKT position of each A value (equality rows; `usize::MAX` for inequality rows).
    a_pos: Vec<usize>,
    gwg: Vec<GwgTerm>,
    /// KKT position of the diagonal `n + nz`.
    diag_pos: Vec<usize>,
    kkt_symbolic: SymbolicSparseColMat<usize>,
    kkt_vals: Vec<f64>,
    ldl: Ldl,
    /// Expected pivot signs (permuted order).
    signs: Vec<i8>,
    /// KKT position `k` holds original unknown `perm_fwd[k]`.
    perm_fwd: Vec<usize>,
    /// Original unknown `i` sits at KKT position `perm_inv[i]`.
    perm_inv: Vec<usize>,
    work: Vec<f64>,
    work2: Vec<f64>,
    /// Multipliers of the last solved QP (warm start of the next one).
    last_z: Option<Vec<f64>>,
    /// Triangular solves of the current QP (diagnostics).
    backsolves: usize,
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl Ipm {
    /// Analyse the patterns: `P` upper-triangular CSC (`n x n`), `A` CSC (`m x n`), the first
    /// `nz` rows of `A` equalities.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        n: usize,
        m: usize,
        nz: usize,
        p_col_ptr: &[usize],
        p_row_idx: &[usize],
        a_col_ptr: &[usize],
        a_row_idx: &[usize],
        settings: IpmSettings,
    ) -> Result<Self> {
        let setup = |reason: String| Error::QpSetup { reason };
        if p_col_ptr.len() != n + 1 || a_col_ptr.len() != n + 1 || nz > m {
            return Err(setup(format!(
                "pattern sizes: P {} column pointers, A {}, n = {n}, m = {m}, nz = {nz}",
                p_col_ptr.len(),
                a_col_ptr.len()
            )));
        }
        let mut idx: Vec<Pair<usize, usize>> = Vec::new();
        // 1. P (upper)
        for j in 0..n {
            for k in p_col_ptr[j]..p_col_ptr[j + 1] {
                let i = p_row_idx[k];
                if i > j {
                    return Err(setup(format!("P entry ({i}, {j}) below the diagonal")));
                }
                idx.push(Pair { row: i, col: j });
            }
        }
        // 2. rows of G (inequality rows of A) as lists of (col, value index)
        let mut g_rows: Vec<Vec<(usize, usize)>> = vec![Vec::new(); m - nz];
        for j in 0..n {
            for k in a_col_ptr[j]..a_col_ptr[j + 1] {
                let r = a_row_idx[k];
                if r >= m {
                    return Err(setup(format!("A row index {r} >= m = {m}")));
                }
                if r >= nz {
                    g_rows[r - nz].push((j, k));
                } else {
                    idx.push(Pair { row: j, col: n + r });
                }
            }
        }
        for row in &g_rows {
            for (ia, &(ca, _)) in row.iter().enumerate() {
                for &(cb, _) in &row[ia..] {
                    idx.push(Pair {
                        row: ca.min(cb),
                        col: ca.max(cb),
                    });
                }
            }
        }
        for i in 0..n + nz {
            idx.push(Pair { row: i, col: i });
        }
        let dim = n + nz;
        // fill-reducing order (AMD) once; the KKT is then stored in that order, so the numeric
        // factorizations and solves need no permutation
        let pattern = OrderedPattern::new(dim, &idx)?;
        let pos = |i: usize, j: usize| -> Result<usize> {
            pattern
                .slot(i, j)
                .ok_or_else(|| setup(format!("KKT entry ({i}, {j}) missing")))
        };
        let mut p_pos = Vec::with_capacity(p_row_idx.len());
        for j in 0..n {
            for k in p_col_ptr[j]..p_col_ptr[j + 1] {
                p_pos.push(pos(p_row_idx[k], j)?);
            }
        }
        let mut a_pos = vec![usize::MAX; a_row_idx.len()];
        for j in 0..n {
            for k in a_col_ptr[j]..a_col_ptr[j + 1] {
                let r = a_row_idx[k];
                if r < nz {
                    a_pos[k] = pos(j, n + r)?;
                }
            }
        }
        let mut gwg = Vec::new();
        for (r, row) in g_rows.iter().enumerate() {
            for (ia, &(ca, ka)) in row.iter().enumerate() {
                for &(cb, kb) in &row[ia..] {
                    gwg.push(GwgTerm {
                        row: r,
                        a: ka,
                        b: kb,
                        pos: pos(ca, cb)?,
                    });
                }
            }
        }
        let diag_pos = (0..dim).map(|i| pos(i, i)).collect::<Result<Vec<_>>>()?;
        let OrderedPattern {
            symbolic: kkt_symbolic,
            perm_fwd,
            perm_inv,
        } = pattern;
        let ldl = Ldl::new(kkt_symbolic.col_ptr(), kkt_symbolic.row_idx());
        tracing::debug!(
            dim,
            kkt_nnz = kkt_symbolic.row_idx().len(),
            factor_nnz = ldl.factor_nnz(),
            factor_flops = ldl.factor_flops(),
            "interior-point KKT analysed"
        );
        let signs = perm_fwd
            .iter()
            .map(|&i| if i < n { 1 } else { -1 })
            .collect();
        Ok(Self {
            n,
            m,
            nz,
            settings,
            p_col_ptr: p_col_ptr.to_vec(),
            p_row_idx: p_row_idx.to_vec(),
            a_col_ptr: a_col_ptr.to_vec(),
            a_row_idx: a_row_idx.to_vec(),
            p_pos,
            a_pos,
            gwg,
            diag_pos,
            kkt_vals: vec![0.0; kkt_symbolic.row_idx().len()],
            kkt_symbolic,
            ldl,
            signs,
            perm_fwd,
            perm_inv,
            work: vec![0.0; dim],
            work2: vec![0.0; dim],
            backsolves: 0,
            last_z: None,
        })
    }

    fn p_mul(&self, p: &[f64], x: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..self.n {
            for k in self.p_col_ptr[j]..self.p_col_ptr[j + 1] {
                let i = self.p_row_idx[k];
                out[i] += p[k] * x[j];
                if i != j {
                    out[j] += p[k] * x[i];
                }
            }
        }
    }

    fn a_mul(&self, a: &[f64], x: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..self.n {
            for k in self.a_col_ptr[j]..self.a_col_ptr[j + 1] {
                out[self.a_row_idx[k]] += a[k] * x[j];
            }
        }
    }

    fn at_mul(&self, a: &[f64], z: &[f64], out: &mut [f64]) {
        for j in 0..self.n {
            let mut acc = 0.0;
            for k in self.a_col_ptr[j]..self.a_col_ptr[j + 1] {
                acc += a[k] * z[self.a_row_idx[k]];
            }
            out[j] = acc;
        }
    }

    /// Ruiz equilibration of `[P A^T; A 0]`: column scaling `d`, row scaling `e`, cost scale `c`.
    fn equilibrate(&self, p: &[f64], q: &[f64], a: &[f64]) -> (Vec<f64>, Vec<f64>, f64) {
        let (n, m) = (self.n, self.m);
        let mut d = vec![1.0; n];
        let mut e = vec![1.0; m];
        let mut cn = vec![0.0f64; n];
        let mut rn = vec![0.0f64; m];
        let clamp = |v: f64| if v > 1e-8 { v.clamp(1e-4, 1e4) } else { 1.0 };
        for _ in 0..self.settings.equilibrate_passes {
            cn.iter_mut().for_each(|v| *v = 0.0);
            rn.iter_mut().for_each(|v| *v = 0.0);
            for j in 0..n {
                for k in self.p_col_ptr[j]..self.p_col_ptr[j + 1] {
                    let i = self.p_row_idx[k];
                    let v = (p[k] * d[i] * d[j]).abs();
                    cn[j] = cn[j].max(v);
                    cn[i] = cn[i].max(v);
                }
                for k in self.a_col_ptr[j]..self.a_col_ptr[j + 1] {
                    let r = self.a_row_idx[k];
                    let v = (a[k] * e[r] * d[j]).abs();
                    cn[j] = cn[j].max(v);
                    rn[r] = rn[r].max(v);
                }
            }
            for j in 0..n {
                d[j] /= clamp(cn[j]).sqrt();
            }
            for r in 0..m {
                e[r] /= clamp(rn[r]).sqrt();
            }
        }
        // cost scaling: bring the scaled gradient and the mean Hessian column norm to ~1
        let mut pn = vec![0.0f64; n];
        for j in 0..n {
            for k in self.p_col_ptr[j]..self.p_col_ptr[j + 1] {
                let i = self.p_row_idx[k];
                let v = (p[k] * d[i] * d[j]).abs();
                pn[j] = pn[j].max(v);
                pn[i] = pn[i].max(v);
            }
        }
        let mean_p = if n > 0 {
            pn.iter().sum::<f64>() / n as f64
        } else {
            0.0
        };
        let qn = q
            .iter()
            .zip(&d)
            .fold(0.0f64, |mx, (a, b)| mx.max((a * b).abs()));
        let c = 1.0 / clamp(mean_p.max(qn));
        (d, e, c)
    }

    /// Assemble the reduced KKT values for weights `w` (per inequality row) and factorize.
    fn factor(&mut self, p: &[f64], a: &[f64], w: &[f64]) -> bool {
        let (dp, dd) = (self.settings.static_reg, self.settings.static_reg_dual);
        self.kkt_vals.iter_mut().for_each(|v| *v = 0.0);
        for (k, &pos) in self.p_pos.iter().enumerate() {
            self.kkt_vals[pos] += p[k];
        }
        for (k, &pos) in self.a_pos.iter().enumerate() {
            if pos != usize::MAX {
                self.kkt_vals[pos] += a[k];
            }
        }
        for t in &self.gwg {
            self.kkt_vals[t.pos] += w[t.row] * a[t.a] * a[t.b];
        }
        for (i, &pos) in self.diag_pos.iter().enumerate() {
            self.kkt_vals[pos] += if i < self.n { dp } else { -dd };
        }
        self.ldl.factor(
            self.kkt_symbolic.col_ptr(),
            self.kkt_symbolic.row_idx(),
            &self.kkt_vals,
            &self.signs,
            1e-7,
            1e-13,
        )
    }

    /// `K v` with the unregularized KKT matrix (the assembled values minus the static terms), in
    /// the permuted order.
    fn kkt_mul(&self, v: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        let cp = self.kkt_symbolic.col_ptr();
        let ri = self.kkt_symbolic.row_idx();
        for j in 0..v.len() {
            let vj = v[j];
            let mut acc = 0.0;
            for k in cp[j]..cp[j + 1] {
                let i = ri[k];
                let val = self.kkt_vals[k];
                out[i] += val * vj;
                if i != j {
                    acc += val * v[i];
                }
            }
            out[j] += acc;
        }
        let (dp, dd) = (self.settings.static_reg, self.settings.static_reg_dual);
        for (o, (&sg, &vi)) in out.iter_mut().zip(self.signs.iter().zip(v)) {
            *o -= if sg > 0 { dp * vi } else { -dd * vi };
        }
    }

    /// Solve `K sol = rhs` (original order) with the factor and iterative refinement; returns
    /// false on non-finite values.
    fn kkt_solve(&mut self, rhs: &[f64], sol: &mut [f64]) -> bool {
        let dim = rhs.len();
        let mut r = std::mem::take(&mut self.work);
        let mut xs = std::mem::take(&mut self.work2);
        for k in 0..dim {
            r[k] = rhs[self.perm_fwd[k]];
        }
        xs.copy_from_slice(&r);
        self.backsolve(&mut xs);
        let rn = inf_norm(&r);
        let mut res = vec![0.0; dim];
        let mut last = f64::INFINITY;
        for _ in 0..self.settings.refine_steps {
            self.kkt_mul(&xs, &mut res);
            for k in 0..dim {
                res[k] = r[k] - res[k];
            }
            // stop when accurate, or when refinement stagnates (regularized near-null space)
            let e = inf_norm(&res);
            if e <= self.settings.refine_tol * (1.0 + rn) || e > 0.2 * last {
                break;
            }
            last = e;
            self.backsolve(&mut res);
            for k in 0..dim {
                xs[k] += res[k];
            }
        }
        for i in 0..dim {
            sol[i] = xs[self.perm_inv[i]];
        }
        self.work = r;
        self.work2 = xs;
        sol.iter().all(|v| v.is_finite())
    }

    fn backsolve(&mut self, v: &mut [f64]) {
        self.backsolves += 1;
        self.ldl.solve(v);
    }

    /// Solve the QP with values `p` (pattern of `P`), `q`, `a` (pattern of `A`) and `b`.
    pub(crate) fn solve(&mut self, p: &[f64], q: &[f64], a: &[f64], b: &[f64]) -> IpmSolution {
        let (n, m, nz) = (self.n, self.m, self.nz);
        let mg = m - nz;
        let fail = |status: IpmStatus, iterations: u32| IpmSolution {
            status,
            x: vec![0.0; n],
            z: vec![0.0; m],
            iterations,
        };
        if p.iter().chain(q).chain(a).chain(b).any(|v| !v.is_finite()) {
            return fail(IpmStatus::NumericalError, 0);
        }
        // equilibrated data
        let (d, e, c) = self.equilibrate(p, q, a);
        let mut ps = p.to_vec();
        for j in 0..n {
            for k in self.p_col_ptr[j]..self.p_col_ptr[j + 1] {
                ps[k] *= c * d[self.p_row_idx[k]] * d[j];
            }
        }
        let qs: Vec<f64> = q.iter().zip(&d).map(|(v, dj)| c * v * dj).collect();
        let mut as_ = a.to_vec();
        for j in 0..n {
            for k in self.a_col_ptr[j]..self.a_col_ptr[j + 1] {
                as_[k] *= e[self.a_row_idx[k]] * d[j];
            }
        }
        let bs: Vec<f64> = b.iter().zip(&e).map(|(v, er)| v * er).collect();
        let (bz, h) = bs.split_at(nz);
        let dim = n + nz;
        let st = self.settings.clone();

        let mut sol = vec![0.0; dim];
        let mut rhs = vec![0.0; dim];
        let tau = st.warm_start_floor;
        let warm = self
            .last_z
            .as_ref()
            .filter(|lz| st.warm_start && lz.len() == m)
            .map(|lz| {
                // the previous QP's multipliers (rescaled to this QP) and the step d = 0, whose
                // slacks are h; both pushed off the boundary
                let y: Vec<f64> = (0..nz).map(|r| c * lz[r] / e[r]).collect();
                let z: Vec<f64> = (nz..m).map(|r| (c * lz[r] / e[r]).max(tau)).collect();
                let s: Vec<f64> = h.iter().map(|v| v.max(tau)).collect();
                (vec![0.0; n], y, s, z)
            });
        let (mut x, mut y, mut s, mut z) = match warm {
            Some(w) => w,
            None => {
                // [P + G^T G, A_z^T; A_z, 0] [x; y] = [-q + G^T h; b_z], s = h - G x, z = -s
                let mut gth_full = vec![0.0; m];
                gth_full[nz..].copy_from_slice(h);
                let mut gth = vec![0.0; n];
                self.at_mul(&as_, &gth_full, &mut gth);
                for j in 0..n {
                    rhs[j] = -qs[j] + gth[j];
                }
                rhs[n..].copy_from_slice(bz);
                if !self.factor(&ps, &as_, &vec![1.0; mg]) {
                    return fail(IpmStatus::NumericalError, 0);
                }
                if !self.kkt_solve(&rhs, &mut sol) {
                    return fail(IpmStatus::NumericalError, 0);
                }
                let x = sol[..n].to_vec();
                let y = sol[n..].to_vec();
                let mut ax = vec![0.0; m];
                self.a_mul(&as_, &x, &mut ax);
                let mut s: Vec<f64> = (0..mg).map(|i| h[i] - ax[nz + i]).collect();
                let mut z: Vec<f64> = s.iter().map(|v| -v).collect();
                // Mehrotra's shifts: make both positive, then balance the products s_i z_i
                for v in [&mut s, &mut z] {
                    let shift = (-1.5 * v.iter().fold(f64::INFINITY, |mn, x| mn.min(*x))).max(0.0);
                    v.iter_mut().for_each(|x| *x += shift);
                }
                let sz = dot(&s, &z);
                let (ssum, zsum) = (s.iter().sum::<f64>(), z.iter().sum::<f64>());
                if mg > 0 && sz > 0.0 && ssum > 0.0 && zsum > 0.0 {
                    let (ds, dz) = (0.5 * sz / zsum, 0.5 * sz / ssum);
                    s.iter_mut().for_each(|x| *x += ds);
                    z.iter_mut().for_each(|x| *x += dz);
                } else {
                    s.iter_mut().for_each(|x| *x = x.max(1.0));
                    z.iter_mut().for_each(|x| *x = x.max(1.0));
                }
                (x, y, s, z)
            }
        };
        let mut ax = vec![0.0; m];

        let mut px = vec![0.0; n];
        let mut aty = vec![0.0; n];
        let mut yz = vec![0.0; m];
        let mut rx = vec![0.0; n];
        let mut ry = vec![0.0; nz];
        let mut rz = vec![0.0; mg];
        let mut w = vec![0.0; mg];
        let mut gtv = vec![0.0; n];
        let mut tmp_m = vec![0.0; m];
        let mut gdx = vec![0.0; m];
        let mut dx_aff = vec![0.0; n];
        let mut ds_aff = vec![0.0; mg];
        let mut dz_aff = vec![0.0; mg];
        let bn = inf_norm(bz);
        let hn = inf_norm(h);
        let qn = inf_norm(&qs);
        let mut status = IpmStatus::MaxIterations;
        let mut iterations = 0;
        let mut almost = false;
        let mut stall = 0;
        let mut last_res_p = f64::INFINITY;
        let mut last_alpha = 0.0;
        for it in 0..=st.max_iter {
            iterations = it;
            // residuals
            self.p_mul(&ps, &x, &mut px);
            yz[..nz].copy_from_slice(&y);
            yz[nz..].copy_from_slice(&z);
            self.at_mul(&as_, &yz, &mut aty);
            self.a_mul(&as_, &x, &mut ax);
            for j in 0..n {
                rx[j] = px[j] + qs[j] + aty[j];
            }
            for r in 0..nz {
                ry[r] = ax[r] - bz[r];
            }
            for i in 0..mg {
                rz[i] = ax[nz + i] + s[i] - h[i];
            }
            let gap = dot(&s, &z);
            let xpx = dot(&x, &px);
            let pobj = 0.5 * xpx + dot(&qs, &x);
            let dobj = -0.5 * xpx - dot(bz, &y) - dot(h, &z);
            let res_eq = inf_norm(&ry) / (1.0 + bn.max(inf_norm(&ax[..nz])));
            let res_in = inf_norm(&rz) / (1.0 + hn.max(inf_norm(&ax[nz..])));
            let res_d = inf_norm(&rx) / (1.0 + qn.max(inf_norm(&px)).max(inf_norm(&aty)));
            let res_p = res_eq.max(res_in);
            let gap_ok = |f: f64| {
                gap <= f * st.tol_gap_abs
                    || gap <= f * st.tol_gap_rel * pobj.abs().min(dobj.abs()).max(1.0)
            };
            if res_p <= st.tol_feas && res_d <= st.tol_feas && gap_ok(1.0) {
                status = IpmStatus::Solved;
                break;
            }
            tracing::trace!(it, res_p, res_d, gap, pobj, dobj, "interior-point iterate");
            almost = res_p <= 100.0 * st.tol_feas && res_d <= 100.0 * st.tol_feas && gap_ok(100.0);
            // primal infeasibility certificate: A^T [y; z] ~ 0 with b^T [y; z] < 0 (z >= 0)
            let btz = dot(bz, &y) + dot(h, &z);
            if btz < 0.0 && inf_norm(&aty) <= st.tol_infeas * (-btz) && res_p > st.tol_feas {
                status = IpmStatus::PrimalInfeasible;
                break;
            }
            // The rows are linear: a step of length alpha cuts the primal residual by (1 -
            // alpha). Three long steps without that progress mean the linearized equalities are
            // inconsistent (to the accuracy of the regularization): accept the point at the
            // reduced primal tolerance once the dual residual and the gap are met, or stop.
            if it > 0 && last_alpha > 0.5 && res_p > st.tol_feas && res_p > 0.75 * last_res_p {
                stall += 1;
            }
            last_res_p = res_p;
            if stall >= 3 {
                status = IpmStatus::Stalled;
                break;
            }
            if it == st.max_iter {
                break;
            }
            // Newton systems
            for i in 0..mg {
                w[i] = z[i] / s[i];
            }
            if !self.factor(&ps, &as_, &w) {
                status = IpmStatus::NumericalError;
                break;
            }
            let mu = gap / mg.max(1) as f64;
            // direction for a complementarity residual rc: rhs = [-rx - G^T (W rz - rc/s); -ry]
            let mut direction = |this: &mut Self,
                                 rc: &[f64],
                                 dx: &mut [f64],
                                 dy: &mut [f64],
                                 ds: &mut [f64],
                                 dz: &mut [f64]|
             -> bool {
                tmp_m[..nz].iter_mut().for_each(|v| *v = 0.0);
                for i in 0..mg {
                    tmp_m[nz + i] = w[i] * rz[i] - rc[i] / s[i];
                }
                this.at_mul(&as_, &tmp_m, &mut gtv);
                for j in 0..n {
                    rhs[j] = -rx[j] - gtv[j];
                }
                for r in 0..nz {
                    rhs[n + r] = -ry[r];
                }
                if !this.kkt_solve(&rhs, &mut sol) {
                    return false;
                }
                dx.copy_from_slice(&sol[..n]);
                dy.copy_from_slice(&sol[n..]);
                this.a_mul(&as_, dx, &mut gdx);
                for i in 0..mg {
                    let g = gdx[nz + i];
                    dz[i] = w[i] * (g + rz[i]) - rc[i] / s[i];
                    ds[i] = -rz[i] - g;
                }
                true
            };
            let step_to_boundary = |v: &[f64], dv: &[f64]| -> f64 {
                v.iter().zip(dv).fold(
                    f64::INFINITY,
                    |a, (&vi, &di)| {
                        if di < 0.0 { a.min(-vi / di) } else { a }
                    },
                )
            };
            // predictor
            let rc_aff: Vec<f64> = s.iter().zip(&z).map(|(a, b)| a * b).collect();
            let mut dy_aff = vec![0.0; nz];
            if !direction(
                self,
                &rc_aff,
                &mut dx_aff,
                &mut dy_aff,
                &mut ds_aff,
                &mut dz_aff,
            ) {
                status = IpmStatus::NumericalError;
                break;
            }
            let a_aff = step_to_boundary(&s, &ds_aff)
                .min(step_to_boundary(&z, &dz_aff))
                .min(1.0);
            let gap_aff: f64 = (0..mg)
                .map(|i| (s[i] + a_aff * ds_aff[i]) * (z[i] + a_aff * dz_aff[i]))
                .sum();
            let sigma = if gap > 0.0 {
                (gap_aff / gap).clamp(0.0, 1.0).powi(3)
            } else {
                0.0
            };
            // corrector
            let rc: Vec<f64> = (0..mg)
                .map(|i| s[i] * z[i] + ds_aff[i] * dz_aff[i] - sigma * mu)
                .collect();
            let mut dx = vec![0.0; n];
            let mut dy = vec![0.0; nz];
            let mut ds = vec![0.0; mg];
            let mut dz = vec![0.0; mg];
            if !direction(self, &rc, &mut dx, &mut dy, &mut ds, &mut dz) {
                status = IpmStatus::NumericalError;
                break;
            }
            let alpha = (0.99 * step_to_boundary(&s, &ds).min(step_to_boundary(&z, &dz))).min(1.0);
            if alpha < 1e-10 {
                break;
            }
            last_alpha = alpha;
            tracing::trace!(alpha, sigma, "interior-point step");
            for j in 0..n {
                x[j] += alpha * dx[j];
            }
            for r in 0..nz {
                y[r] += alpha * dy[r];
            }
            for i in 0..mg {
                s[i] += alpha * ds[i];
                z[i] += alpha * dz[i];
            }
        }
        tracing::debug!(
            ?status,
            iterations,
            backsolves = self.backsolves,
            "interior point"
        );
        self.backsolves = 0;
        if status == IpmStatus::MaxIterations && almost {
            status = IpmStatus::AlmostSolved;
        }
        if status == IpmStatus::NumericalError {
            return fail(status, iterations);
        }
        // unscale: x = D x~, multipliers = E z~ / c
        let xu: Vec<f64> = x.iter().zip(&d).map(|(v, dj)| v * dj).collect();
        let mut zu = Vec::with_capacity(m);
        zu.extend(y.iter().zip(&e[..nz]).map(|(v, er)| v * er / c));
        zu.extend(z.iter().zip(&e[nz..]).map(|(v, er)| v * er / c));
        self.last_z =
            matches!(status, IpmStatus::Solved | IpmStatus::AlmostSolved).then(|| zu.clone());
        IpmSolution {
            status,
            x: xu,
            z: zu,
            iterations,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{
        DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
    };

    /// Deterministic uniform numbers in [-1, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    /// A QP in clarabel form: dense upper P, dense A (rows: nz equalities, then inequalities).
    struct Dense {
        n: usize,
        nz: usize,
        p: Vec<Vec<f64>>,
        q: Vec<f64>,
        a: Vec<Vec<f64>>,
        b: Vec<f64>,
    }

    /// CSC of the dense matrix (entries with |v| > 0 kept; `upper` keeps i <= j only).
    fn csc(m: &[Vec<f64>], ncols: usize, upper: bool) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let (mut cp, mut ri, mut v) = (vec![0], Vec::new(), Vec::new());
        for j in 0..ncols {
            for (i, row) in m.iter().enumerate() {
                if row[j] != 0.0 && (!upper || i <= j) {
                    ri.push(i);
                    v.push(row[j]);
                }
            }
            cp.push(ri.len());
        }
        (cp, ri, v)
    }

    fn random_qp(rng: &mut Lcg, n: usize, nz: usize, ng: usize) -> Dense {
        // P = M M^T + 1e-2 I (some columns with zero curvature rows to make it only PSD-ish)
        let mm: Vec<Vec<f64>> = (0..n)
            .map(|_| (0..n / 2).map(|_| rng.next()).collect())
            .collect();
        let mut p = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in 0..n {
                p[i][j] = (0..n / 2).map(|k| mm[i][k] * mm[j][k]).sum::<f64>();
            }
            p[i][i] += 1e-2;
        }
        let q: Vec<f64> = (0..n).map(|_| 3.0 * rng.next()).collect();
        let x0: Vec<f64> = (0..n).map(|_| rng.next()).collect();
        let mut a = Vec::new();
        let mut b = Vec::new();
        for r in 0..nz + ng {
            // sparse-ish rows
            let row: Vec<f64> = (0..n)
                .map(|_| {
                    if rng.next() > 0.3 {
                        0.0
                    } else {
                        rng.next() * 4.0
                    }
                })
                .collect();
            let ax: f64 = row.iter().zip(&x0).map(|(a, x)| a * x).sum();
            b.push(if r < nz {
                ax
            } else {
                ax + 0.5 * (rng.next() + 1.0)
            });
            a.push(row);
        }
        // bounds |x_i| <= 2 as inequality rows
        for i in 0..n {
            for sgn in [1.0, -1.0] {
                let mut row = vec![0.0; n];
                row[i] = sgn;
                a.push(row);
                b.push(2.0);
            }
        }
        Dense { n, nz, p, q, a, b }
    }

    fn ipm_solve(d: &Dense) -> IpmSolution {
        let (pc, pr, pv) = csc(&d.p, d.n, true);
        let (ac, ar, av) = csc(&d.a, d.n, false);
        let mut ipm = Ipm::new(
            d.n,
            d.a.len(),
            d.nz,
            &pc,
            &pr,
            &ac,
            &ar,
            IpmSettings::default(),
        )
        .unwrap();
        ipm.solve(&pv, &d.q, &av, &d.b)
    }

    fn clarabel_solve(d: &Dense) -> (SolverStatus, Vec<f64>, Vec<f64>) {
        let (pc, pr, pv) = csc(&d.p, d.n, true);
        let (ac, ar, av) = csc(&d.a, d.n, false);
        let p = CscMatrix::new(d.n, d.n, pc, pr, pv);
        let a = CscMatrix::new(d.a.len(), d.n, ac, ar, av);
        let cones = [
            SupportedConeT::ZeroConeT(d.nz),
            SupportedConeT::NonnegativeConeT(d.a.len() - d.nz),
        ];
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: 1e-10,
            tol_gap_rel: 1e-10,
            tol_feas: 1e-10,
            ..DefaultSettings::default()
        };
        let mut s = DefaultSolver::new(&p, &d.q, &a, &d.b, &cones, settings).unwrap();
        s.solve();
        (
            s.solution.status,
            s.solution.x.clone(),
            s.solution.z.clone(),
        )
    }

    /// Random feasible, strictly convex QPs: the same primal and dual solution as clarabel.
    #[test]
    fn random_convex_qps_match_clarabel() {
        let mut rng = Lcg(7);
        for case in 0..40 {
            let n = 4 + case % 13;
            let d = random_qp(&mut rng, n, case % 4, 2 + case % 9);
            let own = ipm_solve(&d);
            let (cs, cx, cz) = clarabel_solve(&d);
            assert_eq!(cs, SolverStatus::Solved, "case {case}: clarabel");
            assert_eq!(own.status, IpmStatus::Solved, "case {case}: own");
            let scale = 1.0 + cx.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (a, b) in own.x.iter().zip(&cx) {
                assert!((a - b).abs() <= 1e-6 * scale, "case {case}: x {a} vs {b}");
            }
            let zs = 1.0 + cz.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (a, b) in own.z.iter().zip(&cz) {
                assert!((a - b).abs() <= 1e-5 * zs, "case {case}: z {a} vs {b}");
            }
            assert!(
                own.iterations < 40,
                "case {case}: {} iterations",
                own.iterations
            );
        }
    }

    /// x0 = 1 (equality) against x0 <= 0.5, and x0 >= 1 against x0 <= 0 (inequalities only):
    /// a primal-infeasible status, in few iterations.
    #[test]
    fn infeasible_qps_are_reported() {
        let eq = Dense {
            n: 2,
            nz: 1,
            p: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
            q: vec![0.0, 1.0],
            a: vec![vec![1.0, 0.0], vec![1.0, 0.0]],
            b: vec![1.0, 0.5],
        };
        let ineq = Dense {
            n: 2,
            nz: 0,
            p: vec![vec![1.0, 0.0], vec![0.0, 0.0]],
            q: vec![0.0, 1.0],
            a: vec![vec![-1.0, 0.0], vec![1.0, 0.0], vec![0.0, -1.0]],
            b: vec![-1.0, 0.0, 3.0],
        };
        for (name, d) in [("equality", eq), ("inequality", ineq)] {
            let own = ipm_solve(&d);
            assert_eq!(own.status, IpmStatus::PrimalInfeasible, "{name}");
            assert!(own.iterations <= 50, "{name}: {}", own.iterations);
        }
    }

    /// Non-finite data is a numerical-error status, not a panic.
    #[test]
    fn non_finite_data_is_rejected() {
        let mut d = random_qp(&mut Lcg(3), 5, 1, 3);
        d.q[2] = f64::NAN;
        assert_eq!(ipm_solve(&d).status, IpmStatus::NumericalError);
    }
}
