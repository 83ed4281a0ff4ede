//! Settings of the transcription and the NLP solvers (SQP and its QP, interior point).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Durations of the three contact phases, s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhaseDurations {
    /// Both feet on the ground.
    pub double_contact_s: f64,
    /// Only the rear foot on the ground.
    pub rear_contact_s: f64,
    /// No foot on the ground (ends at touchdown).
    pub flight_s: f64,
}

impl Default for PhaseDurations {
    /// The paper's hardware timing 0.5 / 0.3 / 0.4 s.
    fn default() -> Self {
        Self {
            double_contact_s: 0.5,
            rear_contact_s: 0.3,
            flight_s: 0.4,
        }
    }
}

/// Minimum normal forces per planar foot (= two A1 feet), N.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MinNormalForces {
    /// Front foot in double contact.
    pub double_front_n: f64,
    /// Rear foot in double contact.
    pub double_rear_n: f64,
    /// Rear foot in rear-only contact.
    pub rear_only_n: f64,
}

impl Default for MinNormalForces {
    /// The DRCL values: 50 / 30 N in double contact, 50 N rear-only.
    fn default() -> Self {
        Self {
            double_front_n: 50.0,
            double_rear_n: 30.0,
            rear_only_n: 50.0,
        }
    }
}

/// Cost weights. Cost = `torque_sq * sum_k dt |tau_k|^2 + terminal_rate_sq * |qd_N[2..7]|^2`
/// (planar torques in N m; the terminal term penalises the pitch rate and joint speeds at
/// touchdown, rad/s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CostWeights {
    /// Weight of the integrated squared planar torques, 1/(N^2 m^2 s).
    pub torque_sq: f64,
    /// Weight of the squared pitch rate and joint speeds at touchdown, s^2/rad^2.
    pub terminal_rate_sq: f64,
    /// Weight of the integrated squared joint accelerations (damps the trapezoidal rule's
    /// alternating "ringing" mode), s^3/rad^2; 0 = off.
    pub joint_accel_sq: f64,
}

impl Default for CostWeights {
    fn default() -> Self {
        Self {
            torque_sq: 0.01,
            terminal_rate_sq: 0.1,
            joint_accel_sq: 0.0,
        }
    }
}

/// Which (positive semi-definite) Hessian the SQP subproblems use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum HessianApproximation {
    /// The exact Lagrangian Hessian per knot, projected on the PSD cone. The bilinear
    /// `M(q) qdd` and `J_c(q)^T f` terms make every block indefinite, and clipping their negative
    /// eigenvalues adds curvature on the accelerations and forces that is orders of magnitude
    /// larger than the torque cost's: the SQP then converges only linearly.
    ProjectedLagrangian,
    /// The Lagrangian's (q, qd) block per knot projected on the PSD cone, the bilinear cross
    /// terms with qdd and the contact forces left out, plus the exact cost Hessian.
    ProjectedStates,
    /// Damped (Powell) BFGS per knot block on the knot's Lagrangian, started from the
    /// [`Self::ProjectedStates`] blocks at the first multipliers: learns the cross terms the
    /// projection drops, from gradient differences, while staying positive definite.
    PartitionedBfgs,
    /// Only the cost Hessian (a constrained Gauss-Newton method; erratic here: the merit
    /// oscillates, see `docs/decisions/trajopt-solver.md`).
    CostOnly,
}

/// Which NLP algorithm [`crate::solve`] runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum NlpMethod {
    /// Sequential quadratic programming (convexified Hessian, QP per iteration; `src/sqp.rs`).
    #[default]
    Sqp,
    /// Primal-dual interior point on the NLP itself (exact Lagrangian Hessian, inertia
    /// correction, filter line search, one `L D L^T` per iteration; `src/interior.rs`).
    InteriorPoint,
}

impl NlpMethod {
    /// Every method.
    pub const ALL: [NlpMethod; 2] = [Self::Sqp, Self::InteriorPoint];

    /// The name (`sqp`, `interior-point`): the serde name, the [`fmt::Display`] and what
    /// [`str::parse`] takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::Sqp => "sqp",
            Self::InteriorPoint => "interior-point",
        }
    }
}

