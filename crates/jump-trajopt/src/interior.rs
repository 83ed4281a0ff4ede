//! A primal-dual interior-point method on the NLP itself (`sqp.method = "interior-point"`).
//!
//! The transcription `min f(x)` s.t. `lo <= c(x) <= up`, `x_lo <= x <= x_up` is rewritten with a
//! slack `s_r = c_r(x)` per inequality row (so every inequality is a bound on `x` or `s`) and
//! solved by the barrier method of Wächter and Biegler (IPOPT's algorithm, written from the
//! paper, reduced to what this problem needs):
//!
//! * **Newton step** on the perturbed KKT conditions with the *exact* Lagrangian Hessian
//!   ([`Transcription::lagrangian_block`] with the cross terms, no convexification). The slacks
//!   and inequality multipliers are eliminated, so the linear system is
//!   `[W + Sigma_x + J_I^T D J_I + dw I, J_E^T; J_E, -dc I]` with the pattern of the QP solver's
//!   reduced KKT system (every inequality row lies inside one knot): it is ordered (AMD) and
//!   analysed once ([`crate::qp::ldl::Ldl`]) and refactorized numerically once per iteration
//!   (plus the inertia corrections).
//! * **Inertia correction:** the factorization counts its negative pivots; unless there are
//!   exactly as many as equality rows, `dw` is raised (1e-4, then x8 / x100, later starting from
//!   a third of the last value) and the matrix refactorized. `dc = 1e-9` keeps the system
//!   quasi-definite-like for the static ordering (the linearized contact rows can be dependent).
//! * **Barrier:** monotone Fiacco-McCormick update `mu <- max(tol/10, min(0.2 mu, mu^1.5))` once
//!   the barrier problem's error is below `10 mu`; fraction to the boundary
//!   `tau = max(0.99, 1 - mu)` for the primal and the bound multipliers; the bound multipliers
//!   are kept within a factor `1e10` of `mu / slack`.
//! * **Filter line search** on (constraint violation `theta` (1-norm), barrier objective `phi`)
//!   with the switching condition and Armijo rule for `phi`-type steps and up to four
//!   second-order corrections of the first trial step (each one more back-solve with the same
//!   factor). No feasibility-restoration phase: a failed line search raises `dw` (a shorter,
//!   more gradient-like step) up to three times, then stops with [`SolveStatus::Stalled`].
//! * **Termination:** violation of the original rows (max norm, natural units) below
//!   `violation_tol` and the scaled dual infeasibility and complementarity (IPOPT's scaling
//!   with `s_max = 100`) below `barrier_tol`.
//!
//! The numbers above are the defaults of [`InteriorPointSettings`] (`[interior_point]`:
//! initial barrier, its decrease, `dc`, the cost scale, the dissection and the analysis cache).
//!
//! Fixed variables (`x_lo == x_up`) stay at their value (an identity row in the KKT system).

use std::time::Instant;

use faer::sparse::Pair;

use crate::error::{Error, Result};
use crate::qp::ldl::{Ldl, OrderedPattern};
use crate::settings::{InteriorPointSettings, SqpSettings};
use crate::sqp::{SqpResult, violation};
use crate::transcription::Transcription;
use crate::transcription::eval::Triplets;
use jump_data::{SolveStats, SolveStatus, SolveTiming};

const KAPPA_EPS: f64 = 10.0;
const TAU_MIN: f64 = 0.99;
const BOUND_PUSH: f64 = 1e-2;
/// Bounds closer than this (relative) make a variable fixed (at its lower bound).
const FIXED_BOUND_GAP: f64 = 1e-10;
const KAPPA_SIGMA: f64 = 1e10;
const GAMMA_THETA: f64 = 1e-5;
const GAMMA_PHI: f64 = 1e-8;
const GAMMA_ALPHA: f64 = 0.05;
const ETA_PHI: f64 = 1e-8;
const DELTA_SWITCH: f64 = 1.0;
const S_THETA: f64 = 1.1;
const S_PHI: f64 = 2.3;
const MAX_SOC: usize = 4;
const KAPPA_SOC: f64 = 0.99;
const S_MAX: f64 = 100.0;
const DELTA_W_INIT: f64 = 1e-4;
const DELTA_W_MIN: f64 = 1e-20;
const DELTA_W_MAX: f64 = 1e40;
const KAPPA_W_MINUS: f64 = 1.0 / 3.0;
const KAPPA_W_PLUS: f64 = 8.0;
const KAPPA_W_PLUS_FIRST: f64 = 100.0;
/// Refinement steps per KKT solve (at most).
const REFINE_STEPS: usize = 3;
/// A KKT solve is accurate enough when `|r|_inf / (min(|x|_inf, 1e6 |b|_inf) + |b|_inf)` is below
/// this (IPOPT's `residual_ratio_max`). The stricter `|r| <= 1e-12 (1 + |b|)` took one more
/// refinement step per iteration for the same iterates on the flat jumps.
const REFINE_RATIO: f64 = 1e-10;
/// KKT systems at least this large are ordered by a one-level nested dissection and factored on
/// two threads (unless [`InteriorPointSettings::nested_dissection`] is off).
const DISSECT_MIN_DIM: usize = 2000;
/// The dissected order is taken only if its factorization needs at most this many times the
/// multiply-adds of one AMD order of the whole pattern (both are analysed, on two threads).
/// Usually the two are within 2 % (3.34 M against 3.28 M on the flat jumps), and the split
/// halves the factorization's wall time; but with a torque-rate limit (the library's (0.7, 0.4))
/// the halves' own AMD orders need 8.4 M against 4.6 M, so the split would double the work for
/// no gain in wall time.
const DISSECT_MAX_FLOPS_RATIO: f64 = 1.25;
/// Shortened steps in a row before the watchdog takes a full step.
const WATCHDOG_TRIGGER: usize = 10;

/// The NLP `min f(x)` s.t. `c_lo <= c(x) <= c_up`, `x_lo <= x <= x_up` as the interior point
/// sees it (the transcription, or a textbook problem in the tests).
pub(crate) trait Nlp {
    /// Number of variables.
    fn n(&self) -> usize;
    /// `(x_lo, x_up, c_lo, c_up)`.
    fn bounds(&self) -> (&[f64], &[f64], &[f64], &[f64]);
    fn cost(&self, x: &[f64]) -> f64;
    fn cost_gradient(&self, x: &[f64]) -> Vec<f64>;
    /// Constraint values; with `jac`, the Jacobian triplets (the same pattern at every call).
    fn constraints(&self, x: &[f64], jac: Option<&mut Triplets>) -> Vec<f64>;
    /// Upper-triangular pattern of the Lagrangian Hessian.
    fn hessian_pattern(&self) -> (Vec<usize>, Vec<usize>);
    /// `obj_factor d2f + sum_r y_r d2c_r` in [`Self::hessian_pattern`] order (exact).
    fn hessian_values(&self, x: &[f64], y: &[f64], obj_factor: f64) -> Vec<f64>;
    /// Equality rows implied by others (the interior point leaves them out of its KKT system;
    /// their violation is still reported): a dependent row makes the KKT matrix singular, and
    /// the regularized step then sends its multiplier to `1 / delta_c` times the inconsistency.
    fn redundant_rows(&self) -> Vec<bool> {
        vec![false; self.bounds().2.len()]
    }
    /// What variable `i` is (diagnostics).
    fn describe(&self, i: usize) -> String {
        format!("x[{i}]")
    }
}

