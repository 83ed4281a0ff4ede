//! The comparison: the log is cut into short windows; each window is simulated from the measured
//! (smoothed) state at its start with the logged commanded torques (multiple shooting, so chaotic
//! contact cannot blow the comparison up), and the simulated state is compared with the measured
//! one every few ticks, channel by channel, in units of each channel's scale.

use a1_model::{JointId, NUM_JOINTS};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sim_mujoco::InitialState;

use crate::effects::Effects;
use crate::error::{Error, Result};
use crate::log::{BaseMount, MeasuredLog, Sample, joint_label};
use crate::plant::Plant;
use crate::selection;

/// Number of compared channels: q (12), qd (12), base position (3), orientation (3), linear
/// velocity (3), angular velocity (3).
pub const NUM_CHANNELS: usize = 36;

/// Channel groups, for reporting.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ChannelGroup {
    /// Joint positions.
    JointPosition,
    /// Joint velocities.
    JointVelocity,
    /// Base position.
    BasePosition,
    /// Base orientation.
    BaseOrientation,
    /// Base linear velocity.
    BaseLinearVelocity,
    /// Base angular velocity.
    BaseAngularVelocity,
}

impl ChannelGroup {
    /// Every group, in channel order.
    pub const ALL: [ChannelGroup; 6] = [
        ChannelGroup::JointPosition,
        ChannelGroup::JointVelocity,
        ChannelGroup::BasePosition,
        ChannelGroup::BaseOrientation,
        ChannelGroup::BaseLinearVelocity,
        ChannelGroup::BaseAngularVelocity,
    ];

    /// The group of channel `c`.
    pub fn of(c: usize) -> Self {
        match c {
            0..12 => Self::JointPosition,
            12..24 => Self::JointVelocity,
            24..27 => Self::BasePosition,
            27..30 => Self::BaseOrientation,
            30..33 => Self::BaseLinearVelocity,
            _ => Self::BaseAngularVelocity,
        }
    }

    /// Human-readable name.
    pub fn label(self) -> &'static str {
        match self {
            Self::JointPosition => "joint position",
            Self::JointVelocity => "joint velocity",
            Self::BasePosition => "base position",
            Self::BaseOrientation => "base orientation",
            Self::BaseLinearVelocity => "base linear velocity",
            Self::BaseAngularVelocity => "base angular velocity",
        }
    }

    /// Smallest scale of a channel of this group (SI units): residuals below it do not count.
    pub fn floor(self) -> f64 {
        match self {
            Self::JointPosition => 1.0e-3,
            Self::JointVelocity => 0.05,
            Self::BasePosition => 1.0e-3,
            Self::BaseOrientation => 2.0e-3,
            Self::BaseLinearVelocity => 0.01,
            Self::BaseAngularVelocity => 0.05,
        }
    }
}

/// Name of channel `c`, e.g. `qd FR_calf` or `base z`.
pub fn channel_name(c: usize) -> String {
    let xyz = ["x", "y", "z"];
    match c {
        0..12 => format!("q {}", joint_label(JointId::ALL[c])),
        12..24 => format!("qd {}", joint_label(JointId::ALL[c - 12])),
        24..27 => format!("base {}", xyz[c - 24]),
        27..30 => format!("orientation {}", xyz[c - 27]),
        30..33 => format!("velocity {}", xyz[c - 30]),
        _ => format!("gyro {}", xyz[c - 33]),
    }
}

/// Tunables of the comparison. Every length is in seconds, converted to the log's own rate,
/// so logs at any rate (at most 10 ms per row) are handled alike.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CompareSettings {
    /// Length of each shooting window (s).
    pub window_s: f64,
    /// Compare every this long inside a window (s; at least every row).
    pub sample_interval_s: f64,
    /// Half-width (s; at least 2 rows) of the quadratic Savitzky-Golay smoothing of the window
    /// start state.
    pub smoothing_half_width_s: f64,
    /// One window in every `holdout_every` is held out of the fit (2 = half of them).
    pub holdout_every: usize,
    /// How the held-out windows are chosen.
    pub split: WindowSplit,
    /// At most this many windows are used: bounds the time of a long log (120 = 12 s of data
    /// with 0.1 s windows). Which ones is decided by their contents, not their position
    /// ([`crate::selection`]): the rare high-excitation windows first, the rest spread over the
    /// excitation distribution, so the choice neither aliases with a periodic motion nor depends
    /// on the order of joined logs.
    pub max_windows: usize,
    /// Share of `max_windows` reserved for the most excited windows of each excitation measure
    /// (push-offs, impacts, joint-limit approaches; see [`crate::selection`]), in `[0, 1]`.
    pub rare_window_share: f64,
    /// Largest simulator time step (s): a log row longer than this is simulated in equal
    /// substeps with its command held.
    pub max_sim_timestep_s: f64,
    /// Worker threads (windows are simulated in parallel).
    pub threads: usize,
    /// How far before a window (s) its noise-only simulations start the "true" trajectory
    /// (see [`Prepared::noise_window_costs`]). With a lead of at least the smoothing half-width,
    /// the truth has settled into a physically consistent state (feet at their contact
    /// equilibrium) by the window's start, and the start of the compared run is made exactly as
    /// the log's: noisy rows around the start, the same smoother and its raw-row rule. The
    /// floor then includes the smoother's bias at impacts and the transient an inconsistent
    /// start excites. 0 starts the truth at the window's smoothed start and perturbs the
    /// compared run by the smoother's residual noise (cheaper, but it misses both).
    pub noise_floor_lead_s: f64,
}

