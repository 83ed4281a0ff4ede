#![doc = include_str!("../README.md")]

mod error;
mod eval;
mod report;
mod scene;
mod trace;
mod trajectory;

pub use error::{Error, Result};
pub use eval::{BLOCK_STEP_EDGES_M, BlockStepBin, EvalSummary, MeanStd};
pub use report::{EpisodeReport, NoiseSample};
pub use scene::{Block, Platform};
pub use trace::{
    EpisodeTrace, TRACE_SCHEMA_VERSION, TRACE_SCHEMA_VERSIONS_READ, TraceLimits, TraceMeta,
    TracePhase, TraceRow, trace_csv_header,
};
pub use trajectory::{
    JOINT_LIMIT_TOLERANCE_RAD, JumpGoal, JumpTrajectory, Phase, PlanLimits, SCHEMA_VERSION,
    Samples, SolveStats, SolveStatus, SolveTiming,
};
