#![doc = include_str!("../README.md")]

pub mod breakdown;
pub mod compare;
pub mod effects;
mod error;
pub mod fit;
pub mod identify;
pub mod log;
pub mod overlay;
pub mod plant;
pub mod plot;
pub mod record;
pub mod replay;
pub mod report;

pub use effects::{EffectKind, Effects};
pub use error::{Error, Result};
pub use identify::{GapAnalysis, GapSettings, Outcome, analyze};
pub use overlay::Overlay;
pub use plant::Plant;
pub use record::{Protocol, RecordSettings, SensorNoise, record};
pub use report::{ReportFiles, write_report};
