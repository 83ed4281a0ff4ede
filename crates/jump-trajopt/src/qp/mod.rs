//! The one adapter between the SQP's sparse matrices (faer) and the QP solvers: the own
//! interior-point method ([`ipm`], default) and clarabel (reference and option).
//!
//! The QP of an SQP iteration, in the step `d`:
//! `min 1/2 d^T P d + g^T d` s.t. `lo <= c + J d <= up` and `x_lo <= x + d <= x_up`.
//! Equality rows (and fixed variables) go to clarabel's zero cone, every finite one-sided bound to
//! its nonnegative cone. The pattern of `J` and `P` never changes, so the stacked constraint
//! matrix and its faer argsort are built once, clarabel is set up once, and later iterations only
//! overwrite values (`update_P/A/q/b`), reusing clarabel's symbolic factorization; the own
//! solver analyses its reduced KKT pattern once as well ([`ipm::Ipm::new`]).
//!
//! Both backends get the same data (clarabel's `A x + s = b`, `s` in zero x nonnegative cones).
//! When the own solver fails (stalled, iteration limit, numerical error) on an elastic QP, which
//! the SQP has no fallback for, the same QP goes to clarabel.
//! The backend is `TrajoptSettings::qp` (`[qp] backend`, [`QpBackend::InteriorPoint`] by
//! default).

pub(crate) mod ipm;
pub(crate) mod ldl;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};

use crate::error::{Error, Result};
use ipm::{Ipm, IpmSettings, IpmStatus};

/// Which QP solver the SQP uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum QpBackend {
    /// This crate's primal-dual interior-point method on the reduced KKT system (module `qp::ipm`).
    #[default]
    InteriorPoint,
    /// Clarabel (general conic interior point, QDLDL on the full KKT system).
    Clarabel,
}

impl QpBackend {
    /// Every backend.
    pub const ALL: [QpBackend; 2] = [Self::InteriorPoint, Self::Clarabel];

    /// The name (`interior-point`, `clarabel`): the serde name, the [`std::fmt::Display`] and
    /// what [`str::parse`] takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::InteriorPoint => "interior-point",
            Self::Clarabel => "clarabel",
        }
    }
}

impl std::fmt::Display for QpBackend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for QpBackend {
    type Err = Error;

    /// Parses a name of [`QpBackend::name`].
    ///
    /// # Errors
    /// [`Error::UnknownName`] listing the valid names.
    fn from_str(s: &str) -> Result<Self> {
        crate::settings::parse_name("QP backend", s, &Self::ALL, |b| b.name())
    }
}

/// Where a row of clarabel's `A` comes from.
#[derive(Clone, Copy, Debug)]
enum RowSource {
    /// Nonnegativity of elastic slack column `col`.
    Slack { col: usize },
    /// Constraint row `r` with sign `s`, right-hand side `s * (bound - c_r)`.
    Constraint { r: usize, sign: f64, bound: f64 },
    /// Variable `i` with sign `s`, right-hand side `s * (bound - x_i)`.
    Variable { i: usize, sign: f64, bound: f64 },
}

/// Result of one QP solve.
#[derive(Clone, Debug)]
pub(crate) struct QpStep {
    /// The step `d`.
    pub(crate) d: Vec<f64>,
    /// Multipliers of the constraint rows (`P d + g + J^T y + bound terms = 0`).
    pub(crate) y: Vec<f64>,
    /// Interior-point iterations.
    pub(crate) iterations: u32,
    /// Sum of the elastic slacks: the l1 violation the linearized constraints keep.
    pub(crate) slack_l1: f64,
    /// Largest elastic slack.
    pub(crate) slack_inf: f64,
}

/// Outcome of a QP solve.
#[derive(Clone, Debug)]
pub(crate) enum QpOutcome {
    /// Solved (possibly to reduced accuracy).
    Solved(QpStep),
    /// Clarabel certified the linearization infeasible.
    Infeasible,
    /// The QP solver failed (numerical trouble, iteration limit): its status.
    Failed(String),
}