impl fmt::Display for NlpMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for NlpMethod {
    type Err = Error;

    /// Parses a name of [`NlpMethod::name`].
    ///
    /// # Errors
    /// [`Error::UnknownName`] listing the valid names.
    fn from_str(s: &str) -> Result<Self> {
        parse_name("NLP method", s, &Self::ALL, |m| m.name())
    }
}

/// The variant of `all` whose name is `s`, or [`Error::UnknownName`] listing the names.
pub(crate) fn parse_name<T: Copy>(
    kind: &'static str,
    s: &str,
    all: &[T],
    name: impl Fn(T) -> &'static str,
) -> Result<T> {
    all.iter()
        .copied()
        .find(|&v| name(v) == s)
        .ok_or_else(|| Error::UnknownName {
            kind,
            name: s.to_owned(),
            known: all.iter().map(|&v| name(v)).collect::<Vec<_>>().join(", "),
        })
}

/// The QP solver of the SQP's iterations (`[qp]`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct QpSettings {
    /// `interior-point` (this crate's, the default) or `clarabel` (reference and option).
    pub backend: crate::QpBackend,
}

/// Knobs of the NLP interior point (`sqp.method = "interior-point"`; `[interior_point]`). The
/// defaults are the tuned values (`docs/decisions/trajopt-solver.md`, "NLP interior point");
/// the others are for A/B runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InteriorPointSettings {
    /// Initial barrier parameter `mu` (IPOPT: 0.1; here 10, i.e. 1e-2 of the cost scale: with
    /// 0.1 the iterates jammed at the pitch and calf bounds for 100+ iterations on the
    /// (0.7, 0.4) jump).
    pub mu_init: f64,
    /// Factor of the barrier decrease `mu <- max(barrier_tol / 10, min(kappa_mu mu,
    /// mu^theta_mu))`, in (0, 1).
    pub kappa_mu: f64,
    /// Exponent of the barrier decrease, in (1, 2).
    pub theta_mu: f64,
    /// Regularization `-delta_c I` of the equality block of the KKT matrix (keeps it
    /// quasi-definite-like for the static ordering: the linearized contact rows can be
    /// dependent); a negative value means `|delta_c| mu^(1/4)`.
    pub delta_c: f64,
    /// The cost is multiplied by this inside the algorithm (> 0).
    pub obj_scale: f64,
    /// Order KKT systems of at least 2000 rows by a one-level nested dissection along the
    /// trajectory and factor the two halves on two threads (off: one AMD order).
    pub nested_dissection: bool,
    /// Reuse the KKT analysis (ordering, symbolic factor) of an earlier solve of the same
    /// pattern in this process; the iterates do not depend on it.
    pub kkt_cache: bool,
}

impl Default for InteriorPointSettings {
    fn default() -> Self {
        Self {
            mu_init: 10.0,
            kappa_mu: 0.2,
            theta_mu: 1.5,
            delta_c: 1e-9,
            obj_scale: 1e3,
            nested_dissection: true,
            kkt_cache: true,
        }
    }
}