impl Nlp for Transcription {
    fn n(&self) -> usize {
        self.n
    }
    fn bounds(&self) -> (&[f64], &[f64], &[f64], &[f64]) {
        (&self.x_lo, &self.x_up, &self.c_lo, &self.c_up)
    }
    fn cost(&self, x: &[f64]) -> f64 {
        Transcription::cost(self, x)
    }
    fn cost_gradient(&self, x: &[f64]) -> Vec<f64> {
        Transcription::cost_gradient(self, x)
    }
    fn constraints(&self, x: &[f64], jac: Option<&mut Triplets>) -> Vec<f64> {
        Transcription::constraints(self, x, jac)
    }
    fn hessian_pattern(&self) -> (Vec<usize>, Vec<usize>) {
        Transcription::hessian_pattern(self)
    }
    fn hessian_values(&self, x: &[f64], y: &[f64], obj_factor: f64) -> Vec<f64> {
        use rayon::prelude::*;
        // The knots' blocks are independent (each its own dual-number evaluation): in parallel,
        // collected in knot order, so the values are the same on any number of threads.
        let blocks: Vec<nalgebra::DMatrix<f64>> = (0..self.knots.len())
            .into_par_iter()
            .map(|k| self.lagrangian_block(k, x, y, true) + self.cost_block(k) * (obj_factor - 1.0))
            .collect();
        self.values_from_blocks(&blocks)
    }
    /// The contact rows of a foot at the first knot of a phase when the foot was in contact at
    /// the last knot of the previous phase: the two knots are copies of one instant, linked by
    /// `q` and `qd` rows, so `J_c(q) qd = 0` holds twice.
    fn redundant_rows(&self) -> Vec<bool> {
        let mut red = vec![false; self.m()];
        for k in 1..self.knots.len() {
            let (k0, k1) = (&self.knots[k - 1], &self.knots[k]);
            if k0.mid || k1.mid || k0.phase == k1.phase {
                continue;
            }
            for leg in 0..2 {
                if let (Some(_), Some(r)) = (k0.rows.contact[leg], k1.rows.contact[leg]) {
                    red[r] = true;
                    red[r + 1] = true;
                }
            }
        }
        red
    }
    fn describe(&self, i: usize) -> String {
        match self
            .knots
            .iter()
            .position(|kn| kn.off <= i && i < kn.off + kn.len())
        {
            Some(k) => format!("knot {k} variable {}", i - self.knots[k].off),
            None => format!("x[{i}]"),
        }
    }
}

/// Where a constraint row goes: an equality (index among the equalities) or an inequality
/// (index of its slack).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RowKind {
    Eq(usize),
    Ineq(usize),
    /// Left out (see [`Nlp::redundant_rows`]).
    Skip,
}

/// The reduced KKT system `[H + J_I^T D J_I, J_E^T; J_E, -dc I]` of a fixed pattern.
#[derive(Clone)]
pub(crate) struct Kkt {
    n: usize,
    dim: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    vals: Vec<f64>,
    /// KKT position per Hessian value (`usize::MAX`: touches a fixed variable).
    h_pos: Vec<usize>,
    /// KKT position per Jacobian triplet of an equality row (`usize::MAX` otherwise).
    je_pos: Vec<usize>,
    /// `(slack k, triplet a, triplet b, factor, position)` of the `J_I^T D J_I` products.
    jij: Vec<(usize, usize, usize, f64, usize)>,
    diag_pos: Vec<usize>,
    fixed: Vec<bool>,
    perm_fwd: Vec<usize>,
    perm_inv: Vec<usize>,
    ldl: Ldl,
    work: Vec<f64>,
    /// Factorizations so far.
    pub(crate) factorizations: u64,
}

/// What [`Kkt::new`] analyses: the sizes (`n` primal variables, `n_eq` equality rows, `n_ineq`
/// inequality rows), the Hessian's upper-triangle pattern `(hr, hc)`, the Jacobian triplets with
/// their row kinds, the fixed variables, and whether a large system may be dissected.
#[derive(Clone, Copy)]
struct KktInputs<'a> {
    n: usize,
    n_eq: usize,
    n_ineq: usize,
    hr: &'a [usize],
    hc: &'a [usize],
    jac: &'a Triplets,
    kinds: &'a [RowKind],
    fixed: &'a [bool],
    nested_dissection: bool,
}

/// An owned copy of the pattern parts of [`KktInputs`]: two problems with equal keys have the
/// same analysis.
struct KktKey {
    n: usize,
    n_eq: usize,
    n_ineq: usize,
    hr: Vec<usize>,
    hc: Vec<usize>,
    jac_rows: Vec<usize>,
    jac_cols: Vec<usize>,
    kinds: Vec<RowKind>,
    fixed: Vec<bool>,
    nested_dissection: bool,
}

impl KktKey {
    fn of(i: &KktInputs<'_>) -> Self {
        Self {
            n: i.n,
            n_eq: i.n_eq,
            n_ineq: i.n_ineq,
            hr: i.hr.to_vec(),
            hc: i.hc.to_vec(),
            jac_rows: i.jac.rows.clone(),
            jac_cols: i.jac.cols.clone(),
            kinds: i.kinds.to_vec(),
            fixed: i.fixed.to_vec(),
            nested_dissection: i.nested_dissection,
        }
    }

    fn matches(&self, i: &KktInputs<'_>) -> bool {
        self.n == i.n
            && self.n_eq == i.n_eq
            && self.n_ineq == i.n_ineq
            && self.hr == i.hr
            && self.hc == i.hc
            && self.jac_rows == i.jac.rows
            && self.jac_cols == i.jac.cols
            && self.kinds == i.kinds
            && self.fixed == i.fixed
            && self.nested_dissection == i.nested_dissection
    }
}

/// The most recent KKT analyses (ordering, symbolic factor, assembly positions), as fresh
/// [`Kkt`]s that have not factored anything yet, looked up by the whole pattern. The jumps of a
/// library mostly share one pattern (11 of the 13 library jumps on the default settings, and two
/// more share a second), so each pattern is analysed once per process instead of once per
/// solve: about 45 ms of a 0.3-0.9 s solve. A clone of the stored analysis is what
/// [`Kkt::new`] would build for the same inputs (it is deterministic), so the iterates do not
/// depend on the cache ([`InteriorPointSettings::kkt_cache`] off bypasses it).
pub(crate) struct KktCache {
    entries: std::sync::Mutex<Vec<(KktKey, Kkt)>>,
}

/// Analyses a [`KktCache`] keeps (the least recently used one goes first).
const KKT_CACHE_CAPACITY: usize = 4;

/// The process's KKT cache, shared by every solve.
pub(crate) static KKT_CACHE: KktCache = KktCache::new();

impl KktCache {
    pub(crate) const fn new() -> Self {
        Self {
            entries: std::sync::Mutex::new(Vec::new()),
        }
    }

