//! What is drawn: the robot's pose ([`Frame`]) and the side-view obstacles ([`Obstacle`]).

use a1_model::NUM_JOINTS;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// One pose of the robot: the trunk in the world and the 12 joint angles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Trunk-frame origin in the world (x forward, y left, z up), m.
    pub base_pos_world_m: [f64; 3],
    /// Trunk orientation, world <- body, as (w, x, y, z); need not be normalized (it is
    /// normalized when drawn) but must not be zero.
    pub base_quat_wxyz: [f64; 4],
    /// Joint angles in [`a1_model::JointId::ALL`] order (FR, FL, RR, RL x hip, thigh, calf), rad.
    pub q_rad: [f64; NUM_JOINTS],
}

impl Frame {
    /// A pose in the sagittal plane: trunk origin at world `(x_m, 0, z_m)`, pitched by
    /// `pitch_rad` about +y (positive = nose down, the convention of jump-trajopt's files).
    pub fn from_planar(x_m: f64, z_m: f64, pitch_rad: f64, q_rad: [f64; NUM_JOINTS]) -> Frame {
        let half = 0.5 * pitch_rad;
        Frame {
            base_pos_world_m: [x_m, 0.0, z_m],
            base_quat_wxyz: [half.cos(), 0.0, half.sin(), 0.0],
            q_rad,
        }
    }

    /// The same pose moved by `dx_m` along world x.
    pub fn shifted_x(mut self, dx_m: f64) -> Frame {
        self.base_pos_world_m[0] += dx_m;
        self
    }

    /// Checks the frame (`index` names it in errors) and returns the trunk position and the
    /// normalized orientation.
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] for a NaN or infinite value, [`Error::ZeroQuaternion`] for a
    /// quaternion of norm below 1e-9.
    pub fn checked(&self, index: usize) -> Result<(Vector3<f64>, UnitQuaternion<f64>)> {
        let fields: [(&str, &[f64]); 3] = [
            ("base_pos_world_m", &self.base_pos_world_m),
            ("base_quat_wxyz", &self.base_quat_wxyz),
            ("q_rad", &self.q_rad),
        ];
        for (name, values) in fields {
            if values.iter().any(|v| !v.is_finite()) {
                return Err(Error::NonFinite {
                    what: format!("frame {index} {name}"),
                });
            }
        }
        let [w, x, y, z] = self.base_quat_wxyz;
        let q = Quaternion::new(w, x, y, z);
        if q.norm() < 1e-9 {
            return Err(Error::ZeroQuaternion { index });
        }
        Ok((
            Vector3::from(self.base_pos_world_m),
            UnitQuaternion::from_quaternion(q),
        ))
    }
}

/// A box seen from the side: a rectangle from the floor (z = 0) up to `height_m`, between
/// `x_min_m` and `x_max_m` (blocks under the feet, the landing platform).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Obstacle {
    /// Left (rear) edge, world x, m.
    pub x_min_m: f64,
    /// Right (front) edge, world x, m; > `x_min_m`.
    pub x_max_m: f64,
    /// Height of the top face above the floor, m; > 0.
    pub height_m: f64,
}

impl Obstacle {
    /// A block centred at world `center_x_m` with half extent `half_x_m` along x.
    pub fn block(center_x_m: f64, half_x_m: f64, height_m: f64) -> Obstacle {
        Obstacle {
            x_min_m: center_x_m - half_x_m,
            x_max_m: center_x_m + half_x_m,
            height_m,
        }
    }

    /// A platform whose near edge is at `near_edge_x_m`, `length_m` long along x.
    pub fn platform(near_edge_x_m: f64, length_m: f64, height_m: f64) -> Obstacle {
        Obstacle {
            x_min_m: near_edge_x_m,
            x_max_m: near_edge_x_m + length_m,
            height_m,
        }
    }

    /// Checks the obstacle (`index` names it in errors).
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] for NaN or infinite edges, [`Error::BadObstacle`] if
    /// `x_min_m >= x_max_m` or `height_m <= 0`.
    pub fn check(&self, index: usize) -> Result<()> {
        if ![self.x_min_m, self.x_max_m, self.height_m]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(Error::NonFinite {
                what: format!("obstacle {index}"),
            });
        }
        if self.x_min_m >= self.x_max_m || self.height_m <= 0.0 {
            return Err(Error::BadObstacle {
                index,
                x_min_m: self.x_min_m,
                x_max_m: self.x_max_m,
                height_m: self.height_m,
            });
        }
        Ok(())
    }
}
