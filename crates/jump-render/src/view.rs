//! How a picture is drawn: image size, framing (metres per pixel) and colours.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Largest image side, px (GIF stores sizes in 16 bits).
pub const MAX_SIDE_PX: u32 = 65_535;

/// An RGB8 colour.
pub type Colour = [u8; 3];

/// Where the world window of a picture comes from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum Framing {
    /// Fit the robot in every frame drawn (and the floor, and the tops of obstacles under it)
    /// with [`View::margin_m`] around, same scale in x and z, centred.
    Auto,
    /// A fixed world window: its lower-left corner and the scale.
    Fixed {
        /// World x at the left image edge, m.
        x_min_m: f64,
        /// World z at the bottom image edge, m.
        z_min_m: f64,
        /// Metres per pixel (both axes), > 0.
        m_per_px: f64,
    },
    /// A fixed scale, the window centred in x on the mean trunk x of the frames drawn.
    Follow {
        /// World z at the bottom image edge, m.
        z_min_m: f64,
        /// Metres per pixel (both axes), > 0.
        m_per_px: f64,
    },
}

/// The colours of a picture (far-side legs are [`Colours::leg`] faded toward the background by
/// [`View::far_side_fade`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Colours {
    /// Sky.
    pub background: Colour,
    /// Below the floor.
    pub ground: Colour,
    /// The floor line (z = 0).
    pub ground_line: Colour,
    /// Blocks and platform.
    pub obstacle: Colour,
    /// Their outline.
    pub obstacle_edge: Colour,
    /// Inside of the trunk box.
    pub trunk: Colour,
    /// Its outline.
    pub trunk_edge: Colour,
    /// Thigh and calf segments.
    pub leg: Colour,
    /// Thigh-joint and knee dots.
    pub joint: Colour,
    /// Foot spheres.
    pub foot: Colour,
    /// The line between the panels of a snapshot strip.
    pub separator: Colour,
}

impl Default for Colours {
    fn default() -> Self {
        Self {
            background: [255, 255, 255],
            ground: [222, 216, 204],
            ground_line: [90, 80, 70],
            obstacle: [170, 160, 150],
            obstacle_edge: [90, 80, 70],
            trunk: [150, 180, 220],
            trunk_edge: [20, 40, 90],
            leg: [40, 40, 40],
            joint: [200, 60, 40],
            foot: [20, 20, 20],
            separator: [160, 160, 160],
        }
    }
}

/// Picture settings. Defaults: 480 x 320 px, auto framing with 0.1 m margin, the A1 trunk box.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct View {
    /// Image (or strip panel) width, px.
    pub width_px: u32,
    /// Image height, px.
    pub height_px: u32,
    /// World window.
    pub framing: Framing,
    /// Space around the robot with [`Framing::Auto`], m.
    pub margin_m: f64,
    /// Trunk box size (x, y, z) centred on the trunk-frame origin, m. The default is the A1
    /// URDF's trunk collision box, 0.267 x 0.194 x 0.114 (a1-model does not expose collision
    /// shapes).
    pub trunk_box_m: [f64; 3],
    /// Radius of the hip motor drawn as a disc around each thigh joint, m (default: the A1
    /// URDF's hip cylinder, 0.046).
    pub hip_radius_m: f64,
    /// Calf line width, px (the thigh is drawn 1.5 times as wide).
    pub leg_width_px: f64,
    /// Trunk outline width, px.
    pub outline_width_px: f64,
    /// Radius of the joint dots, px.
    pub joint_radius_px: f64,
    /// How far the far-side (left) legs fade toward the background, 0 (not) to 1 (invisible).
    pub far_side_fade: f64,
    /// Colours.
    pub colours: Colours,
}

impl Default for View {
    fn default() -> Self {
        Self {
            width_px: 480,
            height_px: 320,
            framing: Framing::Auto,
            margin_m: 0.1,
            trunk_box_m: [0.267, 0.194, 0.114],
            hip_radius_m: 0.046,
            leg_width_px: 4.0,
            outline_width_px: 2.0,
            joint_radius_px: 3.5,
            far_side_fade: 0.55,
            colours: Colours::default(),
        }
    }
}

