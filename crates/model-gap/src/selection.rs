//! Which windows of a long log are compared when it holds more than
//! [`crate::compare::CompareSettings::max_windows`].
//!
//! The selection depends only on the windows' **contents**, never on where they sit in the log,
//! so it neither aliases with a periodic motion (a regular subsample of a hop log can miss every
//! push-off) nor changes when several logs are joined in another order:
//!
//! 1. **Rare, high-excitation windows first.** Every window gets five excitation measures from
//!    the log alone ([`Excitation`]): peak motor voltage demand `max_j |alpha tau_j + beta qd_j|`
//!    (where a battery-voltage limit binds), peak electrical battery power (where a power limit
//!    binds), peak commanded mechanical power, the largest change of the trunk's velocity between
//!    two rows (impacts, touch-downs) and the closest approach of a joint to its URDF limit. A
//!    share of the budget (`rare_window_share`) takes the top windows of each measure in turn
//!    (round-robin, the next best not yet chosen).
//! 2. **The rest is spread over the excitation distribution**, not over time: the remaining
//!    windows are ordered by their mean rank over the five measures and taken at evenly spaced
//!    ranks, so quiet and busy windows are both represented in proportion.
//!
//! Ties are broken by a digest of the window's rows (not its time stamps or index). The chosen
//! windows are returned in log order.

use a1_model::{JointId, NUM_JOINTS, Robot};
use motor_limits::{MotorModel, MotorParams};

use crate::log::Sample;

/// Number of excitation measures.
pub const NUM_MEASURES: usize = 5;

/// The excitation measures of one window (all from the log; larger = more excited).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Excitation {
    /// Peak motor voltage demand `max_j |alpha tau_j + beta qd_j|` (V), A1 motor constants.
    pub peak_voltage_v: f64,
    /// Peak electrical battery power `sum_j P_j(tau_j, qd_j)` (W).
    pub peak_battery_power_w: f64,
    /// Peak commanded mechanical power `sum_j |tau_j qd_j|` (W).
    pub peak_mech_power_w: f64,
    /// Largest change of the trunk's linear velocity between two rows (m/s).
    pub peak_impact_m_s: f64,
    /// Closest approach of any joint to its URDF limit, negated (rad; 0 = at the limit).
    pub limit_proximity_rad: f64,
}

impl Excitation {
    /// The measures as an array, in the order of the fields.
    pub fn measures(&self) -> [f64; NUM_MEASURES] {
        [
            self.peak_voltage_v,
            self.peak_battery_power_w,
            self.peak_mech_power_w,
            self.peak_impact_m_s,
            self.limit_proximity_rad,
        ]
    }
}

/// The excitation of the window of rows `k0..=k0 + steps` (clamped to the log).
pub fn excitation(
    samples: &[Sample],
    k0: usize,
    steps: usize,
    robot: &Robot,
    motor: &MotorParams,
) -> Excitation {
    let motor = MotorModel::new(*motor).ok();
    let end = (k0 + steps + 1).min(samples.len());
    let rows = &samples[k0.min(end)..end];
    let mut e = Excitation {
        peak_voltage_v: 0.0,
        peak_battery_power_w: f64::NEG_INFINITY,
        peak_mech_power_w: 0.0,
        peak_impact_m_s: 0.0,
        limit_proximity_rad: f64::NEG_INFINITY,
    };
    for (i, s) in rows.iter().enumerate() {
        let mut battery_w = 0.0;
        let mut mech_w = 0.0;
        for j in 0..NUM_JOINTS {
            let (t, w) = (s.tau_cmd_nm[j], s.qd_rad_s[j]);
            mech_w += (t * w).abs();
            if let Some(m) = &motor {
                e.peak_voltage_v = e.peak_voltage_v.max(m.voltage_v(t, w).abs());
                battery_w += m.power_w(t, w);
            }
            let info = robot.joint(JointId::ALL[j]);
            let margin = (s.q_rad[j] - info.lower_rad).min(info.upper_rad - s.q_rad[j]);
            e.limit_proximity_rad = e.limit_proximity_rad.max(-margin);
        }
        e.peak_battery_power_w = e.peak_battery_power_w.max(battery_w);
        e.peak_mech_power_w = e.peak_mech_power_w.max(mech_w);
        if i > 0 {
            let p = &rows[i - 1];
            let dv: f64 = (0..3)
                .map(|c| (s.base_lin_vel_m_s[c] - p.base_lin_vel_m_s[c]).powi(2))
                .sum::<f64>()
                .sqrt();
            e.peak_impact_m_s = e.peak_impact_m_s.max(dv);
        }
    }
    if !e.peak_battery_power_w.is_finite() {
        e.peak_battery_power_w = 0.0;
    }
    if !e.limit_proximity_rad.is_finite() {
        e.limit_proximity_rad = 0.0;
    }
    e
}

