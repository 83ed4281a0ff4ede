#!/usr/bin/env python3
"""IPOPT reference for the jump trajectory NLP of `jump-trajopt`.

The jump NLP (planar 5-link A1, three contact phases: double contact, rear foot only, flight)
written in CasADi SX symbolics and solved by IPOPT (exact Hessian, MUMPS) from the same cold
interpolated guess as the Rust optimizer, one jump at a time. Every number of the problem comes
from the JSON that `cargo run --release -p jump-trajopt --example export_problem` prints; see
README.md beside this file for what differs from the Rust transcription.

    python3 reference.py --problem problem.json [--goals 0.6:0.0,0.7:0.1] [--runs N]
                         [--collocation implicit-euler|hermite-simpson] [--json out.json] [--check]
"""

import argparse
import json
import math
import statistics
import sys
import time

import casadi as ca
import numpy as np

NQ = 7
NU = 4
FRONT, REAR = 0, 1
PHASES = ("double-contact", "rear-contact", "flight")
CONTACTS = {"double-contact": (True, True), "rear-contact": (False, True), "flight": (False, False)}


# --------------------------------------------------------------------------------------------
# Planar model (q = [x, z, pitch, thigh_F, calf_F, thigh_R, calf_R])
# --------------------------------------------------------------------------------------------
class PlanarModel:
    """The rigid-body model of `crates/jump-trajopt/src/model/`, in CasADi SX."""

    def __init__(self, p, gravity):
        self.p = p
        self.g = gravity
        q = ca.SX.sym("q", NQ)
        qd = ca.SX.sym("qd", NQ)
        qdd = ca.SX.sym("qdd", NQ)
        tau = ca.SX.sym("tau", NU)
        ff = ca.SX.sym("f_front", 2)
        fr = ca.SX.sym("f_rear", 2)

        pts = self._points(q)
        mass, bias = self._rigid_body(q, qd)
        cpos = [self._contact_position(q, pts, leg) for leg in range(2)]
        cjac = [ca.jacobian(c, q) for c in cpos]
        self.f_mass_bias = ca.Function("mass_bias", [q, qd], [mass, bias])
        self.f_points = ca.Function(
            "points", [q], [ca.horzcat(*[pts[k][leg] for k in ("hip", "knee", "foot") for leg in range(2)])]
        )
        self.f_contact = ca.Function("contact", [q], [cpos[0], cpos[1], cjac[0], cjac[1]])
        s_tau = ca.vertcat(ca.SX.zeros(3), tau)
        base = ca.mtimes(mass, qdd) + bias - s_tau
        self.f_dyn = {
            "double-contact": ca.Function(
                "dyn_dc", [q, qd, qdd, tau, ff, fr],
                [base - ca.mtimes(cjac[0].T, ff) - ca.mtimes(cjac[1].T, fr)],
            ),
            "rear-contact": ca.Function(
                "dyn_rc", [q, qd, qdd, tau, fr], [base - ca.mtimes(cjac[1].T, fr)]
            ),
            "flight": ca.Function("dyn_fl", [q, qd, qdd, tau], [base]),
        }
        # contact velocity J_c(q) qd per foot
        self.f_contact_vel = [
            ca.Function(f"cvel{leg}", [q, qd], [ca.mtimes(cjac[leg], qd)]) for leg in range(2)
        ]
        self.f_hip_knee_foot = ca.Function(
            "hkf", [q], [pts["hip"][0], pts["hip"][1], pts["knee"][0], pts["knee"][1],
                         pts["foot"][0], pts["foot"][1]]
        )

    @staticmethod
    def rot(phi, v):
        """A vector fixed in a body of absolute angle phi, in world (x, z) components."""
        s, c = ca.sin(phi), ca.cos(phi)
        return ca.vertcat(c * v[0] + s * v[1], -s * v[0] + c * v[1])

    def _angles(self, q, leg):
        jt, jc = 3 + 2 * leg, 4 + 2 * leg
        thigh = q[2] + q[jt]
        return thigh, thigh + q[jc]

    def _hip(self, leg):
        return self.p["hip_front_m"] if leg == FRONT else self.p["hip_rear_m"]

    def _points(self, q):
        p = self.p
        base = ca.vertcat(q[0], q[1])
        out = {"hip": [], "knee": [], "foot": []}
        for leg in range(2):
            th, ca_ = self._angles(q, leg)
            hip = base + self.rot(q[2], self._hip(leg))
            knee = hip + self.rot(th, [0.0, -p["thigh_length_m"]])
            foot = knee + self.rot(ca_, [0.0, -p["calf_length_m"]])
            out["hip"].append(hip)
            out["knee"].append(knee)
            out["foot"].append(foot)
        return out

    def _contact_position(self, q, pts, leg):
        """Rolling-foot contact invariant (x_centre - r theta_calf, z_centre), as the Rust model."""
        foot = pts["foot"][leg]
        if not self.p.get("rolling_feet", True):
            return foot
        _, calf = self._angles(q, leg)
        return ca.vertcat(foot[0] - self.p["foot_radius_m"] * calf, foot[1])

    def _bodies(self, q):
        """(COM position, mass, inertia, angular-velocity columns) of the five bodies."""
        p = self.p
        base = ca.vertcat(q[0], q[1])
        out = [(base + self.rot(q[2], p["trunk_com_m"]), p["trunk_mass_kg"],
                p["trunk_inertia_kg_m2"], [2])]
        for leg in range(2):
            jt, jc = 3 + 2 * leg, 4 + 2 * leg
            th, cf = self._angles(q, leg)
            hip = base + self.rot(q[2], self._hip(leg))
            knee = hip + self.rot(th, [0.0, -p["thigh_length_m"]])
            out.append((hip + self.rot(th, p["thigh_com_m"]), p["thigh_mass_kg"],
                        p["thigh_inertia_kg_m2"], [2, jt]))
            out.append((knee + self.rot(cf, p["calf_com_m"]), p["calf_mass_kg"],
                        p["calf_inertia_kg_m2"], [2, jt, jc]))
        return out

    def _rigid_body(self, q, qd):
        """M = sum m J^T J + I w w^T, h = sum m J^T (Jdot qd + g e_z) (planar: no gyroscopic term)."""
        mass = ca.SX.zeros(NQ, NQ)
        bias = ca.SX.zeros(NQ)
        for com, m, inertia, wcols in self._bodies(q):
            jac = ca.jacobian(com, q)
            jdot_qd = ca.mtimes(ca.jacobian(ca.mtimes(jac, qd), q), qd)
            acc = jdot_qd + ca.vertcat(0.0, self.g)
            mass += m * ca.mtimes(jac.T, jac)
            bias += m * ca.mtimes(jac.T, acc)
            w = np.zeros(NQ)
            w[wcols] = 1.0
            mass += inertia * ca.DM(np.outer(w, w))
        return mass, bias

    # plain-float helpers (the same formulas as `PlanarModel::foot_in_hip_m` and
    # `standing_height_m`, used for the boundary poses)
    def foot_in_hip(self, thigh, calf):
        l1, l2 = self.p["thigh_length_m"], self.p["calf_length_m"]
        return (-l1 * math.sin(thigh) - l2 * math.sin(thigh + calf),
                -l1 * math.cos(thigh) - l2 * math.cos(thigh + calf))

    def standing_height(self, thigh, calf):
        return self.p["foot_radius_m"] - self.p["hip_front_m"][1] - self.foot_in_hip(thigh, calf)[1]

    def joint_limits(self, j):
        return self.p["thigh_limits_rad"] if j % 2 == 0 else self.p["calf_limits_rad"]

    def total_mass(self):
        p = self.p
        return p["trunk_mass_kg"] + 2.0 * (p["thigh_mass_kg"] + p["calf_mass_kg"])


