//! Three-phase direct-collocation jump trajectory optimizer (faer + clarabel SQP).

mod error;
mod model;
mod motor;
mod settings;
mod transcription;

pub use error::{Error, Result};
pub use model::{FOOT_FRONT, FOOT_REAR, NQ, NU, PlanarModel, PointSet, RigidBodyTerms};
pub use settings::{CostWeights, MinNormalForces, PhaseDurations, SqpSettings, TrajoptSettings};
pub use transcription::{JumpGoal, Phase};
