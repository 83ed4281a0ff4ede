#![doc = include_str!("../README.md")]

mod encode;
mod error;
mod frame;
mod image;
mod side_view;
mod skeleton;
mod view;

pub use encode::{encode_gif, gif_delay_cs, write_atomic, write_gif};
pub use error::{Error, Result};
pub use frame::{Frame, Obstacle};
pub use image::RgbImage;
pub use side_view::{
    render_sequence, render_side_view, render_side_view_in, snapshot_strip, strip_indices,
    window_for,
};
pub use skeleton::{LegPoints, Skeleton};
pub use view::{Colour, Colours, Framing, MAX_SIDE_PX, View, Window};
