//! Full-trajectory replay: the whole log's commands applied open loop from its first (smoothed)
//! state, the way a controller designer would use the model; reports the final base-position
//! error (for a jump: the landing error) and the RMS joint error.

use serde::{Deserialize, Serialize};

use crate::compare::Prepared;
use crate::error::{Error, Result};
use crate::plant::Plant;

/// Errors of a full replay.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayError {
    /// Replayed duration (s) (shorter than the log if the simulation went unstable).
    pub duration_s: f64,
    /// Base position error at the end (m, horizontal and vertical together).
    pub final_base_error_m: f64,
    /// RMS joint position error over the replay (rad).
    pub rms_joint_error_rad: f64,
    /// RMS base position error over the replay (m).
    pub rms_base_error_m: f64,
}

/// Replays the whole log (first contiguous segment) on `plant`.
///
/// # Errors
/// [`Error::NotEnoughData`] if the log has no window; simulator set-up errors.
pub fn full_replay(prep: &Prepared, plant: &Plant) -> Result<ReplayError> {
    let w0 = prep.windows.first().ok_or_else(|| Error::NotEnoughData {
        what: "no window to replay from".into(),
    })?;
    let s = &prep.log.samples;
    let mut sim = plant.sim()?;
    sim.reset(&w0.init, &w0.past_commands)?;
    let (mut sq, mut sb, mut n) = (0.0, 0.0, 0usize);
    let mut last = 0.0;
    let mut k = w0.start;
    while k + 1 < s.len() && s[k + 1].time_s - s[k].time_s <= 1.5 * prep.dt_s {
        if sim.tick(&s[k].tau_cmd_nm).is_err() {
            break;
        }
        let st = sim.state();
        let m = &s[k + 1];
        sq +=
            st.q.iter()
                .zip(&m.q_rad)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                / 12.0;
        let e2: f64 = (0..3)
            .map(|c| (st.base_pos_world[c] - m.base_pos_m[c]).powi(2))
            .sum();
        sb += e2;
        last = e2.sqrt();
        n += 1;
        k += 1;
    }
    let nf = n.max(1) as f64;
    Ok(ReplayError {
        duration_s: n as f64 * prep.dt_s,
        final_base_error_m: last,
        rms_joint_error_rad: (sq / nf).sqrt(),
        rms_base_error_m: (sb / nf).sqrt(),
    })
}
