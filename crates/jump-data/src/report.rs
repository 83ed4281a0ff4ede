//! [`EpisodeReport`]: what happened in one episode, as the env, the evaluation and the traces
//! record it; [`NoiseSample`]: the noise an episode drew.

use a1_model::NUM_LEGS;
use serde::{Deserialize, Serialize};

/// One episode's noise.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseSample {
    /// Height of the block under each foot (m), a1-model leg order; 0 = no block. With the
    /// front-rear layout the two front (and the two rear) heights are equal and stand for one
    /// block under the pair.
    pub block_heights_m: [f64; NUM_LEGS],
    /// Trunk mass scale.
    pub mass_scale: f64,
    /// Trunk inertia scale.
    pub inertia_scale: f64,
}

impl NoiseSample {
    /// No noise at all.
    pub const NONE: NoiseSample = NoiseSample {
        block_heights_m: [0.0; NUM_LEGS],
        mass_scale: 1.0,
        inertia_scale: 1.0,
    };

    /// The front feet's mean block height minus the rear feet's (m): positive starts the trunk
    /// pitched nose-up, negative nose-down.
    pub fn block_step_m(&self) -> f64 {
        let mut step = 0.0;
        for leg in a1_model::Leg::ALL {
            let h = self.block_heights_m[leg.index()];
            step += if leg.is_front() { h / 2.0 } else { -h / 2.0 };
        }
        step
    }

    /// True when any foot starts on a block.
    pub fn has_blocks(&self) -> bool {
        self.block_heights_m.iter().any(|&h| h != 0.0)
    }
}

/// What happened in one episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeReport {
    /// The reset seed.
    pub seed: u64,
    /// Name of the reference tracked.
    pub reference: String,
    /// The noise drawn (after any redraws).
    pub noise: NoiseSample,
    /// Starts rejected (trunk tilted beyond `max_start_tilt_rad`) and drawn anew.
    pub start_redraws: u32,
    /// The MDP's terminal reward (jump-env's `EnvSettings::reward_timing`); `-w` if unstable.
    pub reward: f64,
    /// Body position error to the goal at the end of the trajectory (m; None if the simulator
    /// became unstable before it).
    pub end_position_error_m: Option<f64>,
    /// Orientation distance to the goal at the end of the trajectory (rad; the env's
    /// `OrientationError`; None if unstable before it).
    pub end_orientation_error_rad: Option<f64>,
    /// The reward's formula applied after the landing hold (`-w` if unstable).
    pub post_hold_score: f64,
    /// Body position error to the goal after the landing hold (m).
    pub landing_error_m: f64,
    /// Roll after the landing hold (deg).
    pub final_roll_deg: f64,
    /// Pitch after the landing hold (deg).
    pub final_pitch_deg: f64,
    /// Landed: within the success criteria (5 cm, 10 degrees) after the landing hold.
    pub landed: bool,
    /// The trunk ended the landing hold upside down (its up axis below the horizon).
    pub flipped: bool,
    /// Largest |V_i| demanded by the commanded torques (after the controller's limit mode,
    /// before any plant limit) at the measured speeds over the episode (V).
    pub peak_voltage_v: f64,
    /// Largest total electrical power demanded by the commanded torques (W).
    pub peak_power_w: f64,
    /// The simulator became unstable and the episode was cut.
    pub unstable: bool,
    /// Policy steps taken.
    pub policy_steps: usize,
}
