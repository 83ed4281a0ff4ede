#![doc = include_str!("../README.md")]

mod arrays;
mod env;
mod errors;
mod gap;
mod limits;
mod module;
mod render;
mod settings;
mod trajopt;
mod vec_env;

pub use errors::{Error, Result};