/// Settings of the NLP solver (the SQP, or the NLP interior point with `method`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SqpSettings {
    /// Iteration limit.
    pub max_iterations: usize,
    /// Hessian of the QP subproblems.
    pub hessian: HessianApproximation,
    /// Converged when the max-norm of the constraint violation (natural units) is below this...
    pub violation_tol: f64,
    /// ... and either the max-norm of the step, relative to `1 + |x|`, is below this...
    pub step_tol: f64,
    /// ... or the cost decrease the QP model predicts for the step, `-(g^T d + d^T P d / 2)`,
    /// relative to `1 + |f|`, is below this (the stationarity test: the QP finds no direction
    /// that still lowers the cost by more than this fraction).
    pub optimality_tol: f64,
    /// Initial diagonal added to the (convexified) Lagrangian Hessian; adapted every iteration
    /// (x10 after a shortened step, /4 after a full one).
    pub hessian_regularization: f64,
    /// Smallest adaptive regularization (default = the initial one, i.e. adaptation off: with
    /// smaller values the SQP took long steps the line search then cut, see
    /// `docs/decisions/trajopt-solver.md`).
    pub min_regularization: f64,
    /// Full (and second-order-corrected) steps are accepted against the largest merit of this
    /// many recent iterates (non-monotone watchdog; 1 = monotone), until the predicted relative
    /// decrease falls below `10 * optimality_tol`; from then on the line search is monotone, so
    /// the violation converges.
    pub nonmonotone_memory: usize,
    /// Armijo sufficient-decrease constant of the merit line search.
    pub armijo: f64,
    /// Smallest line-search step before the iteration is declared stalled.
    pub min_step: f64,
    /// Solve the QP without elastic slacks (smaller, faster) while the previous QP needed none;
    /// the elastic QP is the fallback when the plain one is infeasible.
    pub plain_qp: bool,
    /// Initial l1 penalty of the merit function and the elastic QP.
    pub initial_penalty: f64,
    /// Largest penalty; a linearization still infeasible there for 5 iterations means
    /// [`crate::SolveStatus::Infeasible`].
    pub max_penalty: f64,
    /// The NLP algorithm: `sqp` or `interior-point`. The interior point uses
    /// `max_iterations`, `violation_tol` and `barrier_tol` (and its own knobs,
    /// [`TrajoptSettings::interior_point`]); the other fields are the SQP's (its QP solver is
    /// [`TrajoptSettings::qp`]).
    pub method: NlpMethod,
    /// Interior point: converged when the violation is below `violation_tol` and the scaled dual
    /// infeasibility and complementarity (IPOPT's `E_0` without the primal part) are below this.
    pub barrier_tol: f64,
}

impl Default for SqpSettings {
    fn default() -> Self {
        Self {
            max_iterations: 150,
            hessian: HessianApproximation::ProjectedStates,
            violation_tol: 1e-6,
            step_tol: 1e-6,
            optimality_tol: 1e-4,
            hessian_regularization: 1e-7,
            min_regularization: 1e-7,
            nonmonotone_memory: 4,
            armijo: 1e-4,
            min_step: 1e-6,
            plain_qp: true,
            initial_penalty: 100.0,
            max_penalty: 1e6,
            method: NlpMethod::Sqp,
            barrier_tol: 1e-6,
        }
    }
}

/// How the dynamics are integrated between grid knots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Collocation {
    /// Trapezoidal rule between grid knots (second order; the local defect in flight reaches
    /// 1e-2 rad per 10 ms interval, so an open-loop replay drifts by centimetres).
    Trapezoidal,
    /// Hermite-Simpson (separated form, fourth order): each interval gets a midpoint knot with
    /// its own state, acceleration, torque and forces, and the dynamics hold at all three points.
    HermiteSimpson,
}