impl Default for CompareSettings {
    fn default() -> Self {
        Self {
            window_s: 0.1,
            sample_interval_s: 0.005,
            smoothing_half_width_s: 0.006,
            holdout_every: 2,
            split: WindowSplit::StratifiedByResidual,
            max_windows: 120,
            rare_window_share: 0.25,
            max_sim_timestep_s: 0.001,
            threads: 2,
            noise_floor_lead_s: 0.0,
        }
    }
}

/// How the windows are split into fit and held-out ones.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WindowSplit {
    /// In time order: every `holdout_every`-th window is held out.
    Alternate,
    /// Stratified by operating region: the windows are ranked by their peak commanded
    /// mechanical power (sum over the joints of |commanded torque x measured speed|, a quantity
    /// of the log alone) and cut into consecutive groups of `holdout_every`; one window of each
    /// group is held out. The few windows where the motors work hardest thus land in the fit
    /// and the held-out sets alike, instead of all in one by chance.
    StratifiedByPower,
    /// Stratified by the nominal model's residual: as `stratified-by-power`, ranked by each
    /// window's nominal cost over its own noise floor (the localised test's ratio; set by the
    /// workflow once the nominal model has been compared, before any candidate is fitted, so
    /// no fitted parameter sees the held-out windows). When the evidence sits in a few windows
    /// (a limit binding in one push-off), they are shared between fit and held-out sets.
    #[default]
    StratifiedByResidual,
}

/// One shooting window.
#[derive(Clone, Debug, PartialEq)]
pub struct Window {
    /// Index of the first sample.
    pub start: usize,
    /// Number of steps simulated.
    pub steps: usize,
    /// Whether the window is held out of the fit.
    pub held_out: bool,
    /// Smoothed measured state at the start.
    pub init: InitialState,
    /// Commands before the start, oldest first (for the delay line).
    pub past_commands: Vec<[f64; NUM_JOINTS]>,
    /// Channels whose start value is the row's own rather than the smoothed one (see
    /// `smoothed_state`): their start carries the full sensor noise, not the smoother's
    /// reduced noise, and the noise-only simulations perturb them accordingly.
    pub raw_start: [bool; NUM_CHANNELS],
    /// First row of the window's contiguous log segment (no time gap between it and `start`).
    pub segment_start: usize,
}

/// The log prepared for comparison: windows, channel scales.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The log.
    pub log: MeasuredLog,
    /// Time step (s): the log's median.
    pub dt_s: f64,
    /// Simulator steps per log row (the simulator's time step is `dt_s / substeps`).
    pub substeps: usize,
    /// Compare every this many rows.
    pub sample_every: usize,
    /// Half-width (rows) of the start-state smoothing.
    pub smoothing_half_width: usize,
    /// Windows before the `max_windows` selection.
    pub windows_available: usize,
    /// The windows.
    pub windows: Vec<Window>,
    /// Estimated white-noise standard deviation per channel (SI units).
    pub noise_sigma: [f64; NUM_CHANNELS],
    /// Residual scale per channel: max(noise, group floor).
    pub scale: [f64; NUM_CHANNELS],
    /// Per window and channel, the factor applied to the normalized residual: 1 until
    /// [`Prepared::calibrate_weights`], then `1 / sqrt(max(v, 1))` with `v` the variance the
    /// sensor noise alone produces in that window and channel group (start-state noise grows
    /// fast in windows with impacts or slip: such windows count less, as in generalized least
    /// squares).
    pub weights: Vec<[f64; NUM_CHANNELS]>,
    /// Settings used.
    pub settings: CompareSettings,
    /// The robot the log is compared with (its URDF and motor constants).
    pub robot: a1_model::RobotFolder,
}

/// Residuals of one window: `samples[i]` is the normalized residual (sim - measured, divided by
/// the channel scale) at sample index `sample_index[i]`.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowResidual {
    /// Index into [`Prepared::windows`].
    pub window: usize,
    /// Log sample index of each compared tick.
    pub sample_index: Vec<usize>,
    /// Normalized residual per compared tick and channel.
    pub samples: Vec<[f64; NUM_CHANNELS]>,
    /// Simulated foot contacts at each compared tick.
    pub sim_contact: Vec<[bool; 4]>,
    /// Whether the simulation went unstable (the rest of the window is filled with a penalty).
    pub unstable: bool,
}

impl WindowResidual {
    /// Sum of squared normalized residuals.
    pub fn cost(&self) -> f64 {
        self.samples
            .iter()
            .map(|r| r.iter().map(|x| x * x).sum::<f64>())
            .sum()
    }
}

/// Normalized residual used for the rest of a window after an instability.
const UNSTABLE_PENALTY: f64 = 1.0e3;

/// Rows of commands kept before a window for the delay line: the largest delay of the library
/// (30 ms) plus margin.
fn command_history_rows(dt_s: f64) -> usize {
    ((0.04 / dt_s).ceil() as usize).max(2)
}

/// Weights of the quadratic Savitzky-Golay smoother (value at the centre) over `2m+1` points.
fn sg_weights(m: usize) -> Vec<f64> {
    let mf = m as f64;
    let den = (2.0 * mf + 1.0) * (4.0 * mf * mf + 4.0 * mf - 3.0);
    (0..=2 * m)
        .map(|i| {
            let k = i as f64 - mf;
            (3.0 * (3.0 * mf * mf + 3.0 * mf - 1.0) - 15.0 * k * k) / den
        })
        .collect()
}