/// A digest of the window's rows (joint data and base state, not time), for tie-breaking that
/// does not depend on the window's position in the log (FNV-1a over the values' bits).
pub fn content_digest(samples: &[Sample], k0: usize, steps: usize) -> u64 {
    let end = (k0 + steps + 1).min(samples.len());
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for s in &samples[k0.min(end)..end] {
        s.q_rad.iter().for_each(|&x| eat(x));
        s.qd_rad_s.iter().for_each(|&x| eat(x));
        s.tau_cmd_nm.iter().for_each(|&x| eat(x));
        s.base_pos_m.iter().for_each(|&x| eat(x));
        s.base_lin_vel_m_s.iter().for_each(|&x| eat(x));
    }
    h
}

/// Indices (into `excitations`, ascending) of at most `budget` windows: the top of each measure
/// round-robin for `round(rare_share x budget)` picks, the rest at evenly spaced ranks of the
/// mean rank over the measures. `digests` break ties. Returns every index if `budget` covers
/// them all.
///
/// # Panics
/// If `digests` and `excitations` differ in length (an internal invariant).
pub fn select(
    excitations: &[Excitation],
    digests: &[u64],
    budget: usize,
    rare_share: f64,
) -> Vec<usize> {
    assert_eq!(excitations.len(), digests.len());
    let n = excitations.len();
    if budget >= n {
        return (0..n).collect();
    }
    // Ranks per measure: 0 = most excited; ties by digest, then index (only for identical
    // rows, where the choice cannot matter).
    let mut per_measure: Vec<Vec<usize>> = Vec::with_capacity(NUM_MEASURES);
    let mut mean_rank = vec![0.0; n];
    for m in 0..NUM_MEASURES {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| {
            let (xa, xb) = (excitations[a].measures()[m], excitations[b].measures()[m]);
            xb.total_cmp(&xa)
                .then(digests[a].cmp(&digests[b]))
                .then(a.cmp(&b))
        });
        for (r, &i) in order.iter().enumerate() {
            mean_rank[i] += r as f64 / NUM_MEASURES as f64;
        }
        per_measure.push(order);
    }
    let mut chosen = vec![false; n];
    let rare = ((rare_share.clamp(0.0, 1.0) * budget as f64).round() as usize).min(budget);
    let mut cursor = [0usize; NUM_MEASURES];
    let mut picked = 0;
    'rare: while picked < rare {
        for m in 0..NUM_MEASURES {
            if picked >= rare {
                break 'rare;
            }
            while cursor[m] < n && chosen[per_measure[m][cursor[m]]] {
                cursor[m] += 1;
            }
            if cursor[m] < n {
                chosen[per_measure[m][cursor[m]]] = true;
                picked += 1;
            }
        }
    }
    let mut rest: Vec<usize> = (0..n).filter(|&i| !chosen[i]).collect();
    rest.sort_by(|&a, &b| {
        mean_rank[a]
            .total_cmp(&mean_rank[b])
            .then(digests[a].cmp(&digests[b]))
            .then(a.cmp(&b))
    });
    let k = budget - picked;
    let r = rest.len();
    for i in 0..k {
        chosen[rest[((2 * i + 1) * r) / (2 * k)]] = true;
    }
    (0..n).filter(|&i| chosen[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ex(v: f64, imp: f64) -> Excitation {
        Excitation {
            peak_voltage_v: v,
            peak_battery_power_w: v * 10.0,
            peak_mech_power_w: v * 5.0,
            peak_impact_m_s: imp,
            limit_proximity_rad: -1.0,
        }
    }

    #[test]
    fn rare_windows_are_kept_and_the_choice_follows_contents_not_positions() {
        // 100 quiet windows with a periodic pattern, two push-offs at positions 17 and 67 and
        // one impact at 42: a regular subsample of 10 would take 5, 15, ..., 95 and miss all.
        let mut e: Vec<Excitation> = (0..100)
            .map(|i| ex(2.0 + (i % 10) as f64 * 0.1, 0.01))
            .collect();
        e[17] = ex(20.0, 0.01);
        e[67] = ex(19.0, 0.01);
        e[42] = ex(3.0, 0.8);
        let d: Vec<u64> = (0..100).map(|i| 1000 + i as u64 * 7919 % 101).collect();
        let s = select(&e, &d, 10, 0.25);
        assert_eq!(s.len(), 10);
        for must in [17, 67, 42] {
            assert!(s.contains(&must), "{must} missing from {s:?}");
        }
        // Reverse the windows' order: the same windows (by content) are chosen.
        let er: Vec<Excitation> = e.iter().rev().copied().collect();
        let dr: Vec<u64> = d.iter().rev().copied().collect();
        let mut sr: Vec<usize> = select(&er, &dr, 10, 0.25)
            .into_iter()
            .map(|i| 99 - i)
            .collect();
        sr.sort_unstable();
        assert_eq!(s, sr);
        // No budget limit: everything.
        assert_eq!(select(&e, &d, 100, 0.25).len(), 100);
    }
}