/// All settings of a jump optimization.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrajoptSettings {
    /// Grid step, s (the paper: 10 ms).
    pub dt_s: f64,
    /// Integration rule between grid knots.
    pub collocation: Collocation,
    /// Phase durations; each must be a whole number of grid steps.
    pub phases: PhaseDurations,
    /// Coulomb friction coefficient of the feet.
    pub friction_coefficient: f64,
    /// Minimum normal forces.
    pub min_normal_force: MinNormalForces,
    /// Thigh-joint (hip) height above the ground (or platform) at all times, m.
    pub hip_clearance_m: f64,
    /// Calf-joint (knee) height above the ground (or platform) at all times, m.
    pub knee_clearance_m: f64,
    /// Swing-foot clearance above the ground/platform (beyond the foot radius), m: the height a
    /// swing foot must reach, rising at `swing_foot_rise_m_s` from its lift-off and coming
    /// down at the same rate to the touchdown (see `swing_foot_rise_m_s`).
    pub foot_clearance_m: f64,
    /// How fast the required swing-foot clearance ramps up after lift-off (and down before
    /// touchdown), m/s. Without it a foot may leave the plan's contact set yet drag along
    /// the ground at zero height; a simulated (or real) foot there still pushes, which
    /// pitched every platform jump nose-up in MuJoCo (see `docs/decisions/tracking-fidelity.md`).
    pub swing_foot_rise_m_s: f64,
    /// How far below the ground a swing foot may be (absorbs the O(dt^2) drift of the stance
    /// foot under the velocity-level contact constraint), m.
    pub swing_foot_tolerance_m: f64,
    /// Pin each stance foot to its initial position at its lift-off knot (off: over-constrains).
    pub pin_liftoff: bool,
    /// Unloading before lift-off, N/s: in contact, each planar foot's normal force stays below
    /// `rate * (time to its lift-off)`, so it falls to zero at lift-off instead of ending in a
    /// kick (`None`: no bound, the minimum normal force holds to the last knot but one). The
    /// optimum otherwise ends the rear-leg push with a 10 ms force spike; a tracked robot's foot
    /// then leaves a few ms early or late, and the spike's angular impulse goes with it (0.3-0.45
    /// rad/s of pitch rate on the 0.7 m / 0.4 m jump, enough to flip it on landing).
    pub liftoff_unload_n_per_s: Option<f64>,
    /// Bound on how fast each A1 motor's torque may change, N m/s (`None`: no bound). Linear rows
    /// `|tau_{k+1} - tau_k| <= 2 * rate * (t_{k+1} - t_k)` between neighbouring knots (the planar
    /// joint torque is two motors' worth), through the Hermite-Simpson midpoints and across the
    /// phase switches (where the torque is continuous). Without it the optimum may end a push
    /// with the torque swinging across its whole range in the last interval while the foot is
    /// still down, which a tracked robot cannot follow (see `docs/decisions/trajopt-solver.md`).
    pub torque_rate_limit_nm_per_s: Option<f64>,
    /// The landing platform starts this far behind the rear foot's landing point, m.
    pub platform_margin_m: f64,
    /// Width of the smoothed platform edge (tanh profile), m.
    pub platform_edge_width_m: f64,
    /// Bound on |pitch|, degrees; `None` leaves pitch free.
    pub pitch_bound_deg: Option<f64>,
    /// Enforce the joint speed limit |qd| <= joint_speed_limit_rad_s.
    pub speed_limit: bool,
    /// Enforce the motor voltage constraint |alpha tau + beta qd| <= V_bat on every motor.
    pub voltage_limit: bool,
    /// Enforce the total battery power <= P_bat (nonlinear; beyond the paper). The total is the
    /// eight thigh and calf motors plus the winding loss of the hip abduction motors of the feet
    /// in contact, which hold the ground force's moment about their axes (the torque the
    /// trajectory file feeds forward; 30-65 W at push-off on the 0.7 m / 0.4 m jump): the
    /// controller's power limit counts all twelve motors.
    pub power_limit: bool,
    /// Thigh and calf angles of both legs in the initial crouch, rad (DRCL jump start pose).
    pub initial_joints_rad: [f64; 2],
    /// Thigh and calf angles of both legs at touchdown, rad (the A1 home pose).
    pub landing_joints_rad: [f64; 2],
    /// Motor and battery constants of the voltage and power constraints (`motor-limits`).
    pub motor: motor_limits::MotorParams,
    /// Cost weights.
    pub weights: CostWeights,
    /// Solver settings.
    pub sqp: SqpSettings,
    /// The SQP's QP solver.
    pub qp: QpSettings,
    /// Knobs of the NLP interior point.
    pub interior_point: InteriorPointSettings,
}

impl Default for TrajoptSettings {
    fn default() -> Self {
        Self {
            dt_s: 0.01,
            collocation: Collocation::HermiteSimpson,
            phases: PhaseDurations::default(),
            friction_coefficient: 0.8,
            min_normal_force: MinNormalForces::default(),
            hip_clearance_m: 0.07,
            knee_clearance_m: 0.05,
            foot_clearance_m: 0.03,
            swing_foot_rise_m_s: 0.5,
            swing_foot_tolerance_m: 0.001,
            pin_liftoff: false,
            liftoff_unload_n_per_s: None,
            torque_rate_limit_nm_per_s: None,
            platform_margin_m: 0.1,
            platform_edge_width_m: 0.01,
            pitch_bound_deg: Some(45.0),
            speed_limit: true,
            voltage_limit: true,
            power_limit: true,
            initial_joints_rad: [1.2566, -2.355],
            landing_joints_rad: [0.9, -1.8],
            motor: motor_limits::MotorParams::a1(),
            weights: CostWeights::default(),
            sqp: SqpSettings::default(),
            qp: QpSettings::default(),
            interior_point: InteriorPointSettings::default(),
        }
    }
}