fn positive(field: &'static str, value: f64) -> Result<()> {
    if !value.is_finite() {
        return Err(Error::NonFinite {
            what: format!("view {field}"),
        });
    }
    if value <= 0.0 {
        return Err(Error::BadViewSetting {
            field,
            value,
            rule: "must be > 0",
        });
    }
    Ok(())
}

impl View {
    /// Checks the settings.
    ///
    /// # Errors
    ///
    /// [`Error::ZeroSize`] / [`Error::TooLarge`] for the image size, [`Error::NonFinite`] or
    /// [`Error::BadViewSetting`] for a scale, margin, width or fade out of range.
    pub fn check(&self) -> Result<()> {
        check_size(u64::from(self.width_px), u64::from(self.height_px))?;
        match self.framing {
            Framing::Auto => {}
            Framing::Fixed {
                x_min_m,
                z_min_m,
                m_per_px,
            } => {
                positive("framing.m_per_px", m_per_px)?;
                if !(x_min_m.is_finite() && z_min_m.is_finite()) {
                    return Err(Error::NonFinite {
                        what: "view framing corner".into(),
                    });
                }
            }
            Framing::Follow { z_min_m, m_per_px } => {
                positive("framing.m_per_px", m_per_px)?;
                if !z_min_m.is_finite() {
                    return Err(Error::NonFinite {
                        what: "view framing.z_min_m".into(),
                    });
                }
            }
        }
        if !self.margin_m.is_finite() {
            return Err(Error::NonFinite {
                what: "view margin_m".into(),
            });
        }
        if self.margin_m < 0.0 {
            return Err(Error::BadViewSetting {
                field: "margin_m",
                value: self.margin_m,
                rule: "must be >= 0",
            });
        }
        for (field, v) in [
            ("trunk_box_m", self.trunk_box_m[0]),
            ("trunk_box_m", self.trunk_box_m[1]),
            ("trunk_box_m", self.trunk_box_m[2]),
            ("hip_radius_m", self.hip_radius_m),
            ("leg_width_px", self.leg_width_px),
            ("outline_width_px", self.outline_width_px),
            ("joint_radius_px", self.joint_radius_px),
        ] {
            positive(field, v)?;
        }
        if !(0.0..=1.0).contains(&self.far_side_fade) {
            return Err(Error::BadViewSetting {
                field: "far_side_fade",
                value: self.far_side_fade,
                rule: "must be in [0, 1]",
            });
        }
        Ok(())
    }
}

/// Checks an image size (as u64 so that products of sizes can be checked too).
pub(crate) fn check_size(width_px: u64, height_px: u64) -> Result<()> {
    if width_px == 0 || height_px == 0 {
        return Err(Error::ZeroSize {
            width_px: u32::try_from(width_px).unwrap_or(u32::MAX),
            height_px: u32::try_from(height_px).unwrap_or(u32::MAX),
        });
    }
    let max = u64::from(MAX_SIDE_PX);
    if width_px > max || height_px > max {
        return Err(Error::TooLarge {
            width_px,
            height_px,
            max_px: MAX_SIDE_PX,
        });
    }
    Ok(())
}

/// The resolved mapping from world (x, z) to pixels of one image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// World x at the left image edge, m.
    pub x_min_m: f64,
    /// World z at the bottom image edge, m.
    pub z_min_m: f64,
    /// Metres per pixel.
    pub m_per_px: f64,
    /// Image width, px.
    pub width_px: u32,
    /// Image height, px.
    pub height_px: u32,
}

impl Window {
    /// Pixel coordinates (column, row; continuous, row 0 at the top edge) of world `(x, z)`.
    pub fn to_px(&self, x_m: f64, z_m: f64) -> (f64, f64) {
        (
            (x_m - self.x_min_m) / self.m_per_px,
            f64::from(self.height_px) - (z_m - self.z_min_m) / self.m_per_px,
        )
    }

    /// World z at the centre of pixel row `row`.
    pub fn row_z_m(&self, row: u32) -> f64 {
        self.z_min_m + (f64::from(self.height_px) - f64::from(row) - 0.5) * self.m_per_px
    }

    /// World x at the centre of pixel column `col`.
    pub fn col_x_m(&self, col: u32) -> f64 {
        self.x_min_m + (f64::from(col) + 0.5) * self.m_per_px
    }
}
