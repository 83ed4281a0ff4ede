#![doc = include_str!("../README.md")]

mod error;
pub mod log;

pub use error::{Error, Result};