/// The QP structure of one transcription: built once, solved every SQP iteration.
pub(crate) struct QpSolver {
    n: usize,
    n_slack: usize,
    sources: Vec<RowSource>,
    /// For each Jacobian triplet: the A-rows it feeds (index into `a_vals`, sign).
    a_from_jac: Vec<(usize, f64)>,
    a_jac_start: Vec<usize>,
    a_const: Vec<(usize, f64)>,
    a_symbolic: SymbolicSparseColMat<usize>,
    a_argsort: Argsort<usize>,
    a_trip_len: usize,
    p_symbolic: SymbolicSparseColMat<usize>,
    p_argsort: Argsort<usize>,
    n_zero: usize,
    row_of_source: Vec<[Option<usize>; 2]>,
    backend: QpBackend,
    solver: Option<DefaultSolver<f64>>,
    ipm: Option<Ipm>,
}

impl QpSolver {
    /// Analyse the pattern once. Rows with `elastic[r]` get l1 slack columns (two for an
    /// equality, one for a one-sided inequality), priced at the penalty given to [`Self::solve`],
    /// so the QP is always feasible (the S-l1-QP of Fletcher).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        n: usize,
        elastic: &[bool],
        c_lo: &[f64],
        c_up: &[f64],
        x_lo: &[f64],
        x_up: &[f64],
        jac_rows: &[usize],
        jac_cols: &[usize],
        hess_rows: &[usize],
        hess_cols: &[usize],
        backend: QpBackend,
    ) -> Result<Self> {
        let m_rows = c_lo.len();
        let mut zero = Vec::new();
        let mut nonneg = Vec::new();
        for r in 0..m_rows {
            if c_lo[r] == c_up[r] {
                zero.push(RowSource::Constraint {
                    r,
                    sign: 1.0,
                    bound: c_lo[r],
                });
            } else {
                if c_up[r].is_finite() {
                    nonneg.push(RowSource::Constraint {
                        r,
                        sign: 1.0,
                        bound: c_up[r],
                    });
                }
                if c_lo[r].is_finite() {
                    nonneg.push(RowSource::Constraint {
                        r,
                        sign: -1.0,
                        bound: c_lo[r],
                    });
                }
            }
        }
        for i in 0..n {
            if x_lo[i] == x_up[i] {
                zero.push(RowSource::Variable {
                    i,
                    sign: 1.0,
                    bound: x_lo[i],
                });
            } else {
                if x_up[i].is_finite() {
                    nonneg.push(RowSource::Variable {
                        i,
                        sign: 1.0,
                        bound: x_up[i],
                    });
                }
                if x_lo[i].is_finite() {
                    nonneg.push(RowSource::Variable {
                        i,
                        sign: -1.0,
                        bound: x_lo[i],
                    });
                }
            }
        }
        let n_zero = zero.len();
        let mut sources: Vec<RowSource> = zero.into_iter().chain(nonneg).collect();
        // elastic slack columns: (A-row, column, sign) entries
        let mut slack_entries = Vec::new();
        let mut n_slack = 0;
        for (a, src) in sources.iter().enumerate() {
            if let RowSource::Constraint { r, .. } = *src
                && elastic[r]
            {
                if a < n_zero {
                    slack_entries.push((a, n + n_slack, -1.0));
                    slack_entries.push((a, n + n_slack + 1, 1.0));
                    n_slack += 2;
                } else {
                    slack_entries.push((a, n + n_slack, -1.0));
                    n_slack += 1;
                }
            }
        }
        for k in 0..n_slack {
            sources.push(RowSource::Slack { col: n + k });
        }
        let mut row_of_source = vec![[None, None]; m_rows];
        let mut arows_of_row: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m_rows];
        let mut indices = Vec::new();
        let mut a_const = Vec::new();
        for (a, src) in sources.iter().enumerate() {
            match *src {
                RowSource::Constraint { r, sign, .. } => {
                    arows_of_row[r].push((a, sign));
                    let slot = usize::from(sign < 0.0);
                    row_of_source[r][slot] = Some(a);
                }
                RowSource::Variable { i, sign, .. } => {
                    a_const.push((indices.len(), sign));
                    indices.push(Pair { row: a, col: i });
                }
                RowSource::Slack { col } => {
                    a_const.push((indices.len(), -1.0));
                    indices.push(Pair { row: a, col });
                }
            }
        }
        for &(a, col, sign) in &slack_entries {
            a_const.push((indices.len(), sign));
            indices.push(Pair { row: a, col });
        }
        let mut a_from_jac = Vec::new();
        let mut a_jac_start = Vec::with_capacity(jac_rows.len() + 1);
        for (&r, &c) in jac_rows.iter().zip(jac_cols) {
            a_jac_start.push(a_from_jac.len());
            for &(a, sign) in &arows_of_row[r] {
                a_from_jac.push((indices.len(), sign));
                indices.push(Pair { row: a, col: c });
            }
        }
        a_jac_start.push(a_from_jac.len());
        let (a_symbolic, a_argsort) =
            SymbolicSparseColMat::try_new_from_indices(sources.len(), n + n_slack, &indices)
                .map_err(|e| Error::SparseAssembly {
                    reason: format!("{e:?}"),
                })?;
        let p_idx: Vec<Pair<usize, usize>> = hess_rows
            .iter()
            .zip(hess_cols)
            .map(|(&row, &col)| Pair { row, col })
            .collect();
        let (p_symbolic, p_argsort) =
            SymbolicSparseColMat::try_new_from_indices(n + n_slack, n + n_slack, &p_idx).map_err(
                |e| Error::SparseAssembly {
                    reason: format!("{e:?}"),
                },
            )?;
        Ok(Self {
            n,
            n_slack,
            sources,
            a_from_jac,
            a_jac_start,
            a_const,
            a_symbolic,
            a_argsort,
            a_trip_len: indices.len(),
            p_symbolic,
            p_argsort,
            n_zero,
            row_of_source,
            backend,
            solver: None,
            ipm: None,
        })
    }

    fn to_clarabel(m: &SparseColMat<usize, f64>) -> CscMatrix<f64> {
        let s = m.symbolic();
        CscMatrix::new(
            s.nrows(),
            s.ncols(),
            s.col_ptr().to_vec(),
            s.row_idx().to_vec(),
            m.val().to_vec(),
        )
    }

    /// Solve the QP at `x` with constraint values `c`, Jacobian values (pattern order), Hessian
    /// values (pattern order) and cost gradient `g`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve(
        &mut self,
        x: &[f64],
        c: &[f64],
        jac_vals: &[f64],
        hess_vals: &[f64],
        g: &[f64],
        penalty: f64,
    ) -> Result<QpOutcome> {
        let mut g = g.to_vec();
        g.resize(self.n + self.n_slack, penalty);
        let mut a_trip = vec![0.0; self.a_trip_len];
        for &(t, s) in &self.a_const {
            a_trip[t] = s;
        }
        for (k, v) in jac_vals.iter().enumerate() {
            for &(t, s) in &self.a_from_jac[self.a_jac_start[k]..self.a_jac_start[k + 1]] {
                a_trip[t] = s * v;
            }
        }
        let a = SparseColMat::new_from_argsort(self.a_symbolic.clone(), &self.a_argsort, &a_trip)
            .map_err(|e| Error::SparseAssembly {
            reason: format!("{e:?}"),
        })?;
        let p = SparseColMat::new_from_argsort(self.p_symbolic.clone(), &self.p_argsort, hess_vals)
            .map_err(|e| Error::SparseAssembly {
                reason: format!("{e:?}"),
            })?;
        let b: Vec<f64> = self
            .sources
            .iter()
            .map(|s| match *s {
                RowSource::Constraint { r, sign, bound } => sign * (bound - c[r]),
                RowSource::Variable { i, sign, bound } => sign * (bound - x[i]),
                RowSource::Slack { .. } => 0.0,
            })
            .collect();
        if self.backend == QpBackend::InteriorPoint {
            let out = self.solve_ipm(&p, &g, &a, &b)?;
            // the elastic QP has no fallback in the SQP: let clarabel try before giving up
            if !(self.n_slack > 0 && matches!(out, QpOutcome::Failed(_))) {
                return Ok(out);
            }
            tracing::debug!(
                ?out,
                "interior point failed on the elastic QP: clarabel fallback"
            );
        }
        match self.solver.as_mut() {
            Some(solver) => {
                let upd = |e: clarabel::solver::DataUpdateError| Error::QpSetup {
                    reason: e.to_string(),
                };
                solver.update_P(&p.val().to_vec()).map_err(upd)?;
                solver.update_A(&a.val().to_vec()).map_err(upd)?;
                solver.update_q(&g).map_err(upd)?;
                solver.update_b(&b).map_err(upd)?;
            }
            None => {
                let cones = [
                    SupportedConeT::ZeroConeT(self.n_zero),
                    SupportedConeT::NonnegativeConeT(self.sources.len() - self.n_zero),
                ];
                let settings = DefaultSettings {
                    verbose: false,
                    presolve_enable: false,
                    input_sparse_dropzeros: false,
                    max_iter: 200,
                    ..DefaultSettings::default()
                };
                let solver = DefaultSolver::new(
                    &Self::to_clarabel(&p),
                    &g,
                    &Self::to_clarabel(&a),
                    &b,
                    &cones,
                    settings,
                )
                .map_err(|e| Error::QpSetup {
                    reason: e.to_string(),
                })?;
                self.solver = Some(solver);
            }
        }
        let Some(solver) = self.solver.as_mut() else {
            return Err(Error::QpSetup {
                reason: "solver missing".into(),
            });
        };
        solver.solve();
        let sol = &solver.solution;
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Ok(QpOutcome::Infeasible);
            }
            other => return Ok(QpOutcome::Failed(format!("clarabel: {other:?}"))),
        }
        Ok(QpOutcome::Solved(step_from(
            &self.row_of_source,
            self.n,
            &sol.x,
            &sol.z,
            sol.iterations,
        )))
    }

    fn solve_ipm(
        &mut self,
        p: &SparseColMat<usize, f64>,
        g: &[f64],
        a: &SparseColMat<usize, f64>,
        b: &[f64],
    ) -> Result<QpOutcome> {
        if self.ipm.is_none() {
            let (ps, as_) = (p.symbolic(), a.symbolic());
            self.ipm = Some(Ipm::new(
                self.n + self.n_slack,
                self.sources.len(),
                self.n_zero,
                ps.col_ptr(),
                ps.row_idx(),
                as_.col_ptr(),
                as_.row_idx(),
                IpmSettings::default(),
            )?);
        }
        let Some(ipm) = self.ipm.as_mut() else {
            return Err(Error::QpSetup {
                reason: "interior-point solver missing".into(),
            });
        };
        let sol = ipm.solve(p.val(), g, a.val(), b);
        if sol.status == IpmStatus::AlmostSolved && tracing::enabled!(tracing::Level::TRACE) {
            // residual rows of A x + s = b on the zero cone
            let mut r = b.to_vec();
            let (cp, ri, v) = (a.symbolic().col_ptr(), a.symbolic().row_idx(), a.val());
            for j in 0..sol.x.len() {
                for k in cp[j]..cp[j + 1] {
                    r[ri[k]] -= v[k] * sol.x[j];
                }
            }
            let mut worst: Vec<(f64, usize)> = r[..self.n_zero]
                .iter()
                .enumerate()
                .map(|(i, x)| (x.abs(), i))
                .collect();
            worst.sort_by(|a, b| b.0.total_cmp(&a.0));
            for &(res, i) in worst.iter().take(6) {
                tracing::trace!(res, row = ?self.sources[i], z = sol.z[i], "equality residual");
            }
        }
        Ok(match sol.status {
            IpmStatus::Solved | IpmStatus::AlmostSolved => QpOutcome::Solved(step_from(
                &self.row_of_source,
                self.n,
                &sol.x,
                &sol.z,
                sol.iterations,
            )),
            IpmStatus::PrimalInfeasible => QpOutcome::Infeasible,
            other => QpOutcome::Failed(format!("interior point: {other:?}")),
        })
    }
}