/// The start state of a window: quadratic Savitzky-Golay smoothing of the rows around `k`,
/// except in a channel where the smoothed value differs from the row's own by more than
/// 4 sigma of that channel's noise: there the smoother is biased (an impact, or motion near the
/// log's Nyquist rate such as a marginally stable controller's oscillation) and the row's own
/// value is used.
fn smoothed_state(
    samples: &[Sample],
    k: usize,
    m: usize,
    sigma: &[f64; NUM_CHANNELS],
) -> (InitialState, [bool; NUM_CHANNELS]) {
    let mut st = sg_state(samples, k, m);
    let raw = &samples[k];
    let mut used_raw = [false; NUM_CHANNELS];
    let mut pick = |sm: &mut f64, r: f64, c: usize| {
        if (*sm - r).abs() > 4.0 * sigma[c] {
            *sm = r;
            used_raw[c] = true;
        }
    };
    for j in 0..NUM_JOINTS {
        pick(&mut st.q[j], raw.q_rad[j], j);
        pick(&mut st.qdot[j], raw.qd_rad_s[j], 12 + j);
    }
    for c in 0..3 {
        pick(&mut st.base_pos_world[c], raw.base_pos_m[c], 24 + c);
        pick(
            &mut st.base_lin_vel_world[c],
            raw.base_lin_vel_m_s[c],
            30 + c,
        );
        pick(
            &mut st.base_ang_vel_body[c],
            raw.base_ang_vel_rad_s[c],
            33 + c,
        );
    }
    (st, used_raw)
}

fn sg_state(samples: &[Sample], k: usize, m: usize) -> InitialState {
    let w = sg_weights(m);
    let mut acc = Sample::at_rest(0.0, [0.0; 3], [0.0; NUM_JOINTS]);
    acc.base_quat_wxyz = [0.0; 4];
    let q0 = samples[k].base_quat_wxyz;
    for (i, wi) in w.iter().enumerate() {
        let s = &samples[k + i - m];
        for j in 0..NUM_JOINTS {
            acc.q_rad[j] += wi * s.q_rad[j];
            acc.qd_rad_s[j] += wi * s.qd_rad_s[j];
        }
        // Same hemisphere as the centre quaternion.
        let dot: f64 = (0..4).map(|c| s.base_quat_wxyz[c] * q0[c]).sum();
        let sign = if dot < 0.0 { -1.0 } else { 1.0 };
        for c in 0..3 {
            acc.base_pos_m[c] += wi * s.base_pos_m[c];
            acc.base_lin_vel_m_s[c] += wi * s.base_lin_vel_m_s[c];
            acc.base_ang_vel_rad_s[c] += wi * s.base_ang_vel_rad_s[c];
        }
        for c in 0..4 {
            acc.base_quat_wxyz[c] += wi * sign * s.base_quat_wxyz[c];
        }
    }
    let qa = acc.base_quat_wxyz;
    InitialState {
        base_pos_world: Vector3::from(acc.base_pos_m),
        base_quat: UnitQuaternion::from_quaternion(Quaternion::new(qa[0], qa[1], qa[2], qa[3])),
        base_lin_vel_world: Vector3::from(acc.base_lin_vel_m_s),
        base_ang_vel_body: Vector3::from(acc.base_ang_vel_rad_s),
        q: acc.q_rad,
        qdot: acc.qd_rad_s,
    }
}

/// The measured channels of a sample, orientation as zero (it is compared as a rotation).
fn channels(s: &Sample) -> [f64; NUM_CHANNELS] {
    let mut c = [0.0; NUM_CHANNELS];
    c[..12].copy_from_slice(&s.q_rad);
    c[12..24].copy_from_slice(&s.qd_rad_s);
    c[24..27].copy_from_slice(&s.base_pos_m);
    c[30..33].copy_from_slice(&s.base_lin_vel_m_s);
    c[33..36].copy_from_slice(&s.base_ang_vel_rad_s);
    c
}