# --------------------------------------------------------------------------------------------
# Model check against the Rust values exported by export_problem
# --------------------------------------------------------------------------------------------
def check_model(model, prob):
    worst = 0.0

    def cmp(name, got, want):
        nonlocal worst
        got = np.asarray(got, dtype=float).ravel()
        want = np.asarray(want, dtype=float).ravel()
        assert got.shape == want.shape, (name, got.shape, want.shape)
        err = np.max(np.abs(got - want) / (1.0 + np.abs(want)))
        worst = max(worst, err)
        status = "ok" if err <= 1e-9 else "FAIL"
        print(f"  {name:28s} max rel err {err:.2e} {status}")
        assert err <= 1e-9, f"{name}: {err:.3e} > 1e-9"

    for i, c in enumerate(prob["checks"]):
        print(f"check state {i + 1}")
        q, qd, qdd, tau = (np.array(c[k]) for k in ("q", "qd", "qdd", "tau"))
        ff, fr = np.array(c["forces"][0]), np.array(c["forces"][1])
        m, h = model.f_mass_bias(q, qd)
        cmp("mass matrix", m.full(), c["mass"])
        cmp("bias h(q, qd)", h.full(), c["bias"])
        pos0, pos1, j0, j1 = model.f_contact(q)
        cmp("contact position", np.hstack([pos0.full().ravel(), pos1.full().ravel()]),
            c["contact_position"])
        cmp("contact jacobian", np.vstack([j0.full(), j1.full()]),
            np.vstack([np.array(c["contact_jacobian"][0]), np.array(c["contact_jacobian"][1])]))
        hf, hr, kf, kr, pf, pr = (v.full().ravel() for v in model.f_hip_knee_foot(q))
        cmp("hips", [hf, hr], c["hip"])
        cmp("knees", [kf, kr], c["knee"])
        cmp("feet", [pf, pr], c["foot"])
        cmp("foot position", [pf, pr], c["foot_position"])
        cmp("residual double contact", model.f_dyn["double-contact"](q, qd, qdd, tau, ff, fr).full(),
            c["residual_double"])
        cmp("residual rear contact", model.f_dyn["rear-contact"](q, qd, qdd, tau, fr).full(),
            c["residual_rear"])
        cmp("residual flight", model.f_dyn["flight"](q, qd, qdd, tau).full(), c["residual_flight"])
    s = prob["settings"]
    print("boundary poses")
    cmp("initial standing height", model.standing_height(*s["initial_joints_rad"]),
        prob["initial_standing_height_m"])
    cmp("landing standing height", model.standing_height(*s["landing_joints_rad"]),
        prob["landing_standing_height_m"])
    cmp("landing foot in hip", model.foot_in_hip(*s["landing_joints_rad"]),
        prob["landing_foot_in_hip_m"])
    cmp("total mass", model.total_mass(), prob["total_mass_kg"])
    return worst