    /// The entries; a poisoned lock only means another solve panicked while holding it, and
    /// the entries are complete values either way.
    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<(KktKey, Kkt)>> {
        self.entries
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// A fresh [`Kkt`] for these inputs, cloned from the cache or analysed (and then stored);
    /// `true` when it came from the cache.
    fn get(&self, inputs: &KktInputs<'_>) -> Result<(Kkt, bool)> {
        {
            let mut entries = self.lock();
            if let Some(k) = entries.iter().position(|(key, _)| key.matches(inputs)) {
                let entry = entries.remove(k);
                let kkt = entry.1.clone();
                entries.push(entry);
                return Ok((kkt, true));
            }
        }
        // analysed outside the lock, so that solves of other patterns do not wait
        let kkt = Kkt::new(inputs)?;
        let mut entries = self.lock();
        if !entries.iter().any(|(key, _)| key.matches(inputs)) {
            if entries.len() == KKT_CACHE_CAPACITY {
                entries.remove(0);
            }
            entries.push((KktKey::of(inputs), kkt.clone()));
        }
        Ok((kkt, false))
    }
}

impl Kkt {
    /// Analyse the pattern once (see [`KktInputs`]).
    fn new(inputs: &KktInputs<'_>) -> Result<Self> {
        let KktInputs {
            n,
            n_eq,
            n_ineq,
            hr,
            hc,
            jac,
            kinds,
            fixed,
            nested_dissection,
        } = *inputs;
        let setup = |reason: String| Error::QpSetup { reason };
        let dim = n + n_eq;
        let mut idx: Vec<Pair<usize, usize>> = Vec::new();
        for (&i, &j) in hr.iter().zip(hc) {
            if !fixed[i] && !fixed[j] {
                idx.push(Pair {
                    row: i.min(j),
                    col: i.max(j),
                });
            }
        }
        let mut ineq_rows: Vec<Vec<usize>> = vec![Vec::new(); n_ineq];
        for (t, (&r, &c)) in jac.rows.iter().zip(&jac.cols).enumerate() {
            if fixed[c] {
                continue;
            }
            match kinds[r] {
                RowKind::Eq(e) => idx.push(Pair { row: c, col: n + e }),
                RowKind::Ineq(k) => ineq_rows[k].push(t),
                RowKind::Skip => {}
            }
        }
        for row in &ineq_rows {
            for (ia, &ta) in row.iter().enumerate() {
                for &tb in &row[ia..] {
                    let (ca, cb) = (jac.cols[ta], jac.cols[tb]);
                    idx.push(Pair {
                        row: ca.min(cb),
                        col: ca.max(cb),
                    });
                }
            }
        }
        for i in 0..dim {
            idx.push(Pair { row: i, col: i });
        }
        // one-level nested dissection by position along the trajectory (the variables and rows
        // are in knot order): the two halves factor on two threads (`Ldl::set_split`)
        let dissect = dim >= DISSECT_MIN_DIM && nested_dissection;
        let analyse = |p: &OrderedPattern| Ldl::new(p.symbolic.col_ptr(), p.symbolic.row_idx());
        let (pattern, split, mut ldl) = if dissect {
            let mut side: Vec<bool> = (0..dim).map(|i| i >= n / 2).collect();
            let mut first_col = vec![usize::MAX; n_eq];
            for (&r, &c) in jac.rows.iter().zip(&jac.cols) {
                if let (RowKind::Eq(e), false) = (kinds[r], fixed[c]) {
                    first_col[e] = first_col[e].min(c);
                }
            }
            for (e, &c) in first_col.iter().enumerate() {
                side[n + e] = c != usize::MAX && c >= n / 2;
            }
            // the dissected order and one AMD order of the whole, each with its symbolic factor
            let (dissected, whole) = rayon::join(
                || {
                    OrderedPattern::new_dissected(dim, &idx, &side, n).map(|(p, split)| {
                        let ldl = analyse(&p);
                        (p, split, ldl)
                    })
                },
                || {
                    OrderedPattern::new(dim, &idx).map(|p| {
                        let ldl = analyse(&p);
                        (p, ldl)
                    })
                },
            );
            let ((dp, split, dl), (wp, wl)) = (dissected?, whole?);
            let flops = |l: &Ldl| l.factor_flops() as f64;
            tracing::debug!(
                dissected_flops = dl.factor_flops(),
                whole_flops = wl.factor_flops(),
                "NLP interior-point KKT orders"
            );
            if split.is_some() && flops(&dl) <= DISSECT_MAX_FLOPS_RATIO * flops(&wl) {
                (dp, split, dl)
            } else {
                (wp, None, wl)
            }
        } else {
            let p = OrderedPattern::new(dim, &idx)?;
            let ldl = analyse(&p);
            (p, None, ldl)
        };
        let pos = |i: usize, j: usize| -> Result<usize> {
            pattern
                .slot(i, j)
                .ok_or_else(|| setup(format!("KKT entry ({i}, {j}) missing")))
        };
        let mut h_pos = Vec::with_capacity(hr.len());
        for (&i, &j) in hr.iter().zip(hc) {
            h_pos.push(if fixed[i] || fixed[j] {
                usize::MAX
            } else {
                pos(i, j)?
            });
        }
        let mut je_pos = vec![usize::MAX; jac.rows.len()];
        for (t, (&r, &c)) in jac.rows.iter().zip(&jac.cols).enumerate() {
            if let (RowKind::Eq(e), false) = (kinds[r], fixed[c]) {
                je_pos[t] = pos(c, n + e)?;
            }
        }
        let mut jij = Vec::new();
        for (k, row) in ineq_rows.iter().enumerate() {
            for (ia, &ta) in row.iter().enumerate() {
                for &tb in &row[ia..] {
                    let (ca, cb) = (jac.cols[ta], jac.cols[tb]);
                    // two triplets of one row in the same column: both orders land on the diagonal
                    let f = if ta != tb && ca == cb { 2.0 } else { 1.0 };
                    jij.push((k, ta, tb, f, pos(ca, cb)?));
                }
            }
        }
        let diag_pos = (0..dim).map(|i| pos(i, i)).collect::<Result<Vec<_>>>()?;
        let col_ptr = pattern.symbolic.col_ptr().to_vec();
        let row_idx = pattern.symbolic.row_idx().to_vec();
        let OrderedPattern {
            perm_fwd, perm_inv, ..
        } = pattern;
        let split = split.filter(|&(a, b)| ldl.set_split(a, b));
        tracing::debug!(
            dim,
            ?split,
            kkt_nnz = row_idx.len(),
            factor_nnz = ldl.factor_nnz(),
            factor_flops = ldl.factor_flops(),
            "NLP interior-point KKT analysed"
        );
        Ok(Self {
            n,
            dim,
            vals: vec![0.0; row_idx.len()],
            col_ptr,
            row_idx,
            h_pos,
            je_pos,
            jij,
            diag_pos,
            fixed: fixed.to_vec(),
            perm_fwd,
            perm_inv,
            ldl,
            work: vec![0.0; dim],
            factorizations: 0,
        })
    }

    /// Assemble with Hessian values `hv`, Jacobian values `jv`, primal diagonal `sigma_x` (n),
    /// slack weights `d` (per inequality row), `dw`, `dc`; factorize; returns the numbers of
    /// negative and zero pivots (`None`: non-finite).
    #[allow(clippy::too_many_arguments)]
    fn factor(
        &mut self,
        hv: &[f64],
        jv: &[f64],
        sigma_x: &[f64],
        d: &[f64],
        dw: f64,
        dc: f64,
    ) -> Option<(usize, usize)> {
        self.vals.iter_mut().for_each(|v| *v = 0.0);
        for (&p, &v) in self.h_pos.iter().zip(hv) {
            if p != usize::MAX {
                self.vals[p] += v;
            }
        }
        for (&p, &v) in self.je_pos.iter().zip(jv) {
            if p != usize::MAX {
                self.vals[p] += v;
            }
        }
        for &(k, a, b, f, p) in &self.jij {
            self.vals[p] += f * d[k] * jv[a] * jv[b];
        }
        for i in 0..self.dim {
            let p = self.diag_pos[i];
            if i < self.n {
                if self.fixed[i] {
                    self.vals[p] = 1.0;
                } else {
                    self.vals[p] += sigma_x[i] + dw;
                }
            } else {
                self.vals[p] -= dc;
            }
        }
        self.factorizations += 1;
        self.ldl
            .factor_inertia(&self.col_ptr, &self.row_idx, &self.vals, 1e-300)
    }

    /// `K v` (permuted order).
    fn mul(&self, v: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for j in 0..self.dim {
            let vj = v[j];
            let mut acc = 0.0;
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[k];
                let val = self.vals[k];
                out[i] += val * vj;
                if i != j {
                    acc += val * v[i];
                }
            }
            out[j] += acc;
        }
    }