impl TrajoptSettings {
    /// The defaults with `robot`'s motor and battery constants (the A1's equal [`Default`]).
    pub fn for_robot(robot: &a1_model::RobotFolder) -> Self {
        Self {
            motor: robot.description().motor,
            ..Self::default()
        }
    }
}

/// Number of grid steps of a duration, if it is a positive whole multiple of `dt_s`.
pub(crate) fn steps_on_grid(phase: &'static str, duration_s: f64, dt_s: f64) -> Result<usize> {
    let err = Error::PhaseNotOnGrid {
        phase,
        duration_s,
        dt_s,
    };
    if !duration_s.is_finite() || duration_s <= 0.0 {
        return Err(err);
    }
    let n = (duration_s / dt_s).round();
    if n < 1.0 || (n * dt_s - duration_s).abs() > 1e-9 * duration_s.max(1.0) || n > 10_000.0 {
        return Err(err);
    }
    Ok(n as usize)
}

fn check(name: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<()> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(Error::InvalidSetting {
            name,
            value,
            reason,
        })
    }
}

impl TrajoptSettings {
    /// Check every setting; returns the number of grid steps per phase.
    ///
    /// # Errors
    /// [`Error::PhaseNotOnGrid`] or [`Error::InvalidSetting`].
    pub fn validate(&self) -> Result<[usize; 3]> {
        check(
            "dt_s",
            self.dt_s,
            self.dt_s > 1e-4 && self.dt_s <= 0.1,
            "must lie in (1e-4, 0.1] s",
        )?;
        let n = [
            steps_on_grid("double-contact", self.phases.double_contact_s, self.dt_s)?,
            steps_on_grid("rear-contact", self.phases.rear_contact_s, self.dt_s)?,
            steps_on_grid("flight", self.phases.flight_s, self.dt_s)?,
        ];
        let mu = self.friction_coefficient;
        check(
            "friction_coefficient",
            mu,
            mu > 0.0 && mu <= 5.0,
            "must lie in (0, 5]",
        )?;
        let m = &self.min_normal_force;
        for (name, v) in [
            ("min_normal_force.double_front_n", m.double_front_n),
            ("min_normal_force.double_rear_n", m.double_rear_n),
            ("min_normal_force.rear_only_n", m.rear_only_n),
        ] {
            check(name, v, v >= 0.0, "must be >= 0")?;
        }
        for (name, v) in [
            ("hip_clearance_m", self.hip_clearance_m),
            ("knee_clearance_m", self.knee_clearance_m),
            ("foot_clearance_m", self.foot_clearance_m),
            ("platform_margin_m", self.platform_margin_m),
            ("swing_foot_tolerance_m", self.swing_foot_tolerance_m),
        ] {
            check(name, v, (0.0..1.0).contains(&v), "must lie in [0, 1) m")?;
        }
        check(
            "swing_foot_rise_m_s",
            self.swing_foot_rise_m_s,
            (0.0..10.0).contains(&self.swing_foot_rise_m_s),
            "must lie in [0, 10) m/s",
        )?;
        if let Some(r) = self.liftoff_unload_n_per_s {
            check(
                "liftoff_unload_n_per_s",
                r,
                r > 0.0,
                "must be > 0 N/s (or absent for no bound)",
            )?;
        }
        if let Some(r) = self.torque_rate_limit_nm_per_s {
            check(
                "torque_rate_limit_nm_per_s",
                r,
                r > 0.0,
                "must be > 0 N m/s (or absent for no bound)",
            )?;
        }
        let w = self.platform_edge_width_m;
        check(
            "platform_edge_width_m",
            w,
            w > 0.0 && w < 0.5,
            "must lie in (0, 0.5) m",
        )?;
        if let Some(p) = self.pitch_bound_deg {
            check(
                "pitch_bound_deg",
                p,
                p > 0.0 && p <= 180.0,
                "must lie in (0, 180]",
            )?;
        }
        let wt = &self.weights;
        check(
            "weights.torque_sq",
            wt.torque_sq,
            wt.torque_sq > 0.0,
            "must be > 0",
        )?;
        check(
            "weights.terminal_rate_sq",
            wt.terminal_rate_sq,
            wt.terminal_rate_sq >= 0.0,
            "must be >= 0",
        )?;
        let s = &self.sqp;
        check(
            "sqp.max_iterations",
            s.max_iterations as f64,
            s.max_iterations >= 1,
            "must be >= 1",
        )?;
        check(
            "sqp.violation_tol",
            s.violation_tol,
            s.violation_tol > 0.0,
            "must be > 0",
        )?;
        check("sqp.step_tol", s.step_tol, s.step_tol > 0.0, "must be > 0")?;
        check(
            "sqp.barrier_tol",
            s.barrier_tol,
            s.barrier_tol > 0.0 && s.barrier_tol < 1.0,
            "must lie in (0, 1)",
        )?;
        check(
            "sqp.hessian_regularization",
            s.hessian_regularization,
            s.hessian_regularization >= 0.0,
            "must be >= 0",
        )?;
        check(
            "sqp.armijo",
            s.armijo,
            s.armijo > 0.0 && s.armijo < 0.5,
            "must lie in (0, 0.5)",
        )?;
        check(
            "sqp.min_step",
            s.min_step,
            s.min_step > 0.0 && s.min_step < 1.0,
            "must lie in (0, 1)",
        )?;
        let ip = &self.interior_point;
        check(
            "interior_point.mu_init",
            ip.mu_init,
            ip.mu_init > 0.0,
            "must be > 0",
        )?;
        check(
            "interior_point.kappa_mu",
            ip.kappa_mu,
            ip.kappa_mu > 0.0 && ip.kappa_mu < 1.0,
            "must lie in (0, 1)",
        )?;
        check(
            "interior_point.theta_mu",
            ip.theta_mu,
            ip.theta_mu > 1.0 && ip.theta_mu < 2.0,
            "must lie in (1, 2)",
        )?;
        check("interior_point.delta_c", ip.delta_c, true, "must be finite")?;
        check(
            "interior_point.obj_scale",
            ip.obj_scale,
            ip.obj_scale > 0.0,
            "must be > 0",
        )?;
        for v in self
            .initial_joints_rad
            .iter()
            .chain(&self.landing_joints_rad)
        {
            check("initial/landing joints", *v, true, "must be finite")?;
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_grid() {
        assert_eq!(TrajoptSettings::default().validate().unwrap(), [50, 30, 40]);
    }

    #[test]
    fn off_grid_phase_is_an_error() {
        let mut s = TrajoptSettings::default();
        s.phases.rear_contact_s = 0.305;
        assert!(matches!(
            s.validate(),
            Err(Error::PhaseNotOnGrid {
                phase: "rear-contact",
                ..
            })
        ));
        s.phases.rear_contact_s = 0.0;
        assert!(matches!(s.validate(), Err(Error::PhaseNotOnGrid { .. })));
        s.phases.rear_contact_s = f64::NAN;
        assert!(matches!(s.validate(), Err(Error::PhaseNotOnGrid { .. })));
    }

    #[test]
    fn liftoff_unload_rate_must_be_positive() {
        let mut s = TrajoptSettings::default();
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            s.liftoff_unload_n_per_s = Some(bad);
            assert!(
                matches!(
                    s.validate(),
                    Err(Error::InvalidSetting {
                        name: "liftoff_unload_n_per_s",
                        ..
                    })
                ),
                "{bad}"
            );
        }
        s.liftoff_unload_n_per_s = Some(20_000.0);
        assert!(s.validate().is_ok());
    }

    #[test]
    fn torque_rate_limit_must_be_positive() {
        let mut s = TrajoptSettings::default();
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            s.torque_rate_limit_nm_per_s = Some(bad);
            assert!(
                matches!(
                    s.validate(),
                    Err(Error::InvalidSetting {
                        name: "torque_rate_limit_nm_per_s",
                        ..
                    })
                ),
                "{bad}"
            );
        }
        s.torque_rate_limit_nm_per_s = Some(2500.0);
        assert!(s.validate().is_ok());
    }

