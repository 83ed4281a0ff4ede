#![doc = include_str!("../README.md")]
// Index loops mirror the matrix formulas (rows i, columns j) throughout the numeric code.
#![allow(clippy::needless_range_loop)]

mod error;
mod interior;
mod library;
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
    HIGH_JUMP_POWER_HEADROOM_W, INTERIOR_POINT_JOINT_ACCEL_SQ,
    INTERIOR_POINT_LIFTOFF_UNLOAD_N_PER_S, LIBRARY_GOALS, LIFTOFF_UNLOAD_N_PER_S, LibraryProgress,
    library_goals, library_settings, save_library, solve_library, solve_library_parallel,
    trajectory_file_name,
};
pub use model::{FOOT_FRONT, FOOT_REAR, NQ, NU, PlanarModel, PointSet, RigidBodyTerms};
pub use qp::QpBackend;
pub use replay::{ReplayFeedback, ReplayReport, local_defects_rad, replay, replay_with_feedback};
pub use settings::{
    Collocation, CostWeights, HessianApproximation, MinNormalForces, NlpMethod, PhaseDurations,
    SqpSettings, TrajoptSettings,
};
pub use solution::{PlanarKnot, Solution, SqpProgress, solve, solve_with_progress};
pub use sqp::{SolveStats, SolveStatus, SolveTiming};
pub use trajectory::{
    JOINT_LIMIT_TOLERANCE_RAD, JOINT_NAMES, JumpTrajectory, NUM_JOINTS, SCHEMA_VERSION, Samples,
};
pub use transcription::{JumpGoal, Phase};