fn quat(s: &Sample) -> UnitQuaternion<f64> {
    let q = s.base_quat_wxyz;
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// Robust white-noise estimate per channel from second differences (median absolute value).
fn estimate_noise(samples: &[Sample]) -> [f64; NUM_CHANNELS] {
    let mut out = [0.0; NUM_CHANNELS];
    if samples.len() < 3 {
        return out;
    }
    let mut d2: Vec<Vec<f64>> = (0..NUM_CHANNELS)
        .map(|_| Vec::with_capacity(samples.len()))
        .collect();
    for w in samples.windows(3) {
        let (a, b, c) = (channels(&w[0]), channels(&w[1]), channels(&w[2]));
        // `channels` holds the orientation as zeros (27..30); it is estimated below. (When
        // those zeros were pushed too, half of each orientation list was 0 and the
        // median, i.e. the estimate, came out near 1e-7 rad instead of the sensor's 1e-3.)
        for ch in (0..NUM_CHANNELS).filter(|c| !(27..30).contains(c)) {
            d2[ch].push((a[ch] - 2.0 * b[ch] + c[ch]).abs());
        }
        // Orientation: rotation between neighbours, second difference of the rotation vector.
        let r1 = (quat(&w[0]).inverse() * quat(&w[1])).scaled_axis();
        let r2 = (quat(&w[1]).inverse() * quat(&w[2])).scaled_axis();
        for k in 0..3 {
            d2[27 + k].push((r2[k] - r1[k]).abs());
        }
    }
    for ch in 0..NUM_CHANNELS {
        let v = &mut d2[ch];
        v.sort_by(f64::total_cmp);
        let med = v[v.len() / 2];
        // For white noise, x[k-1] - 2x[k] + x[k+1] has variance 6 sigma^2; median |N(0,1)| = 0.6745.
        out[ch] = med / 0.6745 / 6.0_f64.sqrt();
    }
    out
}

/// Peak commanded mechanical power (W) over rows `k0..k0 + steps`: the largest sum over the
/// joints of |commanded torque x measured joint speed|.
fn peak_power_w(samples: &[Sample], k0: usize, steps: usize) -> f64 {
    samples[k0..(k0 + steps).min(samples.len())]
        .iter()
        .map(|s| {
            s.tau_cmd_nm
                .iter()
                .zip(&s.qd_rad_s)
                .map(|(t, w)| (t * w).abs())
                .sum::<f64>()
        })
        .fold(0.0, f64::max)
}

/// Which of the windows starting at `starts` are held out (see [`WindowSplit`]).
fn split_windows(
    samples: &[Sample],
    starts: &[(usize, usize)],
    steps: usize,
    settings: &CompareSettings,
) -> Vec<bool> {
    let k = settings.holdout_every;
    let n = starts.len();
    match settings.split {
        WindowSplit::Alternate => (0..n).map(|i| i % k == 1).collect(),
        // The residual split starts from the power split (the workflow re-stratifies).
        WindowSplit::StratifiedByPower | WindowSplit::StratifiedByResidual => {
            let power: Vec<f64> = starts
                .iter()
                .map(|&(_, k0)| peak_power_w(samples, k0, steps))
                .collect();
            stratified(&power, k)
        }
    }
}

/// Held-out flags stratified by `key` (largest first): consecutive groups of `k` in key order,
/// one of each full group held out; which member (in time order) rotates with the group, so
/// neither the earlier nor the later window of a pair is favoured.
fn stratified(key: &[f64], k: usize) -> Vec<bool> {
    let n = key.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| key[b].total_cmp(&key[a]).then(a.cmp(&b)));
    let mut held = vec![false; n];
    for (g, group) in order.chunks(k).enumerate() {
        let mut group = group.to_vec();
        group.sort_unstable();
        if group.len() == k {
            held[group[(g + 1) % k]] = true;
        }
    }
    held
}

impl Prepared {
    /// Cuts `log` into windows and estimates the channel scales.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] for bad settings; [`Error::WindowDoesNotFit`] for a length
    /// longer than the log, a window shorter than two rows or than `sample_interval_s`, or a
    /// log too short for two windows; [`Error::NotEnoughData`] if the log has fewer than two
    /// rows or its time step exceeds 10 ms.
    pub fn new(log: &MeasuredLog, settings: &CompareSettings) -> Result<Self> {
        Self::for_robot(&a1_model::RobotFolder::a1(), log, settings)
    }

