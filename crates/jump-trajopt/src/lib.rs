#![doc = include_str!("../README.md")]
// Index loops mirror the matrix formulas (rows i, columns j) throughout the numeric code.
#![allow(clippy::needless_range_loop)]

mod error;
mod interior;
mod library;
mod library_config;
mod model;
mod motor;
mod qp;
mod replay;
mod settings;
mod solution;
mod sqp;
mod trajectory;
mod transcription;

pub use error::{Error, Result};
pub use library::{
    LibraryProgress, library_goals, library_settings, save_library, solve_library,
    solve_library_parallel, trajectory_file_name,
};
pub use library_config::{GoalOverrides, InteriorPointOverrides, LibraryConfig};
pub use model::{FOOT_FRONT, FOOT_REAR, NQ, NU, PlanarModel, PointSet, RigidBodyTerms};
pub use qp::QpBackend;
pub use replay::{ReplayFeedback, ReplayReport, local_defects_rad, replay, replay_with_feedback};
pub use settings::{
    Collocation, CostWeights, HessianApproximation, InteriorPointSettings, MinNormalForces,
    NlpMethod, PhaseDurations, QpSettings, SqpSettings, TrajoptSettings,
};
pub use solution::{PlanarKnot, Solution, SqpProgress, solve, solve_with_progress};
pub use transcription::GOAL_RANGE;
// The trajectory file and the solver outcome it records are jump-data's (the format crate the
// env and the tools read without this optimizer); re-exported so that a plan's types come from
// one place.
pub use a1_model::{JOINT_NAMES, NUM_JOINTS};
pub use jump_data::{
    JOINT_LIMIT_TOLERANCE_RAD, JumpGoal, JumpTrajectory, Phase, PlanLimits, SCHEMA_VERSION,
    Samples, SolveStats, SolveStatus, SolveTiming,
};