# --------------------------------------------------------------------------------------------
# Transcription
# --------------------------------------------------------------------------------------------
class Jump:
    """The NLP of one goal: variables, rows, bounds, cold guess, and the IPOPT solver."""

    def __init__(self, model, prob, goal, collocation):
        self.model = model
        self.s = s = prob["settings"]
        self.motor = prob["motor"]
        self.goal = goal
        self.collocation = collocation
        p = model.p
        dt = s["dt_s"]
        self.dt = dt
        ph = s["phases"]
        steps = [round(ph["double_contact_s"] / dt), round(ph["rear_contact_s"] / dt),
                 round(ph["flight_s"] / dt)]
        self.steps = steps
        t0, c0 = s["initial_joints_rad"]
        t1, c1 = s["landing_joints_rad"]
        z_init = model.standing_height(t0, c0)
        z_land = model.standing_height(t1, c1)
        self.q_init = [0.0, z_init, 0.0, t0, c0, t0, c0]
        self.q_final = [goal[0], goal[1] + z_land, 0.0, t1, c1, t1, c1]
        rear_land_x = goal[0] + p["hip_rear_m"][0] + model.foot_in_hip(t1, c1)[0]
        self.edge = rear_land_x - s["platform_margin_m"]
        front_foot_x0 = p["hip_front_m"][0] + model.foot_in_hip(t0, c0)[0]
        if goal[1] > 0.0 and self.edge <= front_foot_x0 + p["foot_radius_m"]:
            raise ValueError(f"goal {goal}: platform edge behind the initial front foot")
        self.liftoff = [steps[0] * dt, (steps[0] + steps[1]) * dt]
        self.touchdown = sum(steps) * dt
        self._knots()
        self._build()

    # knots -------------------------------------------------------------------------------
    def _knots(self):
        """Knot list: dicts with phase, t, mid, contacts, has_dyn (dynamics/torque at the knot),
        weight (torque-cost quadrature, s), liftoff flags (last knot of a foot's contact)."""
        dt, steps = self.dt, self.steps
        knots = []
        if self.collocation == "implicit-euler":
            # one grid 0..N; the interval (k-1, k] belongs to the phase of t_{k-1}; knot k >= 1
            # carries that interval's torque, forces and dynamics row (backward Euler)
            n = sum(steps)
            bounds = np.cumsum(steps)
            for k in range(n + 1):
                if k == 0:
                    phase = PHASES[0]
                else:
                    phase = PHASES[int(np.searchsorted(bounds, k - 1, side="right"))]
                knots.append(dict(phase=phase, t=k * dt, mid=False, has_dyn=k > 0,
                                  contacts=CONTACTS[phase] if k > 0 else (False, False),
                                  weight=dt if k > 0 else 0.0, first_of_phase=False))
        else:
            # as the Rust transcription: N_p + 1 knots per phase (switch instants duplicated),
            # a midpoint knot inside every interval
            t_start = 0.0
            for pi, phase in enumerate(PHASES):
                for i in range(steps[pi] + 1):
                    for sub in ((0, 1) if i < steps[pi] else (0,)):
                        mid = sub == 1
                        end = i == 0 or i == steps[pi]
                        w = 4 * dt / 6 if mid else (dt / 6 if end else dt / 3)
                        knots.append(dict(phase=phase, t=t_start + (i + 0.5 * mid) * dt, mid=mid,
                                          has_dyn=True, contacts=CONTACTS[phase], weight=w,
                                          first_of_phase=(i == 0 and not mid), grid_index=i))
                t_start += steps[pi] * dt
        for k, kn in enumerate(knots):
            nxt = knots[k + 1]["contacts"] if k + 1 < len(knots) else (False, False)
            kn["liftoff"] = tuple(kn["contacts"][leg] and not nxt[leg] for leg in range(2))
        self.knots = knots

    # NLP ---------------------------------------------------------------------------------
    def _build(self):
        model, s, p = self.model, self.s, self.model.p
        hs = self.collocation == "hermite-simpson"
        xs, lbx, ubx = [], [], []
        g, lbg, ubg = [], [], []
        inf = math.inf

        def var(name, n, lo, up):
            v = ca.SX.sym(name, n)
            xs.append(v)
            lbx.extend(lo if isinstance(lo, (list, tuple)) else [lo] * n)
            ubx.extend(up if isinstance(up, (list, tuple)) else [up] * n)
            return v

        kinds = []

        def row(expr, lo, up, kind):
            g.append(expr)
            n = expr.shape[0]
            kinds.extend([kind] * n)
            lbg.extend([lo] * n)
            ubg.extend([up] * n)

        pitch = math.radians(s["pitch_bound_deg"]) if s["pitch_bound_deg"] is not None else inf
        speed = p["joint_speed_limit_rad_s"] if s["speed_limit"] else inf
        tmax = p["joint_torque_limit_nm"]
        fmin = s["min_normal_force"]
        q_lo = [-inf, -inf, -pitch] + [model.joint_limits(j)[0] for j in range(NU)]
        q_up = [inf, inf, pitch] + [model.joint_limits(j)[1] for j in range(NU)]
        v_lo = [-inf] * 3 + [-speed] * NU
        v_up = [inf] * 3 + [speed] * NU
        last = len(self.knots) - 1
        kv = []  # per knot: dict of symbols
        # Hermite-Simpson: the first knot of the rear-contact and flight phases is a copy of the
        # previous knot (q, qd, tau linked by equality rows). Its bounds, contact-velocity, voltage
        # and duplicated clearance rows are implied by the original's and left out: IPOPT's KKT
        # matrix is singular with them (the Rust transcription keeps them; same feasible set).
        for kn in self.knots:
            kn["copy"] = hs and kn["first_of_phase"] and kn["phase"] != PHASES[0]
        free_q, free_v = [-inf] * NQ, [inf] * NQ
        for k, kn in enumerate(self.knots):
            d = {}
            if kn["copy"]:
                d["q"] = var(f"q{k}", NQ, free_q, free_v)
                d["qd"] = var(f"qd{k}", NQ, free_q, free_v)
            elif k == 0:
                d["q"] = var(f"q{k}", NQ, list(self.q_init), list(self.q_init))
                d["qd"] = var(f"qd{k}", NQ, 0.0, 0.0)
            elif k == last:
                d["q"] = var(f"q{k}", NQ, list(self.q_final), list(self.q_final))
                d["qd"] = var(f"qd{k}", NQ, v_lo, v_up)
            else:
                d["q"] = var(f"q{k}", NQ, q_lo, q_up)
                d["qd"] = var(f"qd{k}", NQ, v_lo, v_up)
            if hs:
                d["qdd"] = var(f"qdd{k}", NQ, -inf, inf)
            if kn["has_dyn"]:
                d["tau"] = var(f"tau{k}", NU, -inf, inf) if kn["copy"] else var(
                    f"tau{k}", NU, -tmax, tmax)
                d["f"] = [None, None]
                for leg in range(2):
                    if kn["contacts"][leg]:
                        if kn["liftoff"][leg]:
                            lo = 0.0
                        elif kn["phase"] == "double-contact":
                            lo = fmin["double_front_n"] if leg == FRONT else fmin["double_rear_n"]
                        else:
                            lo = fmin["rear_only_n"]
                        d["f"][leg] = var(f"f{leg}_{k}", 2, [-inf, lo], [inf, inf])
            kv.append(d)
        self.kv = kv

        dt = self.dt
        mu = s["friction_coefficient"]
        alpha, beta, vbat = (self.motor[k] for k in ("alpha_v_per_nm", "beta_v_s_per_rad",
                                                     "battery_voltage_v"))
        for k, kn in enumerate(self.knots):
            d = kv[k]
            q, qd = d["q"], d["qd"]
            if kn["has_dyn"]:
                # dynamics M qdd + h - S tau - J^T f = 0
                if hs:
                    qdd = d["qdd"]
                else:
                    qdd = (qd - kv[k - 1]["qd"]) / dt
                    row(q - kv[k - 1]["q"] - dt * qd, 0.0, 0.0, "integration")  # implicit Euler, positions
                f = d["f"]
                if kn["phase"] == "double-contact":
                    r = model.f_dyn[kn["phase"]](q, qd, qdd, d["tau"], f[0], f[1])
                elif kn["phase"] == "rear-contact":
                    r = model.f_dyn[kn["phase"]](q, qd, qdd, d["tau"], f[1])
                else:
                    r = model.f_dyn[kn["phase"]](q, qd, qdd, d["tau"])
                row(r, 0.0, 0.0, "dynamics")
                # contact: velocity level J_c(q) qd = 0
                for leg in range(2):
                    if kn["contacts"][leg] and k > 0 and not kn["copy"]:
                        row(model.f_contact_vel[leg](q, qd), 0.0, 0.0, "contact")
                # friction cone |f_x| <= mu f_z
                for leg in range(2):
                    if f[leg] is not None:
                        row(f[leg][0] - mu * f[leg][1], -inf, 0.0, "friction")
                        row(-f[leg][0] - mu * f[leg][1], -inf, 0.0, "friction")
                # motor voltage per motor (two motors per planar joint share its torque)
                if s["voltage_limit"] and not kn["copy"]:
                    row(0.5 * alpha * d["tau"] + beta * qd[3:], -vbat, vbat, "voltage")
            # clearance (not at the fixed first knot)
            if k > 0:
                hf, hr, kf, kr, pf, pr = model.f_hip_knee_foot(q)
                pts = [] if kn["copy"] else [
                    (hf, s["hip_clearance_m"]), (hr, s["hip_clearance_m"]),
                    (kf, s["knee_clearance_m"]), (kr, s["knee_clearance_m"])]
                # (the Rust rows leave out the front foot in the first rear-contact interval, i == 0)
                first_rear = hs and kn["phase"] == "rear-contact" and kn["grid_index"] == 0
                for leg, foot in ((FRONT, pf), (REAR, pr)):
                    # a copy keeps only the rows its original lacks (the foot that lifts off)
                    dup = kn["copy"] and not self.knots[k - 1]["contacts"][leg]
                    if not kn["contacts"][leg] and k != last and not first_rear and not dup:
                        ramp = s["swing_foot_rise_m_s"] * max(
                            min(kn["t"] - self.liftoff[leg], self.touchdown - kn["t"]), 0.0)
                        pts.append((foot, p["foot_radius_m"] + min(s["foot_clearance_m"], ramp)
                                    - s["swing_foot_tolerance_m"]))
                for pt, hmin in pts:
                    height = pt[1] - hmin
                    if self.goal[1] > 0.0:
                        step = 0.5 * ca.tanh((pt[0] - self.edge) / s["platform_edge_width_m"]) + 0.5
                        height = height - step * self.goal[1]
                    row(height, 0.0, inf, "clearance")
        # integration between knots
        if hs:
            kn = self.knots
            h = dt
            for k in range(len(kn) - 1):
                if kn[k]["mid"]:
                    continue
                if kn[k + 1]["mid"]:
                    a0, am, a1 = kv[k], kv[k + 1], kv[k + 2]
                    for pos, vel in (("q", "qd"), ("qd", "qdd")):
                        row(am[pos] - 0.5 * (a0[pos] + a1[pos]) - h / 8 * (a0[vel] - a1[vel]),
                            0.0, 0.0, "integration")
                        row(a1[pos] - a0[pos] - h / 6 * (a0[vel] + 4 * am[vel] + a1[vel]),
                            0.0, 0.0, "integration")
                else:
                    # phase switch: two copies of one instant
                    for name in ("q", "qd", "tau"):
                        row(kv[k + 1][name] - kv[k][name], 0.0, 0.0, "switch link")
        # cost: torque energy + terminal rates (+ joint accelerations if weighted)
        w = s["weights"]
        cost = 0
        for k, kn in enumerate(self.knots):
            d = kv[k]
            if kn["has_dyn"]:
                cost += w["torque_sq"] * kn["weight"] * ca.sumsqr(d["tau"])
                if w["joint_accel_sq"] > 0.0:
                    acc = d["qdd"][3:] if hs else (d["qd"][3:] - kv[k - 1]["qd"][3:]) / dt
                    cost += w["joint_accel_sq"] * kn["weight"] * ca.sumsqr(acc)
        cost += w["terminal_rate_sq"] * ca.sumsqr(kv[-1]["qd"][2:])
        self.x = ca.vertcat(*xs)
        self.g = ca.vertcat(*g)
        self.f = cost
        self.lbx, self.ubx = np.array(lbx), np.array(ubx)
        self.lbg, self.ubg = np.array(lbg), np.array(ubg)
        self.row_kinds = kinds

    # cold guess (Transcription::cold_guess in transcription/mod.rs, restated) -------------
    def cold_guess(self):
        s, g = self.s, self.model.g
        mg = self.model.total_mass() * g
        ph = s["phases"]
        t_dc, t_rc, t_fl = ph["double_contact_s"], ph["rear_contact_s"], ph["flight_s"]
        qi, qf = np.array(self.q_init), np.array(self.q_final)
        q_to = qi.copy()
        q_to[1] += 0.03
        q_to[3:] = 0.5 * (qi[3:] + qf[3:])
        vx = (qf[0] - q_to[0]) / t_fl
        vz = (qf[1] - q_to[1] + 0.5 * g * t_fl * t_fl) / t_fl
        vals = []
        for kn, d in zip(self.knots, self.kv):
            q, v, a = qi.copy(), np.zeros(NQ), np.zeros(NQ)
            if kn["phase"] == "rear-contact":
                sc = (kn["t"] - t_dc) / t_rc
                q = qi + sc * (q_to - qi)
                v = (q_to - qi) / t_rc
                v[0] = max(v[0], 0.0)
            elif kn["phase"] == "flight":
                t = kn["t"] - t_dc - t_rc
                sc = t / t_fl
                q[2:] = q_to[2:] + sc * (qf[2:] - q_to[2:])
                v[2:] = (qf[2:] - q_to[2:]) / t_fl
                q[0] = q_to[0] + vx * t
                q[1] = q_to[1] + vz * t - 0.5 * g * t * t
                v[0] = vx
                v[1] = vz - g * t
                a[1] = -g
            vals += [q, v]
            if "qdd" in d:
                vals.append(a)
            if kn["has_dyn"]:
                vals.append(np.zeros(NU))
                nc = sum(kn["contacts"])
                for leg in range(2):
                    if d["f"][leg] is not None:
                        vals.append(np.array([0.0, mg / nc]))
        x0 = np.concatenate(vals)
        assert x0.shape[0] == self.x.shape[0]
        return np.clip(x0, self.lbx, self.ubx)

    def pack_rust(self, sol):
        """The decision vector of a Rust `Solution` (Hermite-Simpson: the same knots)."""
        assert self.collocation == "hermite-simpson"
        assert len(sol["knots"]) == len(self.knots), "knot counts differ"
        vals = []
        for kn, d, rk in zip(self.knots, self.kv, sol["knots"]):
            assert rk["phase"] == kn["phase"] and rk["midpoint"] == kn["mid"]
            assert abs(rk["t_s"] - kn["t"]) < 1e-9
            vals += [rk["q"], rk["qd"], rk["qdd"], rk["tau_nm"]]
            for leg in range(2):
                if d["f"][leg] is not None:
                    vals.append(rk["force_n"][leg])
        return np.concatenate([np.asarray(v, dtype=float) for v in vals])

    def solver(self, tol, max_iter, extra=()):
        opts = {
            "print_time": False,
            "record_time": True,  # t_wall_total in stats() without the printed table
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.tol": tol,
            "ipopt.max_iter": max_iter,
            "ipopt.hessian_approximation": "exact",
            "ipopt.linear_solver": "mumps",
        }
        for item in extra:
            key, value = item.split("=", 1)
            try:
                value = int(value)
            except ValueError:
                try:
                    value = float(value)
                except ValueError:
                    pass
            opts["ipopt." + key] = value
        return ca.nlpsol("jump", "ipopt", {"x": self.x, "f": self.f, "g": self.g}, opts)

    def violation(self, x, gval, parts=False):
        """Max-norm of the constraint and bound violation (with `parts`: rows, bounds apart)."""
        vg = np.maximum(np.maximum(self.lbg - gval, gval - self.ubg), 0.0)
        vx = np.maximum(np.maximum(self.lbx - x, x - self.ubx), 0.0)
        rows, bounds = float(vg.max(initial=0.0)), float(vx.max(initial=0.0))
        if parts == "worst":
            return self.row_kinds[int(np.argmax(vg))] if rows > bounds else "bound"
        return (rows, bounds) if parts else max(rows, bounds)


