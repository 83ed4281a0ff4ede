//! Rigid-body terms of the planar model, generic over the scalar.

use num_dual::DualNum;

use super::PlanarModel;

/// Number of generalized coordinates.
pub const NQ: usize = 7;
/// Number of actuated joints (thigh_F, calf_F, thigh_R, calf_R).
pub const NU: usize = 4;
/// Index of the front foot in foot-indexed arrays.
pub const FOOT_FRONT: usize = 0;
/// Index of the rear foot in foot-indexed arrays.
pub const FOOT_REAR: usize = 1;

/// Gravitational acceleration, m/s^2.
pub(crate) const GRAVITY_M_S2: f64 = 9.81;

/// Mass matrix and bias forces: `M(q) qdd + h(q, qd) = S tau + sum_c J_c^T f_c`.
#[derive(Clone, Debug)]
pub struct RigidBodyTerms<T> {
    /// Mass matrix `M(q)` (symmetric, 7 x 7).
    pub mass: [[T; NQ]; NQ],
    /// Bias `h(q, qd)`: Coriolis/centrifugal plus gravity.
    pub bias: [T; NQ],
}

/// Which shares of [`PlanarModel::lagrangian_terms`] to sum: the trunk body's and each leg's
/// (thigh, calf, contact force and contact velocity terms).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct LagrangianParts {
    /// The trunk body's inertial term.
    pub(crate) trunk: bool,
    /// Each leg's terms (front, rear).
    pub(crate) legs: [bool; 2],
}

/// World (x, z) positions of the points that need ground clearance, per leg (front, rear).
#[derive(Clone, Debug)]
pub struct PointSet<T> {
    /// Thigh joint (hip) positions.
    pub hip: [[T; 2]; 2],
    /// Calf joint (knee) positions.
    pub knee: [[T; 2]; 2],
    /// Foot-sphere centres.
    pub foot: [[T; 2]; 2],
}

/// A point fixed in one body: position, Jacobian (2 x 7) and `Jdot qd` (the acceleration at
/// `qdd = 0`).
#[derive(Clone, Debug)]
pub(crate) struct PointKin<T> {
    pub(crate) pos: [T; 2],
    pub(crate) jac: [[T; NQ]; 2],
    pub(crate) bias_acc: [T; 2],
}

#[derive(Clone, Copy, Debug)]
enum Body {
    Trunk,
    Thigh(usize),
    Calf(usize),
}

/// sin/cos of the absolute body angles and their rates.
struct Frames<T> {
    base: [T; 2],
    trunk: (T, T, T),
    thigh: [(T, T, T); 2],
    calf: [(T, T, T); 2],
}

#[inline]
fn rot<T: DualNum<Primitive = f64> + Copy>(cs: (T, T, T), p: [f64; 2]) -> [T; 2] {
    let (s, c, _) = cs;
    [c * p[0] + s * p[1], -s * p[0] + c * p[1]]
}

/// d/dphi of a rotated vector `r`: `(r_z, -r_x)`.
#[inline]
fn perp<T: Copy + std::ops::Neg<Output = T>>(r: [T; 2]) -> [T; 2] {
    [r[1], -r[0]]
}