    /// [`Prepared::new`] for `robot`: its plants and the windows' excitation (peak voltage
    /// and power from its motor constants) are the robot's.
    ///
    /// # Errors
    /// As [`Prepared::new`].
    pub fn for_robot(
        robot: &a1_model::RobotFolder,
        log: &MeasuredLog,
        settings: &CompareSettings,
    ) -> Result<Self> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(settings.window_s)
            && ok(settings.sample_interval_s)
            && settings.smoothing_half_width_s.is_finite()
            && settings.smoothing_half_width_s >= 0.0
            && settings.noise_floor_lead_s.is_finite()
            && settings.noise_floor_lead_s >= 0.0
            && ok(settings.max_sim_timestep_s)
            && settings.holdout_every >= 2
            && settings.max_windows >= 2
            && (0.0..=1.0).contains(&settings.rare_window_share))
        {
            return Err(Error::InvalidSetting {
                field: "compare",
                reason: "window_s, sample_interval_s, max_sim_timestep_s > 0, \
                         smoothing_half_width_s >= 0, noise_floor_lead_s >= 0, holdout_every >= 2, \
                         max_windows >= 2, rare_window_share in [0, 1] required"
                    .into(),
            });
        }
        let dt = log.median_dt_s().ok_or_else(|| Error::NotEnoughData {
            what: "fewer than 2 samples".into(),
        })?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::NotEnoughData {
                what: format!("the median time step {dt} s is not positive"),
            });
        }
        if dt > 0.01 {
            return Err(Error::NotEnoughData {
                what: format!("the median time step {dt} s exceeds 10 ms"),
            });
        }
        let rows = log.samples.len();
        let does_not_fit =
            |setting: &'static str, value_s: f64, reason: String| Error::WindowDoesNotFit {
                setting,
                value_s,
                duration_s: log.duration_s(),
                rows,
                rate_hz: 1.0 / dt,
                reason,
            };
        // Every length becomes a row count below; one longer than the log is refused first, so
        // no row count (or sum of them) can overflow.
        let rows_s = rows as f64 * dt;
        for (setting, value_s) in [
            ("window_s", settings.window_s),
            ("sample_interval_s", settings.sample_interval_s),
            ("smoothing_half_width_s", settings.smoothing_half_width_s),
            ("noise_floor_lead_s", settings.noise_floor_lead_s),
        ] {
            if value_s > rows_s {
                return Err(does_not_fit(
                    setting,
                    value_s,
                    format!("longer than the log itself ({rows} rows x {dt} s = {rows_s:.3} s)"),
                ));
            }
        }
        let substeps = ((dt / settings.max_sim_timestep_s) - 1e-9).ceil().max(1.0) as usize;
        let sample_every = ((settings.sample_interval_s / dt).round() as usize).max(1);
        let m = ((settings.smoothing_half_width_s / dt).round() as usize).max(2);
        let steps = (settings.window_s / dt).round() as usize;
        if steps < 2 {
            return Err(does_not_fit(
                "window_s",
                settings.window_s,
                format!(
                    "a window must span at least 2 rows ({} s at this rate)",
                    2.0 * dt
                ),
            ));
        }
        if steps < sample_every {
            return Err(does_not_fit(
                "window_s",
                settings.window_s,
                format!(
                    "shorter than sample_interval_s = {} s, so no sample inside a window would \
                     be compared",
                    settings.sample_interval_s
                ),
            ));
        }
        let history = command_history_rows(dt);
        let s = &log.samples;
        // Contiguous segments (no gap above 1.5 dt).
        let mut starts = Vec::new();
        let mut seg_start = 0;
        for i in 1..=s.len() {
            let gap = i == s.len() || s[i].time_s - s[i - 1].time_s > 1.5 * dt;
            if !gap {
                continue;
            }
            let seg_end = i; // exclusive
            let mut k0 = seg_start + m;
            while k0 + steps.max(m) < seg_end {
                starts.push((seg_start, k0));
                k0 += steps;
            }
            seg_start = i;
        }
        let available = starts.len();
        let noise_sigma = estimate_noise(s);
        if available > settings.max_windows {
            let excitations: Vec<_> = starts
                .iter()
                .map(|&(_, k0)| {
                    selection::excitation(s, k0, steps, robot.robot(), &robot.description().motor)
                })
                .collect();
            let digests: Vec<u64> = starts
                .iter()
                .map(|&(_, k0)| selection::content_digest(s, k0, steps))
                .collect();
            starts = selection::select(
                &excitations,
                &digests,
                settings.max_windows,
                settings.rare_window_share,
            )
            .into_iter()
            .map(|i| starts[i])
            .collect();
        }
        let held_out = split_windows(s, &starts, steps, settings);
        // On a stand the trunk does not move: its logged velocities are sensor noise.
        let fixed_base = log.base_mount()? == BaseMount::Fixed;
        let windows: Vec<Window> = starts
            .iter()
            .enumerate()
            .map(|(n, &(seg_start, k0))| {
                let (mut init, raw_start) = smoothed_state(s, k0, m, &noise_sigma);
                if fixed_base {
                    init.base_lin_vel_world = Vector3::zeros();
                    init.base_ang_vel_body = Vector3::zeros();
                }
                Window {
                    start: k0,
                    steps,
                    held_out: held_out[n],
                    init,
                    past_commands: (k0.saturating_sub(history).max(seg_start)..k0)
                        .map(|k| s[k].tau_cmd_nm)
                        .collect(),
                    raw_start,
                    segment_start: seg_start,
                }
            })
            .collect();
        if windows.iter().filter(|w| w.held_out).count() < 1 || windows.len() < 2 {
            return Err(does_not_fit(
                "window_s",
                settings.window_s,
                format!(
                    "the log is too short for two windows (each needs {steps} rows, after {m} \
                     rows of smoothing at the start of each contiguous segment)"
                ),
            ));
        }
        let scale = std::array::from_fn(|c| noise_sigma[c].max(ChannelGroup::of(c).floor()));
        Ok(Self {
            log: log.clone(),
            dt_s: dt,
            substeps,
            sample_every,
            smoothing_half_width: m,
            windows_available: available,
            weights: vec![[1.0; NUM_CHANNELS]; windows.len()],
            windows,
            noise_sigma,
            scale,
            settings: settings.clone(),
            robot: robot.clone(),
        })
    }

    /// Re-assigns the held-out windows, stratified by `key` (one value per window, largest
    /// first; see [`WindowSplit`]). Does nothing with [`WindowSplit::Alternate`] or a `key` of
    /// the wrong length.
    pub fn stratify(&mut self, key: &[f64]) {
        if self.settings.split == WindowSplit::Alternate || key.len() != self.windows.len() {
            return;
        }
        let held = stratified(key, self.settings.holdout_every);
        if !held.iter().any(|&h| h) {
            return;
        }
        for (w, h) in self.windows.iter_mut().zip(held) {
            w.held_out = h;
        }
    }

    /// The simulator time step for this log (s).
    pub fn sim_timestep_s(&self) -> f64 {
        self.dt_s / self.substeps as f64
    }

    /// A plant of `effects` on `scene` (its time step replaced by [`Prepared::sim_timestep_s`])
    /// stepping [`Prepared::substeps`] times per log row.
    ///
    /// # Errors
    /// Simulator errors building the scene, motor-limit errors.
    pub fn plant(&self, scene: &sim_mujoco::SceneSettings, effects: &Effects) -> Result<Plant> {
        let mut scene = scene.clone();
        scene.timestep_s = self.sim_timestep_s();
        Ok(Plant::for_robot(&self.robot, &scene, effects)?.with_substeps(self.substeps))
    }

    /// Indices of the fit (`held_out = false`) or held-out windows.
    pub fn window_indices(&self, held_out: bool) -> Vec<usize> {
        (0..self.windows.len())
            .filter(|&i| self.windows[i].held_out == held_out)
            .collect()
    }

    /// Simulates window `wi` on `plant` and returns its residuals.
    ///
    /// # Errors
    /// Simulator set-up errors (an instability inside the window is not an error: it is
    /// penalized and flagged).
    pub fn simulate_window(&self, plant: &Plant, wi: usize) -> Result<WindowResidual> {
        let w = &self.windows[wi];
        let s = &self.log.samples;
        let mut sim = plant.sim()?;
        sim.reset(&w.init, &w.past_commands)?;
        let every = self.sample_every;
        let mut out = WindowResidual {
            window: wi,
            sample_index: Vec::new(),
            samples: Vec::new(),
            sim_contact: Vec::new(),
            unstable: false,
        };
        for k in 0..w.steps {
            let idx = w.start + k;
            if !out.unstable && sim.tick(&s[idx].tau_cmd_nm).is_err() {
                out.unstable = true;
            }
            if (k + 1) % every != 0 {
                continue;
            }
            let meas = &s[idx + 1];
            out.sample_index.push(idx + 1);
            if out.unstable {
                out.samples.push([UNSTABLE_PENALTY; NUM_CHANNELS]);
                out.sim_contact.push([false; 4]);
                continue;
            }
            let st = sim.state();
            let mut r = residual(st, &channels(meas), &quat(meas), &self.scale);
            for (x, wt) in r.iter_mut().zip(&self.weights[wi]) {
                *x *= wt;
            }
            out.samples.push(r);
            out.sim_contact.push(st.foot_contact);
        }
        Ok(out)
    }

    /// Simulates the windows `which` on `plant`, in parallel.
    ///
    /// # Errors
    /// As [`Prepared::simulate_window`].
    pub fn simulate(&self, plant: &Plant, which: &[usize]) -> Result<Vec<WindowResidual>> {
        let run = || {
            which
                .par_iter()
                .map(|&wi| self.simulate_window(plant, wi))
                .collect::<Result<Vec<_>>>()
        };
        match rayon::ThreadPoolBuilder::new()
            .num_threads(self.settings.threads.max(1))
            .build()
        {
            Ok(pool) => pool.install(run),
            Err(_) => run(),
        }
    }
}

