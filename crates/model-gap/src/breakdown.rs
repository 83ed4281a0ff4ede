//! Where the residual lives: the held-out squared residual split by channel group, joint, phase
//! (stance/flight by contact) and operating region (speed, torque, motoring/braking, direction),
//! before and after the correction.

use a1_model::NUM_JOINTS;
use serde::{Deserialize, Serialize};

use crate::compare::{ChannelGroup, NUM_CHANNELS, Prepared, WindowResidual};
use crate::log::joint_label;

/// One bin of one dimension.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Share {
    /// The dimension ("channel group", "joint", "leg", "phase", "speed", "torque", "power", "direction").
    pub dimension: String,
    /// The bin's label.
    pub bin: String,
    /// Squared residual in this bin with the nominal model.
    pub before: f64,
    /// Squared residual in this bin with the corrected model.
    pub after: f64,
    /// Number of compared ticks (or joint-ticks) in the bin.
    pub count: usize,
}

/// The split of the held-out residual.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Breakdown {
    /// All bins.
    pub shares: Vec<Share>,
    /// Total squared residual before.
    pub total_before: f64,
    /// Total squared residual after.
    pub total_after: f64,
    /// Per-channel squared residual before.
    pub channel_before: Vec<f64>,
    /// Per-channel squared residual after.
    pub channel_after: Vec<f64>,
}

impl Breakdown {
    /// The bins of one dimension.
    pub fn dimension<'a>(&'a self, dim: &'a str) -> impl Iterator<Item = &'a Share> + 'a {
        self.shares.iter().filter(move |s| s.dimension == dim)
    }
}

struct Acc {
    shares: Vec<Share>,
}

impl Acc {
    fn add(&mut self, dim: &str, bin: &str, before: f64, after: f64) {
        if let Some(s) = self
            .shares
            .iter_mut()
            .find(|s| s.dimension == dim && s.bin == bin)
        {
            s.before += before;
            s.after += after;
            s.count += 1;
        } else {
            self.shares.push(Share {
                dimension: dim.to_owned(),
                bin: bin.to_owned(),
                before,
                after,
                count: 1,
            });
        }
    }
}

fn speed_bin(w: f64) -> &'static str {
    match w.abs() {
        x if x < 0.5 => "|qd| < 0.5 rad/s",
        x if x < 2.0 => "0.5-2 rad/s",
        x if x < 5.0 => "2-5 rad/s",
        _ => "> 5 rad/s",
    }
}

fn torque_bin(t: f64) -> &'static str {
    match t.abs() {
        x if x < 2.0 => "|tau| < 2 N m",
        x if x < 6.0 => "2-6 N m",
        x if x < 15.0 => "6-15 N m",
        _ => "> 15 N m",
    }
}

/// Splits the residuals `before` (nominal) and `after` (corrected) of the same held-out windows.
pub fn breakdown(
    prep: &Prepared,
    before: &[WindowResidual],
    after: &[WindowResidual],
) -> Breakdown {
    let mut acc = Acc { shares: Vec::new() };
    let mut channel_before = vec![0.0; NUM_CHANNELS];
    let mut channel_after = vec![0.0; NUM_CHANNELS];
    let s = &prep.log.samples;
    for (wb, wa) in before.iter().zip(after) {
        for (i, (rb, ra)) in wb.samples.iter().zip(&wa.samples).enumerate() {
            let idx = wb.sample_index[i];
            let m = &s[idx];
            for c in 0..NUM_CHANNELS {
                let (b, a) = (rb[c] * rb[c], ra[c] * ra[c]);
                channel_before[c] += b;
                channel_after[c] += a;
                acc.add("channel group", ChannelGroup::of(c).label(), b, a);
            }
            let tb: f64 = rb.iter().map(|x| x * x).sum();
            let ta: f64 = ra.iter().map(|x| x * x).sum();
            let contact = m.foot_contact.unwrap_or(wb.sim_contact[i]);
            let n = contact.iter().filter(|&&c| c).count();
            let phase = match n {
                4 => "stance (4 feet)",
                0 => "flight",
                _ => "partial stance (1-3 feet)",
            };
            acc.add("phase", phase, tb, ta);
            for j in 0..NUM_JOINTS {
                let b = rb[j] * rb[j] + rb[12 + j] * rb[12 + j];
                let a = ra[j] * ra[j] + ra[12 + j] * ra[12 + j];
                let id = a1_model::JointId::ALL[j];
                acc.add("joint", &joint_label(id), b, a);
                acc.add("leg", id.leg.prefix(), b, a);
                let (w, t) = (m.qd_rad_s[j], m.tau_cmd_nm[j]);
                acc.add("speed", speed_bin(w), b, a);
                acc.add("torque", torque_bin(t), b, a);
                let p = if t * w > 0.0 {
                    "motoring (tau qd > 0)"
                } else {
                    "braking/holding (tau qd <= 0)"
                };
                acc.add("power", p, b, a);
                let d = if w >= 0.0 { "qd >= 0" } else { "qd < 0" };
                acc.add("direction", d, b, a);
            }
        }
    }
    Breakdown {
        total_before: channel_before.iter().sum(),
        total_after: channel_after.iter().sum(),
        shares: acc.shares,
        channel_before,
        channel_after,
    }
}