    /// Every method's and QP backend's name is one string: serde name, `Display`, `FromStr`.
    #[test]
    fn method_and_backend_names_round_trip_through_from_str_display_and_serde() {
        for m in NlpMethod::ALL {
            let name = m.to_string();
            assert_eq!(name, m.name());
            assert_eq!(name.parse::<NlpMethod>().unwrap(), m);
            let json = serde_json::to_value(m).unwrap();
            assert_eq!(json, serde_json::Value::String(name));
            assert_eq!(serde_json::from_value::<NlpMethod>(json).unwrap(), m);
        }
        for b in crate::QpBackend::ALL {
            let name = b.to_string();
            assert_eq!(name, b.name());
            assert_eq!(name.parse::<crate::QpBackend>().unwrap(), b);
            let json = serde_json::to_value(b).unwrap();
            assert_eq!(json, serde_json::Value::String(name));
            assert_eq!(serde_json::from_value::<crate::QpBackend>(json).unwrap(), b);
        }
        assert_eq!(
            "ipopt".parse::<NlpMethod>().unwrap_err().to_string(),
            "unknown NLP method 'ipopt' (known: sqp, interior-point)"
        );
        assert_eq!(
            "osqp".parse::<crate::QpBackend>().unwrap_err().to_string(),
            "unknown QP backend 'osqp' (known: interior-point, clarabel)"
        );
    }