/// Total cost of a set of window residuals.
pub fn total_cost(rs: &[WindowResidual]) -> f64 {
    rs.iter().map(WindowResidual::cost).sum()
}

/// Residuals of a simulated state against measured channels and orientation, normalized.
fn residual(
    st: &sim_mujoco::RobotState,
    mc: &[f64; NUM_CHANNELS],
    mq: &UnitQuaternion<f64>,
    scale: &[f64; NUM_CHANNELS],
) -> [f64; NUM_CHANNELS] {
    let mut r = [0.0; NUM_CHANNELS];
    for j in 0..NUM_JOINTS {
        r[j] = st.q[j] - mc[j];
        r[12 + j] = st.qdot[j] - mc[12 + j];
    }
    for k in 0..3 {
        r[24 + k] = st.base_pos_world[k] - mc[24 + k];
        r[30 + k] = st.base_lin_vel_world[k] - mc[30 + k];
        r[33 + k] = st.base_ang_vel_body[k] - mc[33 + k];
    }
    let rot = (mq.inverse() * st.base_quat).scaled_axis();
    r[27..30].copy_from_slice(rot.as_slice());
    for (c, v) in r.iter_mut().enumerate() {
        *v /= scale[c];
    }
    r
}

/// The channels and orientation of a simulated state measured with white sensor noise of
/// `sigma` per channel (the orientation by a small rotation about a random axis).
fn noisy_measurement(
    st: &sim_mujoco::RobotState,
    sigma: &[f64; NUM_CHANNELS],
    g: &mut impl FnMut(f64) -> f64,
) -> ([f64; NUM_CHANNELS], UnitQuaternion<f64>) {
    let mut c = state_channels(st);
    for (i, v) in c.iter_mut().enumerate() {
        if !(27..30).contains(&i) {
            *v += g(sigma[i]);
        }
    }
    let dq = Vector3::new(g(sigma[27]), g(sigma[28]), g(sigma[29]));
    (c, st.base_quat * UnitQuaternion::from_scaled_axis(dq))
}

/// [`noisy_measurement`] as a log row at `time_s`.
fn noisy_sample(
    st: &sim_mujoco::RobotState,
    time_s: f64,
    sigma: &[f64; NUM_CHANNELS],
    g: &mut impl FnMut(f64) -> f64,
) -> Sample {
    let (c, q) = noisy_measurement(st, sigma, g);
    let mut out = Sample::at_rest(time_s, [c[24], c[25], c[26]], [0.0; NUM_JOINTS]);
    out.q_rad.copy_from_slice(&c[..12]);
    out.qd_rad_s.copy_from_slice(&c[12..24]);
    out.base_lin_vel_m_s.copy_from_slice(&c[30..33]);
    out.base_ang_vel_rad_s.copy_from_slice(&c[33..36]);
    out.base_quat_wxyz = [q.w, q.i, q.j, q.k];
    out
}

fn state_channels(st: &sim_mujoco::RobotState) -> [f64; NUM_CHANNELS] {
    let mut c = [0.0; NUM_CHANNELS];
    c[..12].copy_from_slice(&st.q);
    c[12..24].copy_from_slice(&st.qdot);
    c[24..27].copy_from_slice(st.base_pos_world.as_slice());
    c[30..33].copy_from_slice(st.base_lin_vel_world.as_slice());
    c[33..36].copy_from_slice(st.base_ang_vel_body.as_slice());
    c
}