    /// Solve with the last factor and iterative refinement (original order); false on
    /// non-finite values.
    fn solve(&mut self, rhs: &[f64], sol: &mut [f64]) -> bool {
        let dim = self.dim;
        let mut r = std::mem::take(&mut self.work);
        for k in 0..dim {
            r[k] = rhs[self.perm_fwd[k]];
        }
        let mut xs = r.clone();
        self.ldl.solve(&mut xs);
        let rn = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut res = vec![0.0; dim];
        let mut last = f64::INFINITY;
        for _ in 0..REFINE_STEPS {
            self.mul(&xs, &mut res);
            for k in 0..dim {
                res[k] = r[k] - res[k];
            }
            let e = res.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            tracing::trace!(e, rn, "KKT refinement residual");
            // the residual ratio of IPOPT's iterative refinement (its option `residual_ratio_max`):
            // the residual against the sizes of the solution and the right-hand side
            let xn = xs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let ratio = e / (xn.min(1e6 * rn) + rn).max(f64::MIN_POSITIVE);
            if ratio <= REFINE_RATIO || e > 0.5 * last {
                break;
            }
            last = e;
            self.ldl.solve(&mut res);
            for k in 0..dim {
                xs[k] += res[k];
            }
        }
        for i in 0..dim {
            sol[i] = xs[self.perm_inv[i]];
        }
        self.work = r;
        sol.iter().all(|v| v.is_finite())
    }
}

/// One bound `w_i >= val` (`upper = false`) or `w_i <= val` on the primal vector `w = (x, s)`.
#[derive(Clone, Copy, Debug)]
struct Bound {
    i: usize,
    val: f64,
    upper: bool,
}

impl Bound {
    fn dist(&self, w: &[f64]) -> f64 {
        if self.upper {
            self.val - w[self.i]
        } else {
            w[self.i] - self.val
        }
    }
    /// Change of the distance along `dw`.
    fn ddist(&self, dw: &[f64]) -> f64 {
        if self.upper { -dw[self.i] } else { dw[self.i] }
    }
}

/// Largest `alpha` in (0, 1] with `v + alpha dv >= (1 - tau) v` (all `v > 0`).
fn fraction_to_boundary(v: impl Iterator<Item = (f64, f64)>, tau: f64) -> f64 {
    v.fold(
        1.0f64,
        |a, (vi, di)| {
            if di < 0.0 { a.min(-tau * vi / di) } else { a }
        },
    )
}

/// The problem data of one interior-point run that do not change between iterations.
struct Problem<'a> {
    tr: &'a dyn Nlp,
    c_lo: &'a [f64],
    n: usize,
    kinds: Vec<RowKind>,
    eq_rows: Vec<usize>,
    ineq_rows: Vec<usize>,
    bounds: Vec<Bound>,
    fixed: Vec<bool>,
    /// Factor on the cost (the algorithm's constants assume curvatures of order 1; the torque
    /// cost's is ~1e-4).
    obj_scale: f64,
}

impl Problem<'_> {
    /// Primal residuals: `c_E - b` (per equality), `c_I - s` (per inequality).
    fn primal_residual(&self, c: &[f64], w: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let re = self.eq_rows.iter().map(|&r| c[r] - self.c_lo[r]).collect();
        let ri = self
            .ineq_rows
            .iter()
            .enumerate()
            .map(|(k, &r)| c[r] - w[self.n + k])
            .collect();
        (re, ri)
    }

    fn theta(&self, c: &[f64], w: &[f64]) -> f64 {
        let (re, ri) = self.primal_residual(c, w);
        re.iter().chain(&ri).map(|v| v.abs()).sum()
    }

    /// Barrier objective.
    fn phi(&self, w: &[f64], mu: f64) -> f64 {
        let f = self.obj_scale * self.tr.cost(&w[..self.n]);
        f - mu * self.bounds.iter().map(|b| b.dist(w).ln()).sum::<f64>()
    }
}

/// The direction of one Newton (or second-order-correction) solve.
struct Direction {
    dw: Vec<f64>,
    dy: Vec<f64>,
}

/// Solve the transcription from `x0` (see the module documentation).
pub(crate) fn run(
    tr: &Transcription,
    x0: Vec<f64>,
    progress: &mut dyn FnMut(usize, f64, f64),
) -> Result<SqpResult> {
    run_nlp(
        tr,
        &tr.settings.sqp,
        &tr.settings.interior_point,
        x0,
        progress,
    )
}