    /// The solver sections: defaults as the solvers' tuned constants, unknown keys refused,
    /// out-of-range knobs refused by `validate`.
    #[test]
    fn solver_sections_parse_and_validate() {
        let s: TrajoptSettings = serde_json::from_str(
            r#"{"qp": {"backend": "clarabel"}, "interior_point": {"mu_init": 0.1, "kkt_cache": false}}"#,
        )
        .unwrap();
        assert_eq!(s.qp.backend, crate::QpBackend::Clarabel);
        assert_eq!(s.interior_point.mu_init, 0.1);
        assert!(!s.interior_point.kkt_cache);
        assert_eq!(s.interior_point.kappa_mu, 0.2);
        assert_eq!(s.interior_point.theta_mu, 1.5);
        assert_eq!(s.interior_point.delta_c, 1e-9);
        assert_eq!(s.interior_point.obj_scale, 1e3);
        assert!(s.interior_point.nested_dissection);
        assert!(s.validate().is_ok());
        for unknown in [
            r#"{"interior_point": {"mu0": 1.0}}"#,
            r#"{"qp": {"solver": "clarabel"}}"#,
            r#"{"sqp": {"qp": "clarabel"}}"#,
        ] {
            assert!(
                serde_json::from_str::<TrajoptSettings>(unknown).is_err(),
                "{unknown}"
            );
        }
        for (field, bad) in [
            ("interior_point.mu_init", 0.0),
            ("interior_point.kappa_mu", 1.0),
            ("interior_point.theta_mu", 2.0),
            ("interior_point.obj_scale", -1.0),
            ("interior_point.delta_c", f64::NAN),
        ] {
            let mut s = TrajoptSettings::default();
            let ip = &mut s.interior_point;
            match field {
                "interior_point.mu_init" => ip.mu_init = bad,
                "interior_point.kappa_mu" => ip.kappa_mu = bad,
                "interior_point.theta_mu" => ip.theta_mu = bad,
                "interior_point.obj_scale" => ip.obj_scale = bad,
                _ => ip.delta_c = bad,
            }
            assert!(
                matches!(s.validate(), Err(Error::InvalidSetting { name, .. }) if name == field),
                "{field}"
            );
        }
    }

    #[test]
    fn settings_parse_with_defaults_and_reject_unknown_fields() {
        let s: TrajoptSettings = serde_json::from_str(r#"{"pitch_bound_deg": null}"#).unwrap();
        assert_eq!(s.pitch_bound_deg, None);
        assert_eq!(s.dt_s, 0.01);
        assert!(serde_json::from_str::<TrajoptSettings>(r#"{"dtt": 1}"#).is_err());
    }
}