impl Prepared {
    /// The held-out cost a perfect model would have, given the estimated sensor noise: the sum
    /// of [`Prepared::noise_window_costs`] over the held-out windows.
    /// Deterministic for a given `seed`.
    ///
    /// # Errors
    /// Simulator set-up errors.
    pub fn noise_floor_cost(&self, plant: &Plant, seed: u64) -> Result<f64> {
        let which = self.window_indices(true);
        Ok(self.noise_window_costs(plant, seed, &which)?.iter().sum())
    }

    /// The cost each window `which` would have on a perfect model, for one realization of the
    /// sensor noise: the window is simulated twice on `plant`, from its start state and from
    /// that state perturbed by the noise left after smoothing, and the second run is compared
    /// with the first plus white measurement noise, with the current [`Prepared::weights`].
    /// Deterministic for a given `seed`.
    ///
    /// # Errors
    /// Simulator set-up errors.
    pub fn noise_window_costs(
        &self,
        plant: &Plant,
        seed: u64,
        which: &[usize],
    ) -> Result<Vec<f64>> {
        Ok(self
            .noise_residuals(plant, seed, which)?
            .iter()
            .map(|w| w.iter().map(|r| r.iter().map(|x| x * x).sum::<f64>()).sum())
            .collect())
    }

    /// The weighted residuals (as in [`WindowResidual::samples`]) of one noise-only realization
    /// of each window `which` (see [`Prepared::noise_window_costs`]). A run that goes unstable
    /// stops there (fewer samples).
    ///
    /// # Errors
    /// Simulator set-up errors.
    pub fn noise_residuals(
        &self,
        plant: &Plant,
        seed: u64,
        which: &[usize],
    ) -> Result<Vec<Vec<[f64; NUM_CHANNELS]>>> {
        let mut runs = self.noise_runs(plant, seed, which)?;
        for (&wi, run) in which.iter().zip(runs.iter_mut()) {
            for r in run.iter_mut() {
                for (x, w) in r.iter_mut().zip(&self.weights[wi]) {
                    *x *= w;
                }
            }
        }
        Ok(runs)
    }

    /// Sets [`Prepared::weights`] from `realizations` noise-only simulations of every window on
    /// `plant` (the nominal model).
    ///
    /// # Errors
    /// Simulator set-up errors.
    pub fn calibrate_weights(
        &mut self,
        plant: &Plant,
        realizations: usize,
        seed: u64,
    ) -> Result<()> {
        let which: Vec<usize> = (0..self.windows.len()).collect();
        let mut acc = vec![([0.0; NUM_CHANNELS], 0usize); which.len()];
        for r in 0..realizations.max(1) {
            let runs = self.noise_runs(plant, seed.wrapping_add(7_777_777 * r as u64), &which)?;
            for (a, run) in acc.iter_mut().zip(runs) {
                for res in &run {
                    for (x, y) in a.0.iter_mut().zip(res) {
                        *x += y * y;
                    }
                }
                a.1 += run.len();
            }
        }
        for (wi, (sq, n)) in acc.iter().enumerate() {
            for g in ChannelGroup::ALL {
                let chans: Vec<usize> = (0..NUM_CHANNELS)
                    .filter(|&c| ChannelGroup::of(c) == g)
                    .collect();
                let v =
                    chans.iter().map(|&c| sq[c]).sum::<f64>() / ((*n).max(1) * chans.len()) as f64;
                let w = if v.is_finite() {
                    1.0 / v.max(1.0).sqrt()
                } else {
                    1.0
                };
                for c in chans {
                    self.weights[wi][c] = w;
                }
            }
        }
        Ok(())
    }