/// Solve any [`Nlp`] from `x0` with the limits and tolerances of `st` and the knobs of `ip`
/// (the cost multiplied by `ip.obj_scale` inside the algorithm).
pub(crate) fn run_nlp(
    tr: &dyn Nlp,
    st: &SqpSettings,
    ip: &InteriorPointSettings,
    x0: Vec<f64>,
    progress: &mut dyn FnMut(usize, f64, f64),
) -> Result<SqpResult> {
    let start = Instant::now();
    let obj_scale = ip.obj_scale;
    let (x_lo, x_up, c_lo, c_up) = tr.bounds();
    let (n, m) = (tr.n(), c_lo.len());
    if x0.len() != n || x_lo.len() != n || x_up.len() != n || c_up.len() != m {
        return Err(Error::QpSetup {
            reason: format!(
                "NLP sizes: x0 {}, bounds {}/{}, rows {}/{m}, n = {n}",
                x0.len(),
                x_lo.len(),
                x_up.len(),
                c_up.len()
            ),
        });
    }
    // fixed: equal bounds, or bounds so close that no point fits strictly between them in
    // floating point (e.g. a lift-off unloading cap that rounds just above the minimum normal
    // force), where a barrier term would be infinite from the start
    let fixed: Vec<bool> = (0..n)
        .map(|i| {
            x_lo[i] == x_up[i]
                || (x_lo[i].is_finite()
                    && x_up[i].is_finite()
                    && x_up[i] - x_lo[i]
                        <= FIXED_BOUND_GAP * x_lo[i].abs().max(x_up[i].abs()).max(1.0))
        })
        .collect();
    // rows left out: redundant ones, and rows of fixed variables only (constant): equalities,
    // and inequalities the fixed values satisfy. Such an inequality would give the barrier a
    // slack with no room (the value sits on its bound for good, e.g. the friction cone
    // `|f_x| <= mu f_z` of a foot whose force is fixed at zero), whose multiplier then grows
    // without bound.
    let mut skip = tr.redundant_rows();
    skip.resize(m, false);
    // the start with the fixed variables at their values (the iterates keep them there)
    let x0: Vec<f64> = (0..n)
        .map(|i| if fixed[i] { x_lo[i] } else { x0[i] })
        .collect();
    {
        let mut jac0 = Triplets::default();
        let c0 = tr.constraints(&x0, Some(&mut jac0));
        let mut free = vec![false; m];
        for (&r, &col) in jac0.rows.iter().zip(&jac0.cols) {
            free[r] |= !fixed[col];
        }
        for r in 0..m {
            let satisfied = c_lo[r] <= c0[r] && c0[r] <= c_up[r];
            skip[r] |= !free[r] && (c_lo[r] == c_up[r] || satisfied);
        }
    }
    let mut kinds = Vec::with_capacity(m);
    let (mut eq_rows, mut ineq_rows) = (Vec::new(), Vec::new());
    for r in 0..m {
        if skip[r] {
            kinds.push(RowKind::Skip);
        } else if c_lo[r] == c_up[r] {
            kinds.push(RowKind::Eq(eq_rows.len()));
            eq_rows.push(r);
        } else {
            kinds.push(RowKind::Ineq(ineq_rows.len()));
            ineq_rows.push(r);
        }
    }
    let (n_eq, n_in) = (eq_rows.len(), ineq_rows.len());
    let mut bounds = Vec::new();
    for i in 0..n {
        if fixed[i] {
            continue;
        }
        if x_lo[i].is_finite() {
            bounds.push(Bound {
                i,
                val: x_lo[i],
                upper: false,
            });
        }
        if x_up[i].is_finite() {
            bounds.push(Bound {
                i,
                val: x_up[i],
                upper: true,
            });
        }
    }
    for (k, &r) in ineq_rows.iter().enumerate() {
        if c_lo[r].is_finite() {
            bounds.push(Bound {
                i: n + k,
                val: c_lo[r],
                upper: false,
            });
        }
        if c_up[r].is_finite() {
            bounds.push(Bound {
                i: n + k,
                val: c_up[r],
                upper: true,
            });
        }
    }
    let pb = Problem {
        tr,
        c_lo,
        n,
        kinds,
        eq_rows,
        ineq_rows,
        bounds,
        fixed,
        obj_scale,
    };
    let delta_c = ip.delta_c;
    let nw = n + n_in;
    let mut timing = SolveTiming::default();

    // initial point: x inside its bounds (IPOPT's bound push), slacks = c_I(x) pushed inside
    let mut w = vec![0.0; nw];
    w[..n].copy_from_slice(&x0);
    let push = |v: f64, lo: f64, up: f64| -> f64 {
        let pl = BOUND_PUSH * lo.abs().max(1.0);
        let pu = BOUND_PUSH * up.abs().max(1.0);
        let (mut pl, mut pu) = (pl, pu);
        if lo.is_finite() && up.is_finite() {
            pl = pl.min(BOUND_PUSH * (up - lo));
            pu = pu.min(BOUND_PUSH * (up - lo));
        }
        let mut v = v;
        if lo.is_finite() {
            v = v.max(lo + pl);
        }
        if up.is_finite() {
            v = v.min(up - pu);
        }
        v
    };
    for i in 0..n {
        w[i] = if pb.fixed[i] {
            x_lo[i]
        } else {
            push(w[i], x_lo[i], x_up[i])
        };
    }
    let mut jac = Triplets::default();
    let t = Instant::now();
    let mut c = tr.constraints(&w[..n], Some(&mut jac));
    timing.jacobian_s += t.elapsed().as_secs_f64();
    for (k, &r) in pb.ineq_rows.iter().enumerate() {
        w[n + k] = push(c[r], c_lo[r], c_up[r]);
    }
    let (hr, hc) = tr.hessian_pattern();
    let inputs = KktInputs {
        n,
        n_eq,
        n_ineq: n_in,
        hr: &hr,
        hc: &hc,
        jac: &jac,
        kinds: &pb.kinds,
        fixed: &pb.fixed,
        nested_dissection: ip.nested_dissection,
    };
    let mut kkt = if ip.kkt_cache {
        KKT_CACHE.get(&inputs)?.0
    } else {
        Kkt::new(&inputs)?
    };
    let nb = pb.bounds.len();
    let mut z = vec![1.0; nb];
    // multipliers of all rows, in row order (the Hessian takes them so); inequality rows
    // multiply c_r(x) - s_r
    let mut y = vec![0.0; m];
    let mut mu = ip.mu_init;
    let mu_min = st.barrier_tol / 10.0;
    // the barrier decrease `mu <- max(mu_min, min(kappa mu, mu^theta))`
    let (kappa_mu, theta_mu) = (ip.kappa_mu, ip.theta_mu);
    let mut tau = TAU_MIN.max(1.0 - mu);
    let mut filter: Vec<(f64, f64)> = Vec::new();
    let theta_init = pb.theta(&c, &w);
    let theta_max = 1e4 * theta_init.max(1.0);
    let theta_min = 1e-4 * theta_init.max(1.0);
    let mut dw_last = 0.0f64;
    let mut dw_floor = 0.0f64;
    let mut short_steps = 0usize;
    let mut status = SolveStatus::MaxIterations;
    let mut iterations = 0;
    let mut best: Option<(f64, Vec<f64>)> = None;
    let mut sol = vec![0.0; n + n_eq];
    let mut rhs = vec![0.0; n + n_eq];
    for it in 0..st.max_iterations {
        iterations = it + 1;
        let x = &w[..n];
        let f = tr.cost(x);
        let (viol_inf, _) = violation(&c, c_lo, c_up);
        progress(it, f, viol_inf);
        if viol_inf <= st.violation_tol && best.as_ref().is_none_or(|(bf, _)| f < *bf) {
            best = Some((f, w[..n].to_vec()));
        }
        // gradient of the Lagrangian (without the bound terms), per primal component
        let gf: Vec<f64> = tr.cost_gradient(x).iter().map(|g| obj_scale * g).collect();
        let mut grad_l = vec![0.0; nw];
        grad_l[..n].copy_from_slice(&gf);
        for ((&r, &col), &v) in jac.rows.iter().zip(&jac.cols).zip(&jac.vals) {
            grad_l[col] += v * y[r];
        }
        for (k, &r) in pb.ineq_rows.iter().enumerate() {
            grad_l[n + k] = -y[r];
        }
        let dist: Vec<f64> = pb.bounds.iter().map(|b| b.dist(&w)).collect();
        // optimality errors (IPOPT's scaled E_mu)
        let mut dual = grad_l.clone();
        for (b, &zb) in pb.bounds.iter().zip(&z) {
            dual[b.i] += if b.upper { zb } else { -zb };
        }
        for i in 0..n {
            if pb.fixed[i] {
                dual[i] = 0.0;
            }
        }
        let (dual_inf_at, dual_inf) =
            dual.iter().enumerate().fold(
                (0, 0.0f64),
                |a, (i, v)| if v.abs() > a.1 { (i, v.abs()) } else { a },
            );
        let (re, ri) = pb.primal_residual(&c, &w);
        let primal_inf = re.iter().chain(&ri).fold(0.0f64, |a, v| a.max(v.abs()));
        let y1: f64 = y.iter().map(|v| v.abs()).sum();
        let z1: f64 = z.iter().sum();
        let s_d = (S_MAX.max((y1 + z1) / (m + nb).max(1) as f64)) / S_MAX;
        let s_c = (S_MAX.max(z1 / nb.max(1) as f64)) / S_MAX;
        let compl = |mu: f64| {
            z.iter()
                .zip(&dist)
                .fold(0.0f64, |a, (zb, d)| a.max((zb * d - mu).abs()))
        };
        let e0 = (dual_inf / s_d).max(compl(0.0) / s_c);
        tracing::debug!(
            it,
            f,
            viol_inf,
            primal_inf,
            dual_inf,
            dual_inf_at,
            compl = compl(0.0),
            mu,
            dw = dw_last,
            t = start.elapsed().as_secs_f64(),
            "interior-point iterate"
        );
        if viol_inf <= st.violation_tol && e0 <= st.barrier_tol {
            status = SolveStatus::Converged;
            break;
        }
        // barrier update (possibly several times at one iterate)
        loop {
            let e_mu = (dual_inf / s_d).max(primal_inf).max(compl(mu) / s_c);
            if mu <= mu_min || e_mu > KAPPA_EPS * mu {
                break;
            }
            mu = mu_min.max((kappa_mu * mu).min(mu.powf(theta_mu)));
            tau = TAU_MIN.max(1.0 - mu);
            filter.clear();
        }
        // Hessian of the Lagrangian (exact, with the cross terms)
        let t = Instant::now();
        let hv = tr.hessian_values(&w[..n], &y, obj_scale);
        timing.hessian_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        // barrier terms: sigma = z / dist per primal component; barrier gradient
        let mut sigma = vec![0.0; nw];
        let mut grad_phi_b = vec![0.0; nw];
        for ((b, &zb), &d) in pb.bounds.iter().zip(&z).zip(&dist) {
            sigma[b.i] += zb / d;
            grad_phi_b[b.i] += if b.upper { mu / d } else { -mu / d };
        }
        // r = grad_l + barrier gradient (the dual residual of the primal-dual system)
        let r_w: Vec<f64> = grad_l
            .iter()
            .zip(&grad_phi_b)
            .enumerate()
            .map(|(i, (g, b))| if i < n && pb.fixed[i] { 0.0 } else { g + b })
            .collect();
        // inertia correction
        let mut dw = dw_floor;
        let mut tries = 0;
        let factor = |kkt: &mut Kkt, dw: f64| -> Option<bool> {
            let d: Vec<f64> = sigma[n..].iter().map(|s| s + dw).collect();
            let dc = if delta_c < 0.0 {
                -delta_c * mu.powf(0.25)
            } else {
                delta_c
            };
            let (neg, zero) = kkt.factor(&hv, &jac.vals, &sigma[..n], &d, dw, dc)?;
            Some(neg == n_eq && zero == 0)
        };
        let mut ok = factor(&mut kkt, dw);
        while ok == Some(false) {
            tries += 1;
            dw = if dw == 0.0 {
                if dw_last == 0.0 {
                    DELTA_W_INIT
                } else {
                    DELTA_W_MIN.max(KAPPA_W_MINUS * dw_last)
                }
            } else if dw_last == 0.0 {
                KAPPA_W_PLUS_FIRST * dw
            } else {
                KAPPA_W_PLUS * dw
            };
            if dw > DELTA_W_MAX {
                ok = None;
                break;
            }
            ok = factor(&mut kkt, dw);
        }
        if ok.is_none() {
            tracing::debug!(it, "KKT factorization failed");
            status = SolveStatus::Stalled;
            timing.qp_s += t.elapsed().as_secs_f64();
            break;
        }
        if dw > 0.0 {
            dw_last = dw;
        }
        tracing::trace!(it, dw, tries, "inertia");
        // the direction for primal residuals (re, ri)
        let d_slack: Vec<f64> = sigma[n..].iter().map(|s| s + dw).collect();
        let direction = |kkt: &mut Kkt,
                         rhs: &mut [f64],
                         sol: &mut [f64],
                         re: &[f64],
                         ri: &[f64]|
         -> Option<Direction> {
            // top = -r_x - J_I^T (D ri + r_s)
            let mut u = vec![0.0; n_in];
            for k in 0..n_in {
                u[k] = d_slack[k] * ri[k] + r_w[n + k];
            }
            for i in 0..n {
                rhs[i] = -r_w[i];
            }
            for ((&r, &col), &v) in jac.rows.iter().zip(&jac.cols).zip(&jac.vals) {
                if let RowKind::Ineq(k) = pb.kinds[r]
                    && !pb.fixed[col]
                {
                    rhs[col] -= v * u[k];
                }
            }
            for e in 0..n_eq {
                rhs[n + e] = -re[e];
            }
            if !kkt.solve(rhs, sol) {
                return None;
            }
            let mut dwv = vec![0.0; nw];
            dwv[..n].copy_from_slice(&sol[..n]);
            for i in 0..n {
                if pb.fixed[i] {
                    dwv[i] = 0.0;
                }
            }
            // ds = J_I dx + ri
            dwv[n..].copy_from_slice(ri);
            for ((&r, &col), &v) in jac.rows.iter().zip(&jac.cols).zip(&jac.vals) {
                if let RowKind::Ineq(k) = pb.kinds[r] {
                    dwv[n + k] += v * dwv[col];
                }
            }
            let mut dy = vec![0.0; m];
            for (e, &r) in pb.eq_rows.iter().enumerate() {
                dy[r] = sol[n + e];
            }
            for (k, &r) in pb.ineq_rows.iter().enumerate() {
                // dy_I = D ds + r_s, with r_s the slack part of the dual residual
                dy[r] = d_slack[k] * dwv[n + k] + r_w[n + k];
            }
            Some(Direction { dw: dwv, dy })
        };
        let Some(dir) = direction(&mut kkt, &mut rhs, &mut sol, &re, &ri) else {
            status = SolveStatus::Stalled;
            timing.qp_s += t.elapsed().as_secs_f64();
            break;
        };
        timing.qp_s += t.elapsed().as_secs_f64();
        // bound-multiplier step
        let dz: Vec<f64> = pb
            .bounds
            .iter()
            .zip(&z)
            .zip(&dist)
            .map(|((b, &zb), &d)| mu / d - zb - zb / d * b.ddist(&dir.dw))
            .collect();
        let alpha_max = fraction_to_boundary(
            pb.bounds
                .iter()
                .zip(&dist)
                .map(|(b, &d)| (d, b.ddist(&dir.dw))),
            tau,
        );
        if tracing::enabled!(tracing::Level::TRACE) {
            let mut worst = (1.0f64, 0usize);
            for (k, (b, &d)) in pb.bounds.iter().zip(&dist).enumerate() {
                let dd = b.ddist(&dir.dw);
                if dd < 0.0 && -tau * d / dd < worst.0 {
                    worst = (-tau * d / dd, k);
                }
            }
            let b = pb.bounds[worst.1];
            let what = if b.i < n {
                tr.describe(b.i)
            } else {
                format!("slack of row {}", pb.ineq_rows[b.i - n])
            };
            tracing::trace!(it, alpha = worst.0, what, upper = b.upper, "blocking bound");
        }
        let alpha_z = fraction_to_boundary(z.iter().zip(&dz).map(|(&a, &b)| (a, b)), tau);
        // filter line search
        let t_ls = Instant::now();
        let theta0 = pb.theta(&c, &w);
        let phi0 = pb.phi(&w, mu);
        let gphi_d: f64 = (0..nw)
            .map(|i| {
                let g = if i < n { gf[i] } else { 0.0 };
                (g + grad_phi_b[i]) * dir.dw[i]
            })
            .sum();
        let alpha_min = GAMMA_ALPHA
            * if gphi_d < 0.0 {
                let a = GAMMA_THETA.min(GAMMA_PHI * theta0 / -gphi_d);
                if theta0 <= theta_min {
                    a.min(DELTA_SWITCH * theta0.powf(S_THETA) / (-gphi_d).powf(S_PHI))
                } else {
                    a
                }
            } else {
                GAMMA_THETA
            };
        let in_filter = |th: f64, ph: f64| filter.iter().any(|&(tf, pf)| th >= tf && ph >= pf);
        let acceptable = |alpha: f64, th: f64, ph: f64| -> (bool, bool) {
            if !th.is_finite() || !ph.is_finite() || th > theta_max || in_filter(th, ph) {
                return (false, false);
            }
            let switching = gphi_d < 0.0
                && theta0 <= theta_min
                && alpha * (-gphi_d).powf(S_PHI) > DELTA_SWITCH * theta0.powf(S_THETA);
            if switching {
                (ph <= phi0 + ETA_PHI * alpha * gphi_d, true)
            } else {
                (
                    th <= (1.0 - GAMMA_THETA) * theta0 || ph <= phi0 - GAMMA_PHI * theta0,
                    false,
                )
            }
        };
        let trial_point = |dwv: &[f64], alpha: f64| -> Vec<f64> {
            w.iter().zip(dwv).map(|(a, b)| a + alpha * b).collect()
        };
        let mut accepted: Option<(Vec<f64>, Vec<f64>, f64, bool)> = None;
        let mut alpha = alpha_max;
        let mut first = true;
        let mut watchdog = false;
        if short_steps >= WATCHDOG_TRIGGER {
            // watchdog (simplified): after this many shortened steps in a row, take the full
            // step once and start a new filter (the backtracking is stuck on a ridge of the
            // filter, as on the (0.7, 0.4) jump)
            let wt = trial_point(&dir.dw, alpha_max);
            let ct = tr.constraints(&wt[..n], None);
            if pb.theta(&ct, &wt).is_finite() && pb.phi(&wt, mu).is_finite() {
                tracing::debug!(it, "watchdog: full step");
                accepted = Some((wt, ct, alpha_max, true));
                watchdog = true;
            }
        }
        let mut n_trials = 0;
        while accepted.is_none() && alpha >= alpha_min {
            n_trials += 1;
            let wt = trial_point(&dir.dw, alpha);
            let ct = tr.constraints(&wt[..n], None);
            let (tht, pht) = (pb.theta(&ct, &wt), pb.phi(&wt, mu));
            let (ok, ftype) = acceptable(alpha, tht, pht);
            if ok {
                accepted = Some((wt, ct, alpha, ftype));
                break;
            }
            if first && tht >= theta0 {
                // second-order corrections with the same factor
                let (mut cse, mut csi) = pb.primal_residual(&ct, &wt);
                for (a, b) in cse.iter_mut().zip(&re) {
                    *a += alpha * b;
                }
                for (a, b) in csi.iter_mut().zip(&ri) {
                    *a += alpha * b;
                }
                let mut theta_old = theta0;
                let ts = Instant::now();
                for _ in 0..MAX_SOC {
                    let Some(soc) = direction(&mut kkt, &mut rhs, &mut sol, &cse, &csi) else {
                        break;
                    };
                    let a_soc = fraction_to_boundary(
                        pb.bounds
                            .iter()
                            .zip(&dist)
                            .map(|(b, &d)| (d, b.ddist(&soc.dw))),
                        tau,
                    );
                    let ws = trial_point(&soc.dw, a_soc);
                    let cs = tr.constraints(&ws[..n], None);
                    let (ths, phs) = (pb.theta(&cs, &ws), pb.phi(&ws, mu));
                    let (ok, ftype) = acceptable(alpha, ths, phs);
                    tracing::trace!(it, ths, phs, ok, "second-order correction");
                    if ok {
                        accepted = Some((ws, cs, alpha, ftype));
                        break;
                    }
                    if ths > KAPPA_SOC * theta_old {
                        break;
                    }
                    theta_old = ths;
                    let (e2, i2) = pb.primal_residual(&cs, &ws);
                    for (a, b) in cse.iter_mut().zip(&e2) {
                        *a = a_soc * *a + b;
                    }
                    for (a, b) in csi.iter_mut().zip(&i2) {
                        *a = a_soc * *a + b;
                    }
                }
                timing.qp_s += ts.elapsed().as_secs_f64();
                if accepted.is_some() {
                    break;
                }
            }
            first = false;
            alpha *= 0.5;
        }
        timing.line_search_s += t_ls.elapsed().as_secs_f64();
        let Some((wn, cn, alpha, ftype)) = accepted else {
            tracing::debug!(it, theta0, phi0, gphi_d, alpha_max, "line search failed");
            // no restoration phase: a stronger primal regularization next time, or stop
            dw_floor = if dw == 0.0 { DELTA_W_INIT } else { dw * 100.0 };
            if dw_floor > 1e6 {
                status = SolveStatus::Stalled;
                break;
            }
            filter.push(((1.0 - GAMMA_THETA) * theta0, phi0 - GAMMA_PHI * theta0));
            continue;
        };
        if !ftype {
            filter.push(((1.0 - GAMMA_THETA) * theta0, phi0 - GAMMA_PHI * theta0));
        }
        if watchdog {
            filter.clear();
        }
        if alpha < alpha_max {
            short_steps += 1;
        } else {
            short_steps = 0;
        }
        tracing::trace!(it, alpha, alpha_max, alpha_z, n_trials, ftype, "step");
        w = wn;
        for (yr, dyr) in y.iter_mut().zip(&dir.dy) {
            *yr += alpha * dyr;
        }
        for (zb, dzb) in z.iter_mut().zip(&dz) {
            *zb += alpha_z * dzb;
        }
        // keep the bound multipliers near mu / dist
        for (b, zb) in pb.bounds.iter().zip(z.iter_mut()) {
            let d = b.dist(&w);
            *zb = zb.clamp(mu / (KAPPA_SIGMA * d), KAPPA_SIGMA * mu / d);
        }
        let _ = cn;
        dw_floor = 0.0;
        let t = Instant::now();
        c = tr.constraints(&w[..n], Some(&mut jac));
        timing.jacobian_s += t.elapsed().as_secs_f64();
    }
    let mut x = w[..n].to_vec();
    let (mut viol_inf, _) = violation(&tr.constraints(&x, None), c_lo, c_up);
    if status != SolveStatus::Converged
        && let Some((bf, bx)) = best
        && (viol_inf > st.violation_tol || bf < tr.cost(&x))
    {
        x = bx;
        viol_inf = violation(&tr.constraints(&x, None), c_lo, c_up).0;
    }
    let stats = SolveStats {
        iterations,
        qp_iterations: kkt.factorizations,
        violation_inf: viol_inf,
        cost: tr.cost(&x),
        solve_time_s: start.elapsed().as_secs_f64(),
        timing,
    };
    Ok(SqpResult { x, status, stats })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default knobs with the cost unscaled (the textbook problems' curvatures are of
    /// order 1 already).
    fn unscaled() -> InteriorPointSettings {
        InteriorPointSettings {
            obj_scale: 1.0,
            ..InteriorPointSettings::default()
        }
    }

    /// Hock-Schittkowski problem 71 (the IPOPT tutorial problem): nonconvex, one inequality,
    /// one equality, bounds.
    struct Hs071 {
        x_lo: Vec<f64>,
        x_up: Vec<f64>,
        c_lo: Vec<f64>,
        c_up: Vec<f64>,
    }

    impl Hs071 {
        fn new() -> Self {
            Self {
                x_lo: vec![1.0; 4],
                x_up: vec![5.0; 4],
                c_lo: vec![25.0, 40.0],
                c_up: vec![f64::INFINITY, 40.0],
            }
        }
    }

    impl Nlp for Hs071 {
        fn n(&self) -> usize {
            4
        }
        fn bounds(&self) -> (&[f64], &[f64], &[f64], &[f64]) {
            (&self.x_lo, &self.x_up, &self.c_lo, &self.c_up)
        }
        fn cost(&self, x: &[f64]) -> f64 {
            x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]
        }
        fn cost_gradient(&self, x: &[f64]) -> Vec<f64> {
            vec![
                x[3] * (2.0 * x[0] + x[1] + x[2]),
                x[0] * x[3],
                x[0] * x[3] + 1.0,
                x[0] * (x[0] + x[1] + x[2]),
            ]
        }
        fn constraints(&self, x: &[f64], jac: Option<&mut Triplets>) -> Vec<f64> {
            if let Some(j) = jac {
                j.rows.clear();
                j.cols.clear();
                j.vals.clear();
                let g1 = [
                    x[1] * x[2] * x[3],
                    x[0] * x[2] * x[3],
                    x[0] * x[1] * x[3],
                    x[0] * x[1] * x[2],
                ];
                for (i, v) in g1.iter().enumerate() {
                    j.rows.push(0);
                    j.cols.push(i);
                    j.vals.push(*v);
                }
                for i in 0..4 {
                    j.rows.push(1);
                    j.cols.push(i);
                    j.vals.push(2.0 * x[i]);
                }
            }
            vec![x[0] * x[1] * x[2] * x[3], x.iter().map(|v| v * v).sum()]
        }
        fn hessian_pattern(&self) -> (Vec<usize>, Vec<usize>) {
            let (mut r, mut c) = (Vec::new(), Vec::new());
            for j in 0..4 {
                for i in 0..=j {
                    r.push(i);
                    c.push(j);
                }
            }
            (r, c)
        }
        fn hessian_values(&self, x: &[f64], y: &[f64], of: f64) -> Vec<f64> {
            let (r, c) = self.hessian_pattern();
            r.iter()
                .zip(&c)
                .map(|(&i, &j)| {
                    let f = match (i, j) {
                        (0, 0) => 2.0 * x[3],
                        (0, 1) | (0, 2) => x[3],
                        (0, 3) => 2.0 * x[0] + x[1] + x[2],
                        (1, 3) | (2, 3) => x[0],
                        _ => 0.0,
                    };
                    // g1 = x0 x1 x2 x3: the product of the two other variables off the diagonal
                    let g1 = if i == j {
                        0.0
                    } else {
                        (0..4).filter(|&k| k != i && k != j).map(|k| x[k]).product()
                    };
                    let g2 = if i == j { 2.0 } else { 0.0 };
                    of * f + y[0] * g1 + y[1] * g2
                })
                .collect()
        }
    }

    /// A small KKT pattern for the cache tests: `n` primal variables (dense Hessian), one
    /// equality over all of them, one inequality over the first two; `fixed` as given.
    fn small_pattern(n: usize, fixed: &[bool]) -> (Vec<usize>, Vec<usize>, Triplets, Vec<RowKind>) {
        let (mut hr, mut hc) = (Vec::new(), Vec::new());
        for j in 0..n {
            for i in 0..=j {
                hr.push(i);
                hc.push(j);
            }
        }
        let mut jac = Triplets::default();
        for c in 0..n {
            jac.rows.push(0);
            jac.cols.push(c);
            jac.vals.push(1.0 + c as f64);
        }
        for c in 0..2 {
            jac.rows.push(1);
            jac.cols.push(c);
            jac.vals.push(0.5 - c as f64);
        }
        assert_eq!(fixed.len(), n);
        (hr, hc, jac, vec![RowKind::Eq(0), RowKind::Ineq(0)])
    }

    #[test]
    fn the_kkt_cache_returns_the_analysis_it_would_build_and_keeps_the_latest_patterns() {
        let cache = KktCache::new();
        let fixed = vec![false; 4];
        let (hr, hc, jac, kinds) = small_pattern(4, &fixed);
        fn inputs<'a>(
            n: usize,
            hr: &'a [usize],
            hc: &'a [usize],
            jac: &'a Triplets,
            kinds: &'a [RowKind],
            fixed: &'a [bool],
        ) -> KktInputs<'a> {
            KktInputs {
                n,
                n_eq: 1,
                n_ineq: 1,
                hr,
                hc,
                jac,
                kinds,
                fixed,
                nested_dissection: true,
            }
        }
        let get = |cache: &KktCache, n: usize, fixed: &[bool]| {
            let (hr, hc, jac, kinds) = small_pattern(n, fixed);
            cache
                .get(&inputs(n, &hr, &hc, &jac, &kinds, fixed))
                .unwrap()
        };
        let (mut first, hit) = get(&cache, 4, &fixed);
        assert!(!hit, "an empty cache cannot hit");
        let (mut again, hit) = get(&cache, 4, &fixed);
        assert!(hit, "the same pattern must come from the cache");
        let mut fresh = Kkt::new(&inputs(4, &hr, &hc, &jac, &kinds, &fixed)).unwrap();
        // the same factorization and solve, bit for bit, from all three
        let hv: Vec<f64> = (0..hr.len())
            .map(|k| if hr[k] == hc[k] { 4.0 } else { 0.3 })
            .collect();
        let rhs = [1.0, -2.0, 0.5, 3.0, 0.25];
        let mut sols = Vec::new();
        for kkt in [&mut first, &mut again, &mut fresh] {
            assert_eq!(
                kkt.factor(&hv, &jac.vals, &[0.1; 4], &[2.0], 0.0, 1e-8),
                Some((1, 0))
            );
            let mut sol = [0.0; 5];
            assert!(kkt.solve(&rhs, &mut sol));
            sols.push(sol.map(f64::to_bits));
        }
        assert_eq!(sols[0], sols[2]);
        assert_eq!(sols[1], sols[2]);
        // another fixed set is another pattern
        let mut other = fixed.clone();
        other[3] = true;
        assert!(!get(&cache, 4, &other).1);
        assert!(get(&cache, 4, &other).1);
        // the capacity: after as many other patterns, the first one is gone
        for n in 5..5 + KKT_CACHE_CAPACITY {
            assert!(!get(&cache, n, &vec![false; n]).1);
        }
        assert!(!get(&cache, 4, &fixed).1);
        assert!(get(&cache, 4, &fixed).1);
    }

    /// The textbook solution f* = 17.0140173 at x* = (1, 4.7429996, 3.8211500, 1.3794083),
    /// from the standard start (1, 5, 5, 1), in a number of iterations like IPOPT's (8).
    #[test]
    fn hs071_reaches_the_known_optimum() {
        let p = Hs071::new();
        let st = SqpSettings {
            barrier_tol: 1e-8,
            ..SqpSettings::default()
        };
        let res = run_nlp(
            &p,
            &st,
            &unscaled(),
            vec![1.0, 5.0, 5.0, 1.0],
            &mut |_, _, _| {},
        )
        .unwrap();
        assert_eq!(res.status, SolveStatus::Converged);
        let want = [1.0, 4.742_999_63, 3.821_149_98, 1.379_408_29];
        for (a, b) in res.x.iter().zip(&want) {
            assert!((a - b).abs() < 1e-6, "{:?}", res.x);
        }
        assert!(
            (res.stats.cost - 17.014_017_3).abs() < 1e-6,
            "{}",
            res.stats.cost
        );
        assert!(res.stats.violation_inf < 1e-8);
        assert!(
            res.stats.iterations <= 20,
            "{} iterations",
            res.stats.iterations
        );
    }

    /// HS071 with x0 boxed into [1, 1 + 1e-14] (bounds that no point fits strictly between,
    /// as a lift-off unloading cap rounding just above a minimum force makes them): treated as
    /// fixed, the same optimum (x0* = 1). Without that rule the barrier term is infinite at
    /// the start and the first factorization fails ("Stalled" after one iteration).
    #[test]
    fn bounds_closer_than_floating_point_allows_are_a_fixed_variable() {
        let mut p = Hs071::new();
        p.x_up[0] = 1.0 + 1e-14;
        let st = SqpSettings {
            barrier_tol: 1e-8,
            ..SqpSettings::default()
        };
        let res = run_nlp(
            &p,
            &st,
            &unscaled(),
            vec![1.0, 5.0, 5.0, 1.0],
            &mut |_, _, _| {},
        )
        .unwrap();
        assert_eq!(res.status, SolveStatus::Converged);
        assert!(
            (res.stats.cost - 17.014_017_3).abs() < 1e-6,
            "{}",
            res.stats.cost
        );
    }

    /// `x0 + x1 = 3` with `0 <= x <= 1`: no feasible point; a status (not `Converged`), the
    /// violation reported, no panic, no hang.
    #[test]
    fn infeasible_nlp_gives_a_status() {
        struct Bad {
            lo: Vec<f64>,
            up: Vec<f64>,
            c: Vec<f64>,
        }
        impl Nlp for Bad {
            fn n(&self) -> usize {
                2
            }
            fn bounds(&self) -> (&[f64], &[f64], &[f64], &[f64]) {
                (&self.lo, &self.up, &self.c, &self.c)
            }
            fn cost(&self, x: &[f64]) -> f64 {
                x[0] * x[0] + x[1] * x[1]
            }
            fn cost_gradient(&self, x: &[f64]) -> Vec<f64> {
                vec![2.0 * x[0], 2.0 * x[1]]
            }
            fn constraints(&self, x: &[f64], jac: Option<&mut Triplets>) -> Vec<f64> {
                if let Some(j) = jac {
                    j.rows = vec![0, 0];
                    j.cols = vec![0, 1];
                    j.vals = vec![1.0, 1.0];
                }
                vec![x[0] + x[1]]
            }
            fn hessian_pattern(&self) -> (Vec<usize>, Vec<usize>) {
                (vec![0, 1], vec![0, 1])
            }
            fn hessian_values(&self, _x: &[f64], _y: &[f64], of: f64) -> Vec<f64> {
                vec![2.0 * of, 2.0 * of]
            }
        }
        let p = Bad {
            lo: vec![0.0; 2],
            up: vec![1.0; 2],
            c: vec![3.0],
        };
        let st = SqpSettings {
            max_iterations: 60,
            ..SqpSettings::default()
        };
        let res = run_nlp(&p, &st, &unscaled(), vec![0.5, 0.5], &mut |_, _, _| {}).unwrap();
        assert_ne!(res.status, SolveStatus::Converged);
        assert!(res.stats.violation_inf > 0.9, "{}", res.stats.violation_inf);
        assert!(res.x.iter().all(|v| (0.0..=1.0).contains(v)), "{:?}", res.x);
        // wrong sizes are an error
        assert!(run_nlp(&p, &st, &unscaled(), vec![0.5], &mut |_, _, _| {}).is_err());
    }
}
