//! Leg forward kinematics, foot Jacobian and analytic inverse kinematics, in the trunk frame.
//!
//! With `Rx`, `Ry` the rotations about the joint axes (+x for the hip, +y for thigh and calf) and
//! the [`LegGeometry`] offsets `o_h` (hip origin), `t` (thigh origin), `c` (calf origin), `f` (foot
//! centre):
//!
//! ```text
//! p3 = c + Ry(q_calf) f                  (thigh frame)
//! p2 = t + Ry(q_thigh) p3                (hip frame)
//! p  = o_h + Rx(q_hip) p2                (trunk frame)
//! ```
//!
//! The Jacobian columns are `e_x x (p - o_h)`, `Rx(q_hip) (e_y x Ry(q_thigh) p3)` and
//! `Rx(q_hip) Ry(q_thigh) (e_y x Ry(q_calf) f)` (each joint's axis cross the lever arm to the foot).

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::joint::{JointKind, Leg};
use crate::robot::{LegGeometry, Robot};

/// Tolerance on joint limits in [`Robot::leg_ik`], rad.
pub const IK_LIMIT_TOL_RAD: f64 = 1e-9;

/// Rotation about +y applied to (x, z): `(x cos a + z sin a, -x sin a + z cos a)`.
#[inline]
fn rot_y(v: &Vector3<f64>, (s, c): (f64, f64)) -> Vector3<f64> {
    Vector3::new(c * v.x + s * v.z, v.y, -s * v.x + c * v.z)
}

/// Rotation about +x applied to (y, z).
#[inline]
fn rot_x(v: &Vector3<f64>, (s, c): (f64, f64)) -> Vector3<f64> {
    Vector3::new(v.x, c * v.y - s * v.z, s * v.y + c * v.z)
}

/// `e_y x v`.
#[inline]
fn ey_cross(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.z, 0.0, -v.x)
}

/// `e_x x v`.
#[inline]
fn ex_cross(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(0.0, -v.z, v.y)
}

/// Angle of the sagittal vector (x, z) such that `Ry(a)` adds `a` to it: `atan2(x, z)`.
#[inline]
fn sagittal_angle(x: f64, z: f64) -> f64 {
    x.atan2(z)
}

/// Wraps `a` to (-pi, pi], then shifts it by 2 pi if that puts it inside `[lower, upper]`.
fn wrap_into(a: f64, lower: f64, upper: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut w = a.rem_euclid(TAU);
    if w > PI {
        w -= TAU;
    }
    [w, w + TAU, w - TAU]
        .into_iter()
        .find(|c| *c >= lower - IK_LIMIT_TOL_RAD && *c <= upper + IK_LIMIT_TOL_RAD)
        .unwrap_or(w)
}

pub(crate) fn foot_position(g: &LegGeometry, q: &[f64; 3]) -> Vector3<f64> {
    let (s1, s2, s3) = (q[0].sin_cos(), q[1].sin_cos(), q[2].sin_cos());
    let p3 = g.calf_origin_m + rot_y(&g.foot_centre_m, s3);
    let p2 = g.thigh_origin_m + rot_y(&p3, s2);
    g.hip_origin_m + rot_x(&p2, s1)
}

pub(crate) fn foot_position_and_jacobian(
    g: &LegGeometry,
    q: &[f64; 3],
) -> (Vector3<f64>, Matrix3<f64>) {
    let (s1, s2, s3) = (q[0].sin_cos(), q[1].sin_cos(), q[2].sin_cos());
    let f3 = rot_y(&g.foot_centre_m, s3); // calf lever, thigh frame
    let p3 = g.calf_origin_m + f3;
    let r2 = rot_y(&p3, s2); // thigh-joint lever, hip frame
    let p2 = g.thigh_origin_m + r2;
    let r1 = rot_x(&p2, s1); // hip lever, trunk frame
    let col_hip = ex_cross(&r1);
    let col_thigh = rot_x(&ey_cross(&r2), s1);
    let col_calf = rot_x(&rot_y(&ey_cross(&f3), s2), s1);
    (
        g.hip_origin_m + r1,
        Matrix3::from_columns(&[col_hip, col_thigh, col_calf]),
    )
}

impl Robot {
    /// Foot-sphere centre of `leg` in the trunk frame (x forward, y left, z up; origin = trunk
    /// link origin), m, for `q_leg = [hip, thigh, calf]` in rad. No limit check.
    pub fn foot_position(&self, leg: Leg, q_leg: &[f64; 3]) -> Vector3<f64> {
        foot_position(self.leg_geometry(leg), q_leg)
    }

    /// `d foot_position / d q_leg` (3x3, column j = joint j), m/rad, trunk frame. Analytic, exact.
    pub fn foot_jacobian(&self, leg: Leg, q_leg: &[f64; 3]) -> Matrix3<f64> {
        foot_position_and_jacobian(self.leg_geometry(leg), q_leg).1
    }

    /// [`Robot::foot_position`] and [`Robot::foot_jacobian`] together (shares the trigonometry).
    pub fn foot_position_and_jacobian(
        &self,
        leg: Leg,
        q_leg: &[f64; 3],
    ) -> (Vector3<f64>, Matrix3<f64>) {
        foot_position_and_jacobian(self.leg_geometry(leg), q_leg)
    }

    /// All four foot-sphere centres in the trunk frame for a 12-joint configuration in
    /// [`JointId::ALL`](crate::JointId::ALL) order, m.
    pub fn foot_positions(&self, q: &[f64; 12]) -> [Vector3<f64>; 4] {
        Leg::ALL.map(|leg| self.foot_position(leg, &leg.of(q)))
    }