# --------------------------------------------------------------------------------------------
def parse_goals(text, prob):
    if not text:
        return [(g["x_m"], g["z_m"]) for g in prob["goals"]]
    out = []
    for item in text.split(","):
        x, z = item.split(":")
        out.append((float(x), float(z)))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--problem", required=True, help="JSON printed by the export_problem example")
    ap.add_argument("--goals", help="x:z,x:z,... (default: the 13 library goals)")
    ap.add_argument("--runs", type=int, default=1, help="solve every goal this many times")
    ap.add_argument("--collocation", choices=["implicit-euler", "hermite-simpson"],
                    default="implicit-euler")
    ap.add_argument("--tol", type=float, default=1e-8, help="IPOPT tol")
    ap.add_argument("--max-iter", type=int, default=3000)
    ap.add_argument("--ipopt", action="append", default=[], metavar="KEY=VALUE",
                    help="extra IPOPT option (repeatable), e.g. mu_strategy=adaptive")
    ap.add_argument("--json", help="write the per-jump results here")
    ap.add_argument("--rust-solutions", action="store_true",
                    help="evaluate this NLP (Hermite-Simpson) at the Rust optima exported with "
                         "export_problem --solve x:z, then solve it with IPOPT from them")
    ap.add_argument("--check", action="store_true",
                    help="check the CasADi model against the Rust values and exit")
    args = ap.parse_args()

    with open(args.problem) as fh:
        prob = json.load(fh)
    s = prob["settings"]
    # the reference's problem: default settings without the battery-power row and torque-rate rows
    s["power_limit"] = False
    s["torque_rate_limit_nm_per_s"] = None
    for key in ("liftoff_unload_n_per_s",):
        assert s[key] is None, f"{key} is set; the reference does not model it"
    assert not s["pin_liftoff"], "pin_liftoff is set; the reference does not model it"
    model = PlanarModel(prob["model"], prob["gravity_m_s2"])
    if args.check:
        worst = check_model(model, prob)
        # the transcription evaluates at the cold guess (finite, inside the bounds)
        jump = Jump(model, prob, (0.6, 0.2), args.collocation)
        x0 = jump.cold_guess()
        gfun = ca.Function("g", [jump.x], [jump.g])
        g0 = gfun(x0).full().ravel()
        assert np.all(np.isfinite(g0))
        print(f"transcription ({args.collocation}, goal 0.6:0.2): {jump.x.shape[0]} variables, "
              f"{jump.g.shape[0]} rows, cold-guess violation {jump.violation(x0, g0):.3e}")
        print(f"check passed (worst relative error {worst:.2e} <= 1e-9)")
        return 0

    if args.rust_solutions:
        return compare_rust(model, prob, args)

    goals = parse_goals(args.goals, prob)
    print(f"casadi {ca.__version__}, {args.collocation}, tol {args.tol:g}, {len(goals)} goals, "
          f"{args.runs} run(s)" + (f", IPOPT {' '.join(args.ipopt)}" if args.ipopt else ""),
          flush=True)
    built = {}
    results = []
    for run in range(args.runs):
        run_rows = []
        for goal in goals:
            if goal not in built:
                tb = time.perf_counter()
                jump = Jump(model, prob, goal, args.collocation)
                solver = jump.solver(args.tol, args.max_iter, args.ipopt)
                built[goal] = (jump, solver, time.perf_counter() - tb)
            jump, solver, build_s = built[goal]
            x0 = jump.cold_guess()
            t0 = time.perf_counter()
            sol = solver(x0=x0, lbx=jump.lbx, ubx=jump.ubx, lbg=jump.lbg, ubg=jump.ubg)
            wall = time.perf_counter() - t0
            st = solver.stats()
            x = sol["x"].full().ravel()
            gval = sol["g"].full().ravel()
            r = dict(run=run + 1, x_m=goal[0], z_m=goal[1], status=st["return_status"],
                     success=bool(st["success"]), iterations=int(st["iter_count"]),
                     wall_s=wall, ipopt_t_wall_total_s=float(st["t_wall_total"]),
                     violation=jump.violation(x, gval),
                     violation_rows=jump.violation(x, gval, True)[0],
                     violation_bounds=jump.violation(x, gval, True)[1],
                     worst=jump.violation(x, gval, "worst"), cost=float(sol["f"]),
                     n_variables=int(jump.x.shape[0]), n_rows=int(jump.g.shape[0]),
                     build_s=build_s)
            run_rows.append(r)
            results.append(r)
            print(f"run {r['run']} goal ({goal[0]:.1f}, {goal[1]:.1f}): {r['status']:24s} "
                  f"{r['iterations']:4d} it  wall {wall:7.3f} s  ipopt {r['ipopt_t_wall_total_s']:7.3f} s  "
                  f"viol {r['violation']:.2e} ({r['worst']})  "
                  f"cost {r['cost']:.4f}", flush=True)
        print(summary(run_rows, f"run {run + 1}"), flush=True)
    if args.runs > 1:
        print(summary(results, "all runs"))
    if args.json:
        meta = dict(casadi=ca.__version__, collocation=args.collocation, tol=args.tol,
                    ipopt_options=args.ipopt,
                    runs=args.runs, goals=goals)
        with open(args.json, "w") as fh:
            json.dump(dict(meta=meta, results=results), fh, indent=1)
    return 0


