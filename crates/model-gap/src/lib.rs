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
pub mod selection;
pub mod significance;

pub use effects::{EffectKind, Effects};
pub use error::{Error, Result};
pub use identify::{GapAnalysis, GapSettings, Outcome, analyze, analyze_for};
pub use overlay::{Overlay, UnsupportedEffect};
pub use plant::Plant;
pub use record::{
    JumpRecordSettings, Protocol, RecordSettings, SensorNoise, load_jump_reference,
    load_jump_reference_for, record, record_jump, record_jump_on, record_on,
};
pub use report::{ReportFiles, write_report};