    /// Analytic inverse kinematics: joint angles `[hip, thigh, calf]` (rad) that put `leg`'s
    /// foot-sphere centre at `foot_trunk` (trunk frame, m).
    ///
    /// Branch choice:
    /// - **knee backward**: the calf is rotated by an angle in [-pi, 0] relative to the thigh
    ///   segment (for the A1: `q_calf` in [-pi, 0], like the home pose's -1.8);
    /// - **hip**: the foot below the thigh-joint axis in the hip frame is preferred; the other
    ///   hip solution (foot above, e.g. legs flipped over the trunk) is returned only if the
    ///   preferred one violates a joint limit and it does not.
    ///
    /// Angles are wrapped to (-pi, pi] and then shifted by 2 pi if that brings them inside their
    /// limits (the A1 thigh range, -1.05..4.19 rad, is wider than pi).
    ///
    /// **Limits are checked**: with a tolerance of [`IK_LIMIT_TOL_RAD`].
    ///
    /// # Errors
    ///
    /// [`Error::Unreachable`] if the target is not finite, closer to the hip's x axis than the
    /// leg's lateral offset, or outside the annulus the thigh and calf can reach;
    /// [`Error::OutsideJointLimits`] if it is reachable only outside the joint limits (the error
    /// carries the solution, so callers may clamp it).
    pub fn leg_ik(&self, leg: Leg, foot_trunk: &Vector3<f64>) -> Result<[f64; 3]> {
        let g = self.leg_geometry(leg);
        let target: [f64; 3] = (*foot_trunk).into();
        let unreachable = |reason: String| Error::Unreachable {
            leg,
            target_trunk_m: target,
            reason,
        };
        if !target.iter().all(|v| v.is_finite()) {
            return Err(unreachable("target is not finite".to_owned()));
        }
        let r = foot_trunk - g.hip_origin_m;
        // The hip rotation keeps x and the distance from the hip axis; y in the hip frame is the
        // constant lateral offset d.
        let d = g.thigh_origin_m.y + g.calf_origin_m.y + g.foot_centre_m.y;
        let rho2 = r.y * r.y + r.z * r.z;
        if rho2 < d * d {
            return Err(unreachable(format!(
                "distance {:.6} m from the hip axis is less than the lateral offset {:.6} m",
                rho2.sqrt(),
                d.abs()
            )));
        }
        let h = (rho2 - d * d).sqrt();
        let l1 = g.calf_origin_m.x.hypot(g.calf_origin_m.z);
        let l2 = g.foot_centre_m.x.hypot(g.foot_centre_m.z);
        let alpha = sagittal_angle(g.calf_origin_m.x, g.calf_origin_m.z);
        let beta = sagittal_angle(g.foot_centre_m.x, g.foot_centre_m.z);
        let [hip, thigh, calf] = leg.joints().map(|id| self.joint(id));

        // Errors of the preferred branch first; a limit error (which carries a solution) wins over
        // an out-of-reach one.
        let (mut limit_error, mut reach_error) = (None, None);
        for vz in [-h, h] {
            let q_hip = wrap_into(r.z.atan2(r.y) - vz.atan2(d), hip.lower_rad, hip.upper_rad);
            // Sagittal problem in the hip frame, relative to the thigh joint.
            let wx = r.x - g.thigh_origin_m.x;
            let wz = vz - g.thigh_origin_m.z;
            let w2 = wx * wx + wz * wz;
            let cos_gamma = (w2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
            if !(-1.0 - 1e-12..=1.0 + 1e-12).contains(&cos_gamma) {
                reach_error.get_or_insert_with(|| {
                    unreachable(format!(
                        "distance {:.6} m from the thigh joint is outside [{:.6}, {:.6}] m",
                        w2.sqrt(),
                        (l1 - l2).abs(),
                        l1 + l2
                    ))
                });
                continue;
            }
            let gamma = -cos_gamma.clamp(-1.0, 1.0).acos(); // knee backward: gamma in [-pi, 0]
            let q_calf = wrap_into(gamma + alpha - beta, calf.lower_rad, calf.upper_rad);
            let s3 = q_calf.sin_cos();
            let knee = g.calf_origin_m + rot_y(&g.foot_centre_m, s3);
            let q_thigh = wrap_into(
                sagittal_angle(wx, wz) - sagittal_angle(knee.x, knee.z),
                thigh.lower_rad,
                thigh.upper_rad,
            );
            let q = [q_hip, q_thigh, q_calf];
            let violation = JointKind::ALL
                .into_iter()
                .zip([hip, thigh, calf])
                .find(|(k, j)| {
                    let a = q[k.index()];
                    !(a >= j.lower_rad - IK_LIMIT_TOL_RAD && a <= j.upper_rad + IK_LIMIT_TOL_RAD)
                });
            match violation {
                None => return Ok(q),
                Some((kind, j)) => {
                    limit_error.get_or_insert(Error::OutsideJointLimits {
                        leg,
                        target_trunk_m: target,
                        kind,
                        angle_rad: q[kind.index()],
                        lower_rad: j.lower_rad,
                        upper_rad: j.upper_rad,
                        q_leg: q,
                    });
                }
            }
        }
        Err(limit_error
            .or(reach_error)
            .unwrap_or_else(|| unreachable("no solution".to_owned())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_into_prefers_the_limited_representative() {
        use std::f64::consts::PI;
        assert!((wrap_into(3.5, -1.0, 4.2) - 3.5).abs() < 1e-15);
        assert!((wrap_into(3.5 - 2.0 * PI, -1.0, 4.2) - 3.5).abs() < 1e-12);
        assert!((wrap_into(7.0, -0.5, 0.5) - (7.0 - 2.0 * PI)).abs() < 1e-12);
    }
}