#[inline]
fn add<T: DualNum<Primitive = f64> + Copy>(a: [T; 2], b: [T; 2]) -> [T; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

/// One rigid body of the planar model: which body, mass (kg), inertia about its COM (kg m^2),
/// COM in the body frame (m), and the coordinates whose rates sum to its angular velocity.
type BodyRow = (Body, f64, f64, [f64; 2], &'static [usize]);

impl PlanarModel {
    /// The five bodies (trunk, front thigh and calf, rear thigh and calf), in the order every
    /// body-by-body sum here takes them.
    fn bodies(&self) -> [BodyRow; 5] {
        let thigh = |leg| {
            (
                Body::Thigh(leg),
                self.thigh_mass_kg,
                self.thigh_inertia_kg_m2,
                self.thigh_com_m,
            )
        };
        let calf = |leg| {
            (
                Body::Calf(leg),
                self.calf_mass_kg,
                self.calf_inertia_kg_m2,
                self.calf_com_m,
            )
        };
        let with = |(b, m, i, c): (Body, f64, f64, [f64; 2]), w: &'static [usize]| (b, m, i, c, w);
        [
            (
                Body::Trunk,
                self.trunk_mass_kg,
                self.trunk_inertia_kg_m2,
                self.trunk_com_m,
                &[2],
            ),
            with(thigh(FOOT_FRONT), &[2, 3]),
            with(calf(FOOT_FRONT), &[2, 3, 4]),
            with(thigh(FOOT_REAR), &[2, 5]),
            with(calf(FOOT_REAR), &[2, 5, 6]),
        ]
    }

    fn hip_m(&self, leg: usize) -> [f64; 2] {
        if leg == FOOT_FRONT {
            self.hip_front_m
        } else {
            self.hip_rear_m
        }
    }

    fn frames<T: DualNum<Primitive = f64> + Copy>(&self, q: &[T; NQ], v: &[T; NQ]) -> Frames<T> {
        let ang = |phi: T, w: T| {
            let (s, c) = phi.sin_cos();
            (s, c, w)
        };
        let trunk = ang(q[2], v[2]);
        let mut thigh = [trunk; 2];
        let mut calf = [trunk; 2];
        for leg in 0..2 {
            let (jt, jc) = (3 + 2 * leg, 4 + 2 * leg);
            thigh[leg] = ang(q[2] + q[jt], v[2] + v[jt]);
            calf[leg] = ang(q[2] + q[jt] + q[jc], v[2] + v[jt] + v[jc]);
        }
        Frames {
            base: [q[0], q[1]],
            trunk,
            thigh,
            calf,
        }
    }

    fn point<T: DualNum<Primitive = f64> + Copy>(
        &self,
        fr: &Frames<T>,
        body: Body,
        local: [f64; 2],
    ) -> PointKin<T> {
        let zero = T::from(0.0);
        let mut jac = [[zero; NQ]; 2];
        jac[0][0] = T::from(1.0);
        jac[1][1] = T::from(1.0);
        let set = |jac: &mut [[T; NQ]; 2], col: usize, r: [T; 2]| {
            let d = perp(r);
            jac[0][col] = d[0];
            jac[1][col] = d[1];
        };
        let cent = |cs: (T, T, T), r: [T; 2]| {
            let w2 = cs.2 * cs.2;
            [-w2 * r[0], -w2 * r[1]]
        };
        match body {
            Body::Trunk => {
                let r0 = rot(fr.trunk, local);
                set(&mut jac, 2, r0);
                PointKin {
                    pos: add(fr.base, r0),
                    jac,
                    bias_acc: cent(fr.trunk, r0),
                }
            }
            Body::Thigh(leg) => {
                let rh = rot(fr.trunk, self.hip_m(leg));
                let r1 = rot(fr.thigh[leg], local);
                set(&mut jac, 2, add(rh, r1));
                set(&mut jac, 3 + 2 * leg, r1);
                PointKin {
                    pos: add(add(fr.base, rh), r1),
                    jac,
                    bias_acc: add(cent(fr.trunk, rh), cent(fr.thigh[leg], r1)),
                }
            }
            Body::Calf(leg) => {
                let rh = rot(fr.trunk, self.hip_m(leg));
                let rk = rot(fr.thigh[leg], [0.0, -self.thigh_length_m]);
                let r2 = rot(fr.calf[leg], local);
                set(&mut jac, 2, add(add(rh, rk), r2));
                set(&mut jac, 3 + 2 * leg, add(rk, r2));
                set(&mut jac, 4 + 2 * leg, r2);
                PointKin {
                    pos: add(add(add(fr.base, rh), rk), r2),
                    jac,
                    bias_acc: add(
                        add(cent(fr.trunk, rh), cent(fr.thigh[leg], rk)),
                        cent(fr.calf[leg], r2),
                    ),
                }
            }
        }
    }

    /// Mass matrix and bias forces (Coriolis, centrifugal, gravity) at `(q, qd)`.
    ///
    /// Built body by body from COM Jacobians: `M = sum m J^T J + I w w^T`,
    /// `h = sum m J^T (Jdot qd + g e_z)` (planar bodies have no gyroscopic term).
    pub fn rigid_body_terms<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T; NQ],
        qd: &[T; NQ],
    ) -> RigidBodyTerms<T> {
        let fr = self.frames(q, qd);
        let zero = T::from(0.0);
        let mut mass = [[zero; NQ]; NQ];
        let mut bias = [zero; NQ];
        for (body, m, inertia, com, wcols) in self.bodies() {
            let pk = self.point(&fr, body, com);
            let acc = [pk.bias_acc[0], pk.bias_acc[1] + GRAVITY_M_S2];
            for i in 0..NQ {
                let ji = [pk.jac[0][i], pk.jac[1][i]];
                bias[i] += (ji[0] * acc[0] + ji[1] * acc[1]) * m;
                for j in i..NQ {
                    mass[i][j] += (ji[0] * pk.jac[0][j] + ji[1] * pk.jac[1][j]) * m;
                }
            }
            for &i in wcols {
                for &j in wcols {
                    if j >= i {
                        mass[i][j] += T::from(inertia);
                    }
                }
            }
        }
        for i in 0..NQ {
            for j in 0..i {
                mass[i][j] = mass[j][i];
            }
        }
        RigidBodyTerms { mass, bias }
    }

    /// `lam^T (M(q) qdd + h(q, qd) - sum_c J_c(q)^T f_c)` without forming `M` (the torque term is
    /// linear and constant in `(q, qd)`, so it is left out): per body `m (J lam) . (J qdd + Jdot qd
    /// + g e_z) + I (w . lam)(w . qdd)`. The scalar whose `(q, qd)` Hessian the NLP interior
    /// point needs; with second-order dual numbers it costs a fifth of [`Self::dynamics_residual`].
    pub(crate) fn dynamics_dot<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T; NQ],
        qd: &[T; NQ],
        qdd: &[f64; NQ],
        lam: &[f64; NQ],
        forces: &[Option<[f64; 2]>; 2],
    ) -> T {
        let fr = self.frames(q, qd);
        let mut out = T::from(0.0);
        let mut body = |b: Body, m: f64, inertia: f64, com: [f64; 2], wcols: &[usize]| {
            let pk = self.point(&fr, b, com);
            let mut jl = [T::from(0.0); 2];
            let mut acc = [pk.bias_acc[0], pk.bias_acc[1] + GRAVITY_M_S2];
            for i in 0..NQ {
                for r in 0..2 {
                    jl[r] += pk.jac[r][i] * lam[i];
                    acc[r] += pk.jac[r][i] * qdd[i];
                }
            }
            out += (jl[0] * acc[0] + jl[1] * acc[1]) * m;
            let wl: f64 = wcols.iter().map(|&c| lam[c]).sum();
            let wa: f64 = wcols.iter().map(|&c| qdd[c]).sum();
            out += T::from(inertia * wl * wa);
        };
        for (b, m, inertia, com, wcols) in self.bodies() {
            body(b, m, inertia, com, wcols);
        }
        for (leg, f) in forces.iter().enumerate() {
            if let Some(f) = f {
                let jac = self.contact_jacobian(q, leg);
                for i in 0..NQ {
                    out -= (jac[0][i] * f[0] + jac[1][i] * f[1]) * lam[i];
                }
            }
        }
        out
    }

    /// The `(q, qd)`-dependent part of a knot's Lagrangian, lean: `lam^T (M qdd + h - sum_c
    /// J_c^T f_c) + sum_c mu_c^T J_c qd` and the clearance points (hips, knees, feet), from the
    /// lever arms of each body (`J w = [w_x, w_z] + perp(sum_c w_c arm_c)`) instead of full
    /// 2 x 7 point Jacobians: with second-order dual numbers over 14 directions this moves a
    /// fraction of the data [`Self::dynamics_dot`] plus [`Self::points`] and
    /// [`Self::contact_jacobian`] do. `contact_mult[c]` is `Some(mu_c)` for a foot in contact.
    ///
    /// `parts` selects the trunk's and each leg's share of the sum: the trunk's terms depend on
    /// the trunk angle and rate only, and each leg's on those and its own two joints, so the
    /// interior point's Hessian takes each share with second-order duals over just the
    /// directions it depends on. The points of a leg left out stay zero.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn lagrangian_terms<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T; NQ],
        qd: &[T; NQ],
        qdd: &[f64; NQ],
        lam: &[f64; NQ],
        forces: &[Option<[f64; 2]>; 2],
        contact_mult: &[Option<[f64; 2]>; 2],
        parts: LagrangianParts,
    ) -> (T, PointSet<T>) {
        let fr = self.frames(q, qd);
        let zero = T::from(0.0);
        let w2 = |cs: (T, T, T)| cs.2 * cs.2;
        let mut out = zero;
        let mut pts = PointSet {
            hip: [[zero; 2]; 2],
            knee: [[zero; 2]; 2],
            foot: [[zero; 2]; 2],
        };
        // one body: arms (rotated lever vectors) with the cumulative column weights of lam and
        // qdd, their centripetal terms, mass and inertia
        let body = |arms: &[([T; 2], f64, f64, T)], m: f64, inertia: f64, wl: f64, wa: f64| -> T {
            let mut jl = [T::from(lam[0]), T::from(lam[1])];
            let mut acc = [T::from(qdd[0]), T::from(qdd[1] + GRAVITY_M_S2)];
            for &(r, cl, ca, om2) in arms {
                // + cl perp(r), + ca perp(r) - om2 r
                jl[0] += r[1] * cl;
                jl[1] -= r[0] * cl;
                acc[0] += r[1] * ca - om2 * r[0];
                acc[1] -= r[0] * ca + om2 * r[1];
            }
            (jl[0] * acc[0] + jl[1] * acc[1]) * m + T::from(inertia * wl * wa)
        };
        let wt = w2(fr.trunk);
        if parts.trunk {
            let r0 = rot(fr.trunk, self.trunk_com_m);
            out += body(
                &[(r0, lam[2], qdd[2], wt)],
                self.trunk_mass_kg,
                self.trunk_inertia_kg_m2,
                lam[2],
                qdd[2],
            );
        }
        for leg in 0..2 {
            if !parts.legs[leg] {
                continue;
            }
            let (jt, jc) = (3 + 2 * leg, 4 + 2 * leg);
            let (l1, a1) = (lam[2] + lam[jt], qdd[2] + qdd[jt]);
            let (l2, a2) = (l1 + lam[jc], a1 + qdd[jc]);
            let rh = rot(fr.trunk, self.hip_m(leg));
            let wth = w2(fr.thigh[leg]);
            let wc = w2(fr.calf[leg]);
            let r1 = rot(fr.thigh[leg], self.thigh_com_m);
            out += body(
                &[(rh, lam[2], qdd[2], wt), (r1, l1, a1, wth)],
                self.thigh_mass_kg,
                self.thigh_inertia_kg_m2,
                l1,
                a1,
            );
            let rk = rot(fr.thigh[leg], [0.0, -self.thigh_length_m]);
            let r2 = rot(fr.calf[leg], self.calf_com_m);
            out += body(
                &[
                    (rh, lam[2], qdd[2], wt),
                    (rk, l1, a1, wth),
                    (r2, l2, a2, wc),
                ],
                self.calf_mass_kg,
                self.calf_inertia_kg_m2,
                l2,
                a2,
            );
            let rf = rot(fr.calf[leg], [0.0, -self.calf_length_m]);
            let hip = add(fr.base, rh);
            let knee = add(hip, rk);
            pts.hip[leg] = hip;
            pts.knee[leg] = knee;
            pts.foot[leg] = add(knee, rf);
            // J_c w for a weight vector w (f64 or dual): [w0, w1] + perp(w2 rh + (w2 + wjt) rk
            // + (w2 + wjt + wjc) rf), the rolling term -r (w2 + wjt + wjc) on the x-row
            let roll = if self.rolling_feet {
                self.foot_radius_m
            } else {
                0.0
            };
            if let Some(f) = forces[leg] {
                let s = [lam[2], l1, l2];
                let mut jx = T::from(lam[0] - roll * l2);
                let mut jz = T::from(lam[1]);
                for (r, c) in [(rh, s[0]), (rk, s[1]), (rf, s[2])] {
                    jx += r[1] * c;
                    jz -= r[0] * c;
                }
                out -= jx * f[0] + jz * f[1];
            }
            if let Some(mu) = contact_mult[leg] {
                let v1 = qd[2] + qd[jt];
                let v2 = v1 + qd[jc];
                let mut jx = qd[0] - v2 * roll;
                let mut jz = qd[1];
                for (r, c) in [(rh, qd[2]), (rk, v1), (rf, v2)] {
                    jx += r[1] * c;
                    jz -= r[0] * c;
                }
                out += jx * mu[0] + jz * mu[1];
            }
        }
        (out, pts)
    }

    /// World position (x, z) of foot `leg` (0 front, 1 rear): the foot-sphere centre.
    pub fn foot_position<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T; NQ],
        leg: usize,
    ) -> [T; 2] {
        self.foot_kin(q, &[T::from(0.0); NQ], leg).pos
    }

    /// Foot Jacobian `d foot_position / d q` (2 x 7).
    pub fn foot_jacobian<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T; NQ],
        leg: usize,
    ) -> [[T; NQ]; 2] {
        self.foot_kin(q, &[T::from(0.0); NQ], leg).jac
    }

    /// Jacobian of foot `leg`'s contact point: the material point of the foot sphere at its
    /// bottom when [`PlanarModel::rolling_feet`] (the foot Jacobian with `-r` added to the
    /// x-row's pitch, thigh and calf columns: `v = v_centre + omega x (-r e_z)`), the sphere
    /// centre otherwise. Contact forces map to generalized forces through its transpose, and
    /// `J_c qd = 0` is rolling without slipping.
    pub fn contact_jacobian<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T; NQ],
        leg: usize,
    ) -> [[T; NQ]; 2] {
        self.contact_kin(q, &[T::from(0.0); NQ], leg).jac
    }

    /// The contact's position invariant: `(x_centre - r theta_calf, z_centre)` with rolling feet
    /// (`theta_calf` = pitch + thigh + calf, the calf's absolute angle), the sphere centre
    /// otherwise. It stays constant while the foot rolls without slipping; its Jacobian is
    /// [`Self::contact_jacobian`].
    pub fn contact_position<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T; NQ],
        leg: usize,
    ) -> [T; 2] {
        self.contact_kin(q, &[T::from(0.0); NQ], leg).pos
    }

    /// [`Self::foot_kin`] of the contact (see [`Self::contact_jacobian`]); the bias
    /// acceleration is the foot's, since the rolling term of the Jacobian is constant.
    pub(crate) fn contact_kin<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T; NQ],
        qd: &[T; NQ],
        leg: usize,
    ) -> PointKin<T> {
        let mut k = self.foot_kin(q, qd, leg);
        if self.rolling_feet {
            let r = T::from(self.foot_radius_m);
            let (jt, jc) = (3 + 2 * leg, 4 + 2 * leg);
            k.pos[0] -= r * (q[2] + q[jt] + q[jc]);
            for col in [2, jt, jc] {
                k.jac[0][col] -= r;
            }
        }
        k
    }

    /// `Jdot qd` of foot `leg`: its acceleration when `qdd = 0`.
    pub fn foot_bias_acceleration<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T; NQ],
        qd: &[T; NQ],
        leg: usize,
    ) -> [T; 2] {
        self.foot_kin(q, qd, leg).bias_acc
    }

    pub(crate) fn foot_kin<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T; NQ],
        qd: &[T; NQ],
        leg: usize,
    ) -> PointKin<T> {
        let fr = self.frames(q, qd);
        self.point(&fr, Body::Calf(leg), [0.0, -self.calf_length_m])
    }

    /// World positions of hips, knees and feet.
    pub fn points<T: DualNum<Primitive = f64> + Copy>(&self, q: &[T; NQ]) -> PointSet<T> {
        // positions only (no point Jacobians): the chain base -> hip -> knee -> foot
        let fr = self.frames(q, &[T::from(0.0); NQ]);
        let mut out = PointSet {
            hip: [[T::from(0.0); 2]; 2],
            knee: [[T::from(0.0); 2]; 2],
            foot: [[T::from(0.0); 2]; 2],
        };
        for leg in 0..2 {
            let hip = add(fr.base, rot(fr.trunk, self.hip_m(leg)));
            let knee = add(hip, rot(fr.thigh[leg], [0.0, -self.thigh_length_m]));
            out.hip[leg] = hip;
            out.knee[leg] = knee;
            out.foot[leg] = add(knee, rot(fr.calf[leg], [0.0, -self.calf_length_m]));
        }
        out
    }

    /// Inverse-dynamics residual `M a + h - S tau - sum_c J_c^T f_c` (7 entries, N and N m).
    ///
    /// `forces[c]` is `Some([fx, fz])` (world frame, N) for a foot in contact, `None` otherwise.
    pub fn dynamics_residual<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T; NQ],
        qd: &[T; NQ],
        qdd: &[T; NQ],
        tau: &[T; NU],
        forces: &[Option<[T; 2]>; 2],
    ) -> [T; NQ] {
        // per body `m J^T (J qdd + Jdot qd + g e_z) + I w (w . qdd)`, without forming `M`
        // (`rigid_body_terms`' `M qdd + h`, a third of the dual-number work)
        let fr = self.frames(q, qd);
        let mut r = [T::from(0.0); NQ];
        let mut body = |b: Body, m: f64, inertia: f64, com: [f64; 2], wcols: &[usize]| {
            let pk = self.point(&fr, b, com);
            let mut acc = [pk.bias_acc[0], pk.bias_acc[1] + GRAVITY_M_S2];
            for i in 0..NQ {
                for (a, row) in acc.iter_mut().zip(&pk.jac) {
                    *a += row[i] * qdd[i];
                }
            }
            let (ax, az) = (acc[0] * m, acc[1] * m);
            for i in 0..NQ {
                r[i] += pk.jac[0][i] * ax + pk.jac[1][i] * az;
            }
            let mut wa = T::from(0.0);
            for &c in wcols {
                wa += qdd[c];
            }
            let wa = wa * inertia;
            for &c in wcols {
                r[c] += wa;
            }
        };
        for (b, m, inertia, com, wcols) in self.bodies() {
            body(b, m, inertia, com, wcols);
        }
        for j in 0..NU {
            r[3 + j] -= tau[j];
        }
        for (leg, f) in forces.iter().enumerate() {
            if let Some(f) = f {
                let jac = self.contact_jacobian(q, leg);
                for i in 0..NQ {
                    r[i] -= jac[0][i] * f[0] + jac[1][i] * f[1];
                }
            }
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use num_dual::Dual64;

    fn model() -> PlanarModel {
        PlanarModel::a1()
    }

    /// `dynamics_dot` equals `lam^T dynamics_residual` up to the torque term.
    #[test]
    fn dynamics_dot_matches_the_residual() {
        let m = model();
        let q = [0.1, 0.2, 0.3, 1.0, -2.0, 0.9, -1.7];
        let qd = [0.5, -0.3, 1.2, 2.0, -3.0, 1.5, 0.7];
        let qdd = [3.0, -9.0, 20.0, -40.0, 15.0, 7.0, -12.0];
        let lam = [0.3, -1.1, 0.7, 0.2, -0.4, 1.3, 0.9];
        let tau = [0.0; NU];
        let forces = [Some([10.0, 80.0]), Some([-5.0, 60.0])];
        let r = m.dynamics_residual(&q, &qd, &qdd, &tau, &forces);
        let want: f64 = r.iter().zip(&lam).map(|(a, b)| a * b).sum();
        let got: f64 = m.dynamics_dot(&q, &qd, &qdd, &lam, &forces);
        assert_relative_eq!(got, want, max_relative = 1e-12);
    }

    fn sample_q(k: f64) -> [f64; NQ] {
        [
            0.1 * k,
            0.25 + 0.01 * k,
            0.2 - 0.1 * k,
            1.1 + 0.05 * k,
            -2.0 + 0.1 * k,
            0.8 - 0.1 * k,
            -1.5,
        ]
    }

    fn sample_v(k: f64) -> [f64; NQ] {
        [0.5, -0.3 * k, 1.2, -2.0, 3.0 * k, 0.7, -1.1]
    }

    /// Kinetic + potential energy, computed independently of the mass-matrix code path.
    fn energy(m: &PlanarModel, q: &[f64; NQ], v: &[f64; NQ]) -> f64 {
        let rb = m.rigid_body_terms(q, &[0.0; NQ]);
        let mut ke = 0.0;
        for i in 0..NQ {
            for j in 0..NQ {
                ke += 0.5 * v[i] * rb.mass[i][j] * v[j];
            }
        }
        ke + potential(m, q)
    }

    fn potential(m: &PlanarModel, q: &[f64; NQ]) -> f64 {
        let fr = m.frames(q, &[0.0; NQ]);
        let mut pe = m.trunk_mass_kg * m.point(&fr, Body::Trunk, m.trunk_com_m).pos[1];
        for leg in 0..2 {
            pe += m.thigh_mass_kg * m.point(&fr, Body::Thigh(leg), m.thigh_com_m).pos[1];
            pe += m.calf_mass_kg * m.point(&fr, Body::Calf(leg), m.calf_com_m).pos[1];
        }
        pe * GRAVITY_M_S2
    }

    #[test]
    fn foot_matches_closed_form() {
        let m = model();
        let q = sample_q(1.0);
        let p = m.foot_position(&q, FOOT_FRONT);
        let rel = m.foot_in_hip_m(q[3], q[4]);
        // rotate hip + rel by the pitch
        let (s, c) = q[2].sin_cos();
        let local = [m.hip_front_m[0] + rel[0], m.hip_front_m[1] + rel[1]];
        assert_relative_eq!(p[0], q[0] + c * local[0] + s * local[1], epsilon = 1e-12);
        assert_relative_eq!(p[1], q[1] - s * local[0] + c * local[1], epsilon = 1e-12);
    }

    /// The clearance points (positions only) are the hip, knee and foot of the body chain.
    #[test]
    fn points_are_the_body_chain_positions() {
        let m = model();
        for k in [0.3, 1.0, 2.2] {
            let q = sample_q(k);
            let pts = m.points(&q);
            let fr = m.frames(&q, &[0.0; NQ]);
            for leg in 0..2 {
                let hip = m.point(&fr, Body::Thigh(leg), [0.0, 0.0]).pos;
                let knee = m.point(&fr, Body::Calf(leg), [0.0, 0.0]).pos;
                let foot = m.foot_position(&q, leg);
                for i in 0..2 {
                    assert_relative_eq!(pts.hip[leg][i], hip[i], epsilon = 1e-12);
                    assert_relative_eq!(pts.knee[leg][i], knee[i], epsilon = 1e-12);
                    assert_relative_eq!(pts.foot[leg][i], foot[i], epsilon = 1e-12);
                }
            }
        }
    }

    #[test]
    fn foot_jacobian_matches_finite_differences() {
        let m = model();
        for k in 0..4 {
            let q = sample_q(k as f64);
            for leg in 0..2 {
                let jac = m.foot_jacobian(&q, leg);
                for j in 0..NQ {
                    let h = 1e-6;
                    let mut qp = q;
                    let mut qm = q;
                    qp[j] += h;
                    qm[j] -= h;
                    let (pp, pm) = (m.foot_position(&qp, leg), m.foot_position(&qm, leg));
                    for r in 0..2 {
                        assert_relative_eq!(jac[r][j], (pp[r] - pm[r]) / (2.0 * h), epsilon = 1e-8);
                    }
                }
            }
        }
    }

    /// The rolling contact: its Jacobian is the derivative of the contact invariant, the x-row
    /// differs from the sphere centre's by -r on pitch, thigh and calf, and with point feet the
    /// two coincide.
    #[test]
    fn contact_jacobian_is_the_rolling_contact_point() {
        let m = model();
        assert!(m.rolling_feet);
        let r = m.foot_radius_m;
        for k in 0..4 {
            let q = sample_q(k as f64);
            for leg in 0..2 {
                let jac = m.contact_jacobian(&q, leg);
                let foot = m.foot_jacobian(&q, leg);
                for j in 0..NQ {
                    let h = 1e-6;
                    let mut qp = q;
                    let mut qm = q;
                    qp[j] += h;
                    qm[j] -= h;
                    let (pp, pm) = (m.contact_position(&qp, leg), m.contact_position(&qm, leg));
                    for row in 0..2 {
                        assert_relative_eq!(
                            jac[row][j],
                            (pp[row] - pm[row]) / (2.0 * h),
                            epsilon = 1e-8
                        );
                    }
                    let rolls = j == 2 || j == 3 + 2 * leg || j == 4 + 2 * leg;
                    let expected = foot[0][j] - if rolls { r } else { 0.0 };
                    assert_relative_eq!(jac[0][j], expected, epsilon = 1e-12);
                    assert_relative_eq!(jac[1][j], foot[1][j], epsilon = 1e-12);
                }
            }
        }
        let point = PlanarModel {
            rolling_feet: false,
            ..m.clone()
        };
        let q = sample_q(1.0);
        assert_eq!(point.contact_jacobian(&q, 1), point.foot_jacobian(&q, 1));
        assert_eq!(point.contact_position(&q, 1), point.foot_position(&q, 1));
    }

    #[test]
    fn foot_bias_acceleration_is_jdot_qd() {
        let m = model();
        let q = sample_q(2.0);
        let v = sample_v(1.0);
        for leg in 0..2 {
            let b = m.foot_bias_acceleration(&q, &v, leg);
            // d/dt (J(q) v) at fixed v, by finite differences along q + t v
            let h = 1e-6;
            let qp: [f64; NQ] = std::array::from_fn(|i| q[i] + h * v[i]);
            let qm: [f64; NQ] = std::array::from_fn(|i| q[i] - h * v[i]);
            let (jp, jm) = (m.foot_jacobian(&qp, leg), m.foot_jacobian(&qm, leg));
            for r in 0..2 {
                let fd: f64 =
                    (0..NQ).map(|j| (jp[r][j] - jm[r][j]) * v[j]).sum::<f64>() / (2.0 * h);
                assert_relative_eq!(b[r], fd, epsilon = 1e-7);
            }
        }
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite() {
        let m = model();
        let rb = m.rigid_body_terms(&sample_q(1.0), &[0.0; NQ]);
        let mm = nalgebra::SMatrix::<f64, NQ, NQ>::from_fn(|i, j| rb.mass[i][j]);
        assert_relative_eq!(mm, mm.transpose(), epsilon = 1e-14);
        let eig = mm.symmetric_eigen();
        assert!(eig.eigenvalues.min() > 1e-4, "{:?}", eig.eigenvalues);
        // total mass appears in the translational block
        assert_relative_eq!(rb.mass[0][0], m.total_mass_kg(), epsilon = 1e-12);
        assert_relative_eq!(rb.mass[1][1], m.total_mass_kg(), epsilon = 1e-12);
    }

    #[test]
    fn gravity_is_gradient_of_potential() {
        let m = model();
        let q = sample_q(3.0);
        let g = m.rigid_body_terms(&q, &[0.0; NQ]).bias;
        for j in 0..NQ {
            let h = 1e-6;
            let mut qp = q;
            let mut qm = q;
            qp[j] += h;
            qm[j] -= h;
            let fd = (potential(&m, &qp) - potential(&m, &qm)) / (2.0 * h);
            assert_relative_eq!(g[j], fd, epsilon = 1e-6);
        }
    }

    /// Coriolis terms: the unforced equations conserve energy. Check dE/dt = 0 with qdd from the
    /// equations of motion, i.e. qd^T (M qdd + 1/2 Mdot qd + dV/dq) = 0.
    #[test]
    fn unforced_motion_conserves_energy() {
        let m = model();
        for k in 0..3 {
            let q = sample_q(k as f64);
            let v = sample_v(k as f64);
            let rb = m.rigid_body_terms(&q, &v);
            let mm = nalgebra::SMatrix::<f64, NQ, NQ>::from_fn(|i, j| rb.mass[i][j]);
            let h = nalgebra::SVector::<f64, NQ>::from_fn(|i, _| rb.bias[i]);
            let qdd = mm.lu().solve(&(-h)).unwrap();
            // dE/dt by finite differences along the flow
            let dt = 1e-6;
            let qp: [f64; NQ] = std::array::from_fn(|i| q[i] + dt * v[i]);
            let qm: [f64; NQ] = std::array::from_fn(|i| q[i] - dt * v[i]);
            let vp: [f64; NQ] = std::array::from_fn(|i| v[i] + dt * qdd[i]);
            let vm: [f64; NQ] = std::array::from_fn(|i| v[i] - dt * qdd[i]);
            let de = (energy(&m, &qp, &vp) - energy(&m, &qm, &vm)) / (2.0 * dt);
            assert!(de.abs() < 1e-5, "dE/dt = {de}");
        }
    }

    /// The residual, summed body by body, is `M qdd + h - S tau - J^T f` of the mass matrix and
    /// bias forces.
    #[test]
    fn residual_is_mass_matrix_times_acceleration_plus_bias() {
        let m = model();
        let a = [0.3, -1.0, 2.0, 5.0, -3.0, 1.0, 0.5];
        let tau = [10.0, -5.0, 3.0, 8.0];
        let f = [Some([20.0, 60.0]), Some([-5.0, 40.0])];
        for k in 0..3 {
            let (q, v) = (sample_q(k as f64), sample_v(k as f64));
            let rb = m.rigid_body_terms(&q, &v);
            let got = m.dynamics_residual(&q, &v, &a, &tau, &f);
            for i in 0..NQ {
                let mut want = rb.bias[i];
                for j in 0..NQ {
                    want += rb.mass[i][j] * a[j];
                }
                if i >= 3 {
                    want -= tau[i - 3];
                }
                for (leg, fl) in f.iter().enumerate() {
                    let jc = m.contact_jacobian(&q, leg);
                    let fl = fl.unwrap_or([0.0; 2]);
                    want -= jc[0][i] * fl[0] + jc[1][i] * fl[1];
                }
                assert_relative_eq!(got[i], want, epsilon = 1e-10, max_relative = 1e-12);
            }
        }
    }

    #[test]
    fn dual_numbers_match_finite_differences_of_residual() {
        let m = model();
        let q = sample_q(1.0);
        let v = sample_v(2.0);
        let a = [0.3, -1.0, 2.0, 5.0, -3.0, 1.0, 0.5];
        let tau = [10.0, -5.0, 3.0, 8.0];
        let f = [Some([20.0, 60.0]), Some([-5.0, 40.0])];
        for j in 0..NQ {
            let qd: [Dual64; NQ] =
                std::array::from_fn(|i| Dual64::new(q[i], if i == j { 1.0 } else { 0.0 }));
            let lift =
                |x: &[f64; NQ]| -> [Dual64; NQ] { std::array::from_fn(|i| Dual64::from_re(x[i])) };
            let taud: [Dual64; NU] = std::array::from_fn(|i| Dual64::from_re(tau[i]));
            let fd = f.map(|o| o.map(|x| x.map(Dual64::from_re)));
            let r = m.dynamics_residual(&qd, &lift(&v), &lift(&a), &taud, &fd);
            let h = 1e-6;
            let mut qp = q;
            let mut qm = q;
            qp[j] += h;
            qm[j] -= h;
            let rp = m.dynamics_residual(&qp, &v, &a, &tau, &f);
            let rm = m.dynamics_residual(&qm, &v, &a, &tau, &f);
            for i in 0..NQ {
                assert_relative_eq!(
                    r[i].eps,
                    (rp[i] - rm[i]) / (2.0 * h),
                    epsilon = 1e-5,
                    max_relative = 1e-6
                );
                assert_relative_eq!(
                    r[i].re,
                    m.dynamics_residual(&q, &v, &a, &tau, &f)[i],
                    epsilon = 1e-12
                );
            }
        }
    }
}