def compare_rust(model, prob, args):
    """Our optimum in this NLP: its violation and cost, and where IPOPT goes from it."""
    sols = prob.get("rust_solutions") or []
    assert sols, "no rust_solutions in the problem file (export_problem --solve x:z)"
    for sol in sols:
        goal = (sol["goal"]["x_m"], sol["goal"]["z_m"])
        jump = Jump(model, prob, goal, "hermite-simpson")
        x = jump.pack_rust(sol)
        gval = ca.Function("g", [jump.x], [jump.g])(x).full().ravel()
        cost = float(ca.Function("f", [jump.x], [jump.f])(x))
        rows, bounds = jump.violation(x, gval, True)
        print(f"goal ({goal[0]:.1f}, {goal[1]:.1f}) rust {sol['status']}: cost {sol['stats']['cost']:.4f}, "
              f"violation {sol['stats']['violation_inf']:.2e} | in this NLP: cost {cost:.4f}, "
              f"violation rows {rows:.2e}, bounds {bounds:.2e}")
        solver = jump.solver(args.tol, args.max_iter, args.ipopt)
        t0 = time.perf_counter()
        res = solver(x0=x, lbx=jump.lbx, ubx=jump.ubx, lbg=jump.lbg, ubg=jump.ubg)
        wall = time.perf_counter() - t0
        st = solver.stats()
        xs = res["x"].full().ravel()
        print(f"  IPOPT from it: {st['return_status']}, {st['iter_count']} it, {wall:.3f} s, "
              f"cost {float(res['f']):.4f}, violation {jump.violation(xs, res['g'].full().ravel()):.2e}, "
              f"max |x - x_rust| {np.max(np.abs(xs - x)):.2e}")
    return 0


def summary(rows, label):
    walls = [r["wall_s"] for r in rows]
    its = [r["iterations"] for r in rows]
    per_run = {}
    for r in rows:
        per_run[r["run"]] = per_run.get(r["run"], 0.0) + r["wall_s"]
    total = statistics.median(per_run.values())
    conv = sum(r["success"] for r in rows)
    n_goals = len({(r["x_m"], r["z_m"]) for r in rows})
    runs = len(per_run)
    conv_txt = f"{conv}/{len(rows)}" if runs > 1 else f"{conv}/{n_goals}"
    return (f"{label}: median solve {statistics.median(walls):.3f} s wall, all {n_goals} "
            f"{total:.2f} s, median {statistics.median(its):g} iterations, converged {conv_txt}"
            + (f" (range {min(walls):.3f}-{max(walls):.3f} s, {min(its)}-{max(its)} it)"))


if __name__ == "__main__":
    sys.exit(main())