/// The SQP step from a QP solution in clarabel's form (`x` with slack columns, `z` per A-row):
/// row multipliers `y_r = z_upper - z_lower`, and the elastic slacks.
fn step_from(
    row_of_source: &[[Option<usize>; 2]],
    n: usize,
    x: &[f64],
    z: &[f64],
    iterations: u32,
) -> QpStep {
    let mut y = vec![0.0; row_of_source.len()];
    for (r, slots) in row_of_source.iter().enumerate() {
        let zu = slots[0].map_or(0.0, |a| z[a]);
        let zl = slots[1].map_or(0.0, |a| z[a]);
        y[r] = zu - zl;
    }
    let slack_l1 = x[n..].iter().map(|v| v.max(0.0)).sum();
    let slack_inf = x[n..].iter().fold(0.0f64, |m, v| m.max(*v));
    QpStep {
        d: x[..n].to_vec(),
        y,
        iterations,
        slack_l1,
        slack_inf,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min 1/2 (d0^2 + d1^2) - d0 - d1  s.t. d0 + d1 = 1 (row), d0 <= 0.3 (bound), at x = 0.
    /// Optimum d = (0.3, 0.7); the equality multiplier y satisfies d1 - 1 + y = 0 -> y = 0.3.
    const BACKENDS: [QpBackend; 2] = [QpBackend::InteriorPoint, QpBackend::Clarabel];

    /// The first SQP subproblem of a real jump (cold guess of (0.6, 0.2), the elastic form the
    /// SQP starts with): the own interior-point step and multipliers match clarabel's. (The
    /// plain form of this linearization is inconsistent: the own solver reports it stalled.)
    #[test]
    fn jump_qp_matches_clarabel() {
        use crate::model::PlanarModel;
        use crate::settings::{HessianApproximation, TrajoptSettings};
        use crate::transcription::Transcription;
        use jump_data::JumpGoal;
        let tr = Transcription::new(
            &PlanarModel::a1(),
            &TrajoptSettings::default(),
            JumpGoal { x_m: 0.6, z_m: 0.2 },
        )
        .unwrap();
        let mut x = tr.cold_guess();
        tr.clamp_to_bounds(&mut x);
        let mut jac = crate::transcription::eval::Triplets::default();
        let c = tr.constraints(&x, Some(&mut jac));
        let (hr, hc) = tr.hessian_pattern();
        let y0 = vec![0.0; tr.m()];
        let h = tr.hessian_values(&x, &y0, 1e-7, HessianApproximation::ProjectedStates);
        let g = tr.cost_gradient(&x);
        {
            let elastic = tr.nonlinear_rows();
            let mut steps = Vec::new();
            for backend in BACKENDS {
                let mut qp = QpSolver::new(
                    tr.n, &elastic, &tr.c_lo, &tr.c_up, &tr.x_lo, &tr.x_up, &jac.rows, &jac.cols,
                    &hr, &hc, backend,
                )
                .unwrap();
                match qp.solve(&x, &c, &jac.vals, &h, &g, 100.0).unwrap() {
                    QpOutcome::Solved(st) => steps.push(st),
                    other => panic!("{backend:?}: {other:?}"),
                }
            }
            let (own, cla) = (&steps[0], &steps[1]);
            let dmax = cla.d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let ddiff = own
                .d
                .iter()
                .zip(&cla.d)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                ddiff <= 1e-4 * dmax,
                "step differs by {ddiff:e} (max |d| {dmax:e})"
            );
            let ymax = cla.y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let ydiff = own
                .y
                .iter()
                .zip(&cla.y)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                ydiff <= 1e-3 * ymax,
                "multipliers differ by {ydiff:e} (max {ymax:e})"
            );
        }
    }

    #[test]
    fn small_qp_with_known_optimum() {
        for backend in BACKENDS {
            small_qp_with_known_optimum_on(backend);
        }
    }

    fn small_qp_with_known_optimum_on(backend: QpBackend) {
        let mut qp = QpSolver::new(
            2,
            &[false],
            &[1.0],
            &[1.0],
            &[f64::NEG_INFINITY, f64::NEG_INFINITY],
            &[0.3, f64::INFINITY],
            &[0, 0],
            &[0, 1],
            &[0, 1],
            &[0, 1],
            backend,
        )
        .unwrap();
        for _ in 0..2 {
            // twice: the second call goes through the data-update path
            let QpOutcome::Solved(s) = qp
                .solve(
                    &[0.0, 0.0],
                    &[0.0],
                    &[1.0, 1.0],
                    &[1.0, 1.0],
                    &[-1.0, -1.0],
                    1.0,
                )
                .unwrap()
            else {
                panic!("not solved")
            };
            assert!(
                (s.d[0] - 0.3).abs() < 1e-6 && (s.d[1] - 0.7).abs() < 1e-6,
                "{:?}",
                s.d
            );
            assert!((s.y[0] - 0.3).abs() < 1e-6, "{:?}", s.y);
        }
    }

    /// One variable, the row `d0 = 1` (elastic or not) against the bound `d0 <= 0.5`.
    fn conflicting_row_qp(elastic: bool, backend: QpBackend) -> QpSolver {
        QpSolver::new(
            1,
            &[elastic],
            &[1.0],
            &[1.0],
            &[f64::NEG_INFINITY],
            &[0.5],
            &[0],
            &[0],
            &[0],
            &[0],
            backend,
        )
        .unwrap()
    }

    #[test]
    fn infeasible_qp_is_reported() {
        for backend in BACKENDS {
            infeasible_qp_is_reported_on(backend);
        }
    }

    fn infeasible_qp_is_reported_on(backend: QpBackend) {
        // d0 = 1 as a row but d0 <= 0.5 as a bound
        let mut qp = conflicting_row_qp(false, backend);
        let out = qp
            .solve(&[0.0], &[0.0], &[1.0], &[1.0], &[0.0], 1.0)
            .unwrap();
        assert!(matches!(out, QpOutcome::Infeasible), "{backend:?}: {out:?}");
    }

    #[test]
    fn elastic_row_makes_the_qp_feasible_and_prices_the_violation() {
        for backend in BACKENDS {
            elastic_on(backend);
        }
    }

    fn elastic_on(backend: QpBackend) {
        // same conflict, the row elastic with penalty 10: d0 = 0.5, slack 0.5
        let mut qp = conflicting_row_qp(true, backend);
        let QpOutcome::Solved(s) = qp
            .solve(&[0.0], &[0.0], &[1.0], &[1.0], &[0.0], 10.0)
            .unwrap()
        else {
            panic!("not solved")
        };
        assert!((s.d[0] - 0.5).abs() < 1e-6, "{:?}", s.d);
        assert!((s.slack_l1 - 0.5).abs() < 1e-6);
        assert!((s.y[0].abs() - 10.0).abs() < 1e-4, "{:?}", s.y);
    }
}
