//! Figures of `jumpctl plot` and `jumpctl report`: reading run folders and episode traces
//! (with errors that name the file and the row), aggregating seeds, and drawing with plotters.
//!
//! - [`table`]: a small CSV reader with typed, checked columns.
//! - [`curves`]: training curves of run folders and their mean/spread over seeds.
//! - [`traces`]: per-tick episode traces (`docs/trace-format.md`) and their sidecars.
//! - [`figure`]: the drawings (PNG or SVG by extension, written atomically).

pub(crate) mod curves;
pub(crate) mod figure;
pub(crate) mod table;
pub(crate) mod traces;
