//! Three-phase direct-collocation jump trajectory optimizer (faer + clarabel SQP).

mod error;
mod model;

pub use error::{Error, Result};
pub use model::{FOOT_FRONT, FOOT_REAR, NQ, NU, PlanarModel, PointSet, RigidBodyTerms};