    /// Noise-only runs of windows `which`: per window, the normalized (unweighted) residual of
    /// every compared tick.
    fn noise_runs(
        &self,
        plant: &Plant,
        seed: u64,
        which: &[usize],
    ) -> Result<Vec<Vec<[f64; NUM_CHANNELS]>>> {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let m = self.smoothing_half_width as f64;
        let sg_var =
            3.0 * (3.0 * m * m + 3.0 * m - 1.0) / ((2.0 * m + 1.0) * (4.0 * m * m + 4.0 * m - 3.0));
        let sg_sd = sg_var.sqrt();
        let lead = if self.settings.noise_floor_lead_s > 0.0 {
            ((self.settings.noise_floor_lead_s / self.dt_s).round() as usize).max(m as usize)
        } else {
            0
        };
        let history = command_history_rows(self.dt_s);
        let run = |wi: usize| -> Result<Vec<[f64; NUM_CHANNELS]>> {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ (wi as u64 * 7919));
            let mut g = |s: f64| -> f64 {
                let z: f64 = StandardNormal.sample(&mut rng);
                z * s
            };
            let w = &self.windows[wi];
            let s = &self.log.samples;
            let n = &self.noise_sigma;
            let hw = self.smoothing_half_width;
            // The truth starts `lead` rows early, from the smoothed state there, if the
            // segment has the rows for it (else the cheaper scheme below).
            let t0 = w
                .start
                .checked_sub(lead)
                .filter(|&t0| lead >= hw && t0 >= w.segment_start + hw && t0 + hw < s.len());
            if let Some(t0) = t0 {
                let (truth_init, _) = smoothed_state(s, t0, hw, n);
                let past: Vec<[f64; NUM_JOINTS]> = (t0.saturating_sub(history).max(w.segment_start)
                    ..t0)
                    .map(|k| s[k].tau_cmd_nm)
                    .collect();
                let mut a = plant.sim()?;
                a.reset(&truth_init, &past)?;
                // Noisy rows of the truth, from row t0 to the window's end.
                let mut rows = Vec::with_capacity(lead + w.steps + 1);
                rows.push(noisy_sample(a.state(), s[t0].time_s, n, &mut g));
                let mut ticks = 0;
                for k in t0..w.start + w.steps {
                    if a.tick(&s[k].tau_cmd_nm).is_err() {
                        break;
                    }
                    ticks += 1;
                    rows.push(noisy_sample(a.state(), s[k + 1].time_s, n, &mut g));
                }
                let at = w.start - t0;
                if ticks >= lead + hw {
                    let (init, _) = smoothed_state(&rows, at, hw, n);
                    let mut b = plant.sim()?;
                    b.reset(&init, &w.past_commands)?;
                    let mut out = Vec::with_capacity(w.steps / self.sample_every + 1);
                    for k in 0..w.steps.min(ticks - lead) {
                        if b.tick(&s[w.start + k].tau_cmd_nm).is_err() {
                            break;
                        }
                        if (k + 1) % self.sample_every != 0 {
                            continue;
                        }
                        let meas = &rows[at + k + 1];
                        out.push(residual(
                            b.state(),
                            &channels(meas),
                            &quat(meas),
                            &self.scale,
                        ));
                    }
                    return Ok(out);
                }
                // The truth itself went unstable before the window: the cheaper scheme.
            }
            let mut a = plant.sim()?;
            a.reset(&w.init, &w.past_commands)?;
            let mut init = w.init.clone();
            // The start's noise: the smoother's where it was used, the row's own elsewhere.
            let sd = |c: usize| {
                if w.raw_start[c] { n[c] } else { n[c] * sg_sd }
            };
            for j in 0..NUM_JOINTS {
                init.q[j] += g(sd(j));
                init.qdot[j] += g(sd(12 + j));
            }
            for k in 0..3 {
                init.base_pos_world[k] += g(sd(24 + k));
                init.base_lin_vel_world[k] += g(sd(30 + k));
                init.base_ang_vel_body[k] += g(sd(33 + k));
            }
            let dr = Vector3::new(g(n[27] * sg_sd), g(n[28] * sg_sd), g(n[29] * sg_sd));
            init.base_quat *= UnitQuaternion::from_scaled_axis(dr);
            let mut b = plant.sim()?;
            b.reset(&init, &w.past_commands)?;
            let mut out = Vec::with_capacity(w.steps / self.sample_every + 1);
            for k in 0..w.steps {
                let cmd = &s[w.start + k].tau_cmd_nm;
                if a.tick(cmd).is_err() || b.tick(cmd).is_err() {
                    break;
                }
                if (k + 1) % self.sample_every != 0 {
                    continue;
                }
                let (mc, mq) = noisy_measurement(a.state(), n, &mut g);
                out.push(residual(b.state(), &mc, &mq, &self.scale));
            }
            Ok(out)
        };
        let go = || {
            which
                .par_iter()
                .map(|&wi| run(wi))
                .collect::<Result<Vec<_>>>()
        };
        match rayon::ThreadPoolBuilder::new()
            .num_threads(self.settings.threads.max(1))
            .build()
        {
            Ok(pool) => pool.install(go),
            Err(_) => go(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn savitzky_golay_weights_keep_quadratics() {
        for m in [2, 6, 10] {
            let w = sg_weights(m);
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            // A quadratic's centre value is reproduced exactly.
            let f = |k: f64| 0.3 - 1.7 * k + 0.25 * k * k;
            let v: f64 = w
                .iter()
                .enumerate()
                .map(|(i, wi)| wi * f(i as f64 - m as f64))
                .sum();
            assert!((v - f(0.0)).abs() < 1e-10, "m {m}: {v}");
        }
    }

    #[test]
    fn noise_estimate_recovers_white_noise_on_a_smooth_signal() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let n = Normal::new(0.0, 0.01).unwrap();
        let samples: Vec<Sample> = (0..4000)
            .map(|k| {
                let t = k as f64 * 0.001;
                let mut s = Sample::at_rest(t, [0.0, 0.0, 0.27], [0.0; NUM_JOINTS]);
                s.q_rad[3] = (2.0 * t).sin() + n.sample(&mut rng);
                s
            })
            .collect();
        let sigma = estimate_noise(&samples);
        assert!((sigma[3] - 0.01).abs() < 0.001, "{}", sigma[3]);
        assert!(sigma[4] < 1e-9);
    }

    /// White orientation noise (a small rotation about a random axis, 2e-3 rad per axis) on a
    /// slowly turning trunk is estimated per axis within 10 %.
    #[test]
    fn noise_estimate_recovers_orientation_noise() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let n = Normal::new(0.0, 2.0e-3).unwrap();
        let samples: Vec<Sample> = (0..4000)
            .map(|k| {
                let t = k as f64 * 0.001;
                let mut s = Sample::at_rest(t, [0.0, 0.0, 0.27], [0.0; NUM_JOINTS]);
                let truth = UnitQuaternion::from_euler_angles(0.1 * t.sin(), 0.3 * t, 0.0);
                let d = Vector3::new(n.sample(&mut rng), n.sample(&mut rng), n.sample(&mut rng));
                let q = truth * UnitQuaternion::from_scaled_axis(d);
                s.base_quat_wxyz = [q.w, q.i, q.j, q.k];
                s
            })
            .collect();
        let sigma = estimate_noise(&samples);
        for (axis, s) in sigma[27..30].iter().enumerate() {
            assert!((s - 2.0e-3).abs() < 2.0e-4, "axis {axis}: {s}");
        }
    }
}
