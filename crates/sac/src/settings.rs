//! Tunables of the agent and of the training loop (TOML-loadable).

use serde::{Deserialize, Serialize};

use crate::{Activation, Error, Result};

/// SAC hyper-parameters; the defaults are the paper's Table II (2 x 512 tanh networks, Adam
/// 3e-4, gamma 0.99, buffer 1e6, 1000 initial random steps, batch 64, tau 0.005, target update
/// every step, one gradient step per environment step) plus Stable-Baselines3's choices for what
/// the table leaves open (alpha learned from 1.0 against -dim(A), log-std in [-20, 2]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SacSettings {
    /// Hidden layer widths (all networks).
    pub hidden_sizes: Vec<usize>,
    /// Hidden nonlinearity.
    pub activation: Activation,
    /// Adam learning rate (the critics and alpha, and the actor unless `actor_learning_rate`).
    pub learning_rate: f64,
    /// The actor's own Adam learning rate; `None` (default) uses `learning_rate`. Adam moves every
    /// weight by about the learning rate per update whatever the gradient's size, so while the
    /// critics are still poor a smaller actor rate keeps a residual policy near its start.
    pub actor_learning_rate: Option<f64>,
    /// Discount factor.
    pub gamma: f64,
    /// Factor on every reward in the critics' target, `y = reward_scale r + gamma V(s')` (default
    /// 1, the paper's unscaled reward). The critics then learn `reward_scale` times the soft
    /// return, and `critic_loss`/`mean_q` are in those units. The greedy policy is the same for
    /// any scale, but the entropy bonus weighs `1 / reward_scale` times more against the reward
    /// for the same alpha; with `learn_alpha` the temperature adapts to the target entropy
    /// either way. Use it when the returns span hundreds: the critics' output layer starts
    /// near 0 and Adam moves each weight by about the learning rate per update, so a critic
    /// fitting returns of -400..100 spends thousands of updates growing its output before it
    /// fits the actions' effect (measured on jump-env's bandit configs).
    pub reward_scale: f64,
    /// Weight `c` of a penalty `c/2 * mean over the batch of |mu(s)|^2` on the actor's mean
    /// before the tanh, added to the actor loss (default 0: the paper's SAC has none; the
    /// original SAC implementation of Haarnoja et al. regularised the mean with 1e-3). When the
    /// critics do not yet tell the actions apart, nothing stops the means from drifting out to
    /// where the tanh saturates, at the bounds of the action box, and a residual policy then sits
    /// at its largest corrections; the penalty pulls them back towards the zero action, which
    /// for a residual policy is the working controller.
    pub mean_penalty: f64,
    /// Replay capacity in transitions.
    pub buffer_size: usize,
    /// Environment steps before learning starts; their actions are uniformly random, or drawn
    /// from the initial policy when `random_initial_actions` is false.
    pub learning_starts: u64,
    /// Draw the first `learning_starts` actions uniformly from `[-1, 1]` (Stable-Baselines3's
    /// choice, the default). With `false` they come from the initial policy, which with
    /// `initial_log_std` set explores around the zero action instead of the whole range.
    pub random_initial_actions: bool,
    /// `None` (default): the actor's output layer is initialised like the others (PyTorch's
    /// `nn.Linear`), so the initial policy's mean actions depend on the observation and spread
    /// over the range. `Some(s)`: its weights are scaled by [`HEAD_INIT_SCALE`] and its biases set
    /// to 0 (means) and `s` (log-std), so the initial policy is close to `N(0, exp(s))` before the
    /// tanh for every observation. For a residual policy, whose zero action is a working
    /// controller (jump-env's foot offsets), training then starts from that controller rather
    /// than from random offsets.
    pub initial_log_std: Option<f64>,
    /// Hold the exploration noise for a whole episode: the standard-normal draw `eps` of the
    /// squashed Gaussian `tanh(mean(s) + std(s) eps)` is drawn once at each episode start and
    /// reused at every step, instead of afresh per step (default `false`, SAC's usual per-step
    /// noise). Each action is still a sample of the policy at its state, so the updates are
    /// unchanged; only the exploration is correlated in time, as in state-dependent exploration
    /// (gSDE, Raffin et al. 2021) resampled per episode. For a residual policy whose useful
    /// corrections are consistent over an episode (jump-env's foot offsets, where fresh offsets
    /// every 20 ms mostly spoil the jump) it explores like a search over whole-episode offsets.
    pub episode_noise: bool,
    /// Mini-batch size.
    pub batch_size: usize,
    /// Target smoothing coefficient.
    pub tau: f64,
    /// Gradient steps between target updates.
    pub target_update_interval: u64,
    /// Gradient steps per training round.
    pub gradient_steps: usize,
    /// Environment steps per training round.
    pub train_freq: u64,
    /// Initial entropy temperature.
    pub initial_alpha: f64,
    /// Learn alpha (else keep `initial_alpha`).
    pub learn_alpha: bool,
    /// Target entropy; `None` means `-dim(A)`.
    pub target_entropy: Option<f64>,
    /// Lower clamp of the policy log-std.
    pub log_std_min: f64,
    /// Upper clamp of the policy log-std.
    pub log_std_max: f64,
    /// Normalize observations with running mean/std (statistics saved in checkpoints).
    pub normalize_observations: bool,
    /// Clip of normalized observations.
    pub obs_clip: f64,
    /// Threads for the network math (1 = sequential). Results are bit-identical for the same
    /// seed and thread count.
    pub threads: usize,
}

impl Default for SacSettings {
    fn default() -> Self {
        Self {
            hidden_sizes: vec![512, 512],
            activation: Activation::Tanh,
            learning_rate: 3e-4,
            actor_learning_rate: None,
            gamma: 0.99,
            reward_scale: 1.0,
            mean_penalty: 0.0,
            buffer_size: 1_000_000,
            learning_starts: 1000,
            random_initial_actions: true,
            initial_log_std: None,
            episode_noise: false,
            batch_size: 64,
            tau: 0.005,
            target_update_interval: 1,
            gradient_steps: 1,
            train_freq: 1,
            initial_alpha: 1.0,
            learn_alpha: true,
            target_entropy: None,
            log_std_min: -20.0,
            log_std_max: 2.0,
            normalize_observations: false,
            obs_clip: 10.0,
            threads: 1,
        }
    }
}

/// Most hidden layers a network may have.
pub const MAX_HIDDEN_LAYERS: usize = 8;
/// Widest hidden layer (8 layers of this width are about 470 MB per network in `f32`).
pub const MAX_HIDDEN_WIDTH: usize = 4096;
/// Largest replay capacity in transitions; the trainer also checks the buffer's size at
/// capacity against the machine's memory.
pub const MAX_BUFFER_SIZE: usize = 100_000_000;
/// Largest mini-batch.
pub const MAX_BATCH_SIZE: usize = 65_536;
/// Most gradient steps per training round.
pub const MAX_GRADIENT_STEPS: usize = 10_000;
/// Most threads for the network math (more than any machine this runs on has cores; a count
/// above the machine's cores still gives the same results, only slower).
pub const MAX_THREADS: usize = 256;
/// Most episodes of one evaluation.
pub const MAX_EVAL_EPISODES: usize = 100_000;
/// Most parallel environments of a trainer (one thread each; far more than a machine has
/// cores, and a bound on the threads and memory an absurd setting would ask for).
pub const MAX_ENVS: usize = 256;
/// Longest moving window of the progress report's mean return.
pub const MAX_MEAN_RETURN_WINDOW: usize = 1_000_000;

/// Factor on the actor's output-layer weights when [`SacSettings::initial_log_std`] is set:
/// small enough that the initial means are near zero for normalized observations, not zero so
/// that the first gradients reach the hidden layers.
pub const HEAD_INIT_SCALE: f64 = 0.01;

fn invalid(name: &'static str, reason: impl Into<String>) -> Error {
    Error::InvalidSetting {
        name,
        reason: reason.into(),
    }
}

impl SacSettings {
    /// Parses TOML (unknown fields are an error; missing ones take the defaults) and validates.
    ///
    /// # Errors
    /// [`Error::Toml`] or [`Error::InvalidSetting`].
    pub fn from_toml_str(s: &str) -> Result<Self> {
        let v: Self = toml::from_str(s).map_err(|source| Error::Toml { source })?;
        v.validate()?;
        Ok(v)
    }

    /// Checks every value's range.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] naming the first bad setting.
    pub fn validate(&self) -> Result<()> {
        if self.hidden_sizes.is_empty()
            || self.hidden_sizes.len() > MAX_HIDDEN_LAYERS
            || !self
                .hidden_sizes
                .iter()
                .all(|w| (1..=MAX_HIDDEN_WIDTH).contains(w))
        {
            return Err(invalid(
                "hidden_sizes",
                format!(
                    "{:?}: needs 1 to {MAX_HIDDEN_LAYERS} layers, each 1 to {MAX_HIDDEN_WIDTH} wide",
                    self.hidden_sizes
                ),
            ));
        }
        let pos = |name, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(invalid(name, "must be > 0"))
            }
        };
        pos("learning_rate", self.learning_rate)?;
        if let Some(lr) = self.actor_learning_rate {
            pos("actor_learning_rate", lr)?;
        }
        pos("initial_alpha", self.initial_alpha)?;
        pos("reward_scale", self.reward_scale)?;
        pos("obs_clip", self.obs_clip)?;
        if !(self.mean_penalty.is_finite() && self.mean_penalty >= 0.0) {
            return Err(invalid("mean_penalty", "must be finite and >= 0"));
        }
        if let Some(s) = self.initial_log_std
            && !(s.is_finite() && (self.log_std_min..=self.log_std_max).contains(&s))
        {
            return Err(invalid(
                "initial_log_std",
                format!(
                    "{s} must be finite and within [log_std_min, log_std_max] = [{}, {}]",
                    self.log_std_min, self.log_std_max
                ),
            ));
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(invalid("gamma", "must be in [0, 1]"));
        }
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return Err(invalid("tau", "must be in (0, 1]"));
        }
        for (name, v, max) in [
            ("buffer_size", self.buffer_size, MAX_BUFFER_SIZE),
            ("batch_size", self.batch_size, MAX_BATCH_SIZE),
            ("gradient_steps", self.gradient_steps, MAX_GRADIENT_STEPS),
            ("threads", self.threads, MAX_THREADS),
        ] {
            if !(1..=max).contains(&v) {
                return Err(invalid(name, format!("{v}: must be in 1..={max}")));
            }
        }
        if self.target_update_interval == 0 || self.train_freq == 0 {
            return Err(invalid("target_update_interval/train_freq", "must be >= 1"));
        }
        if self.log_std_min.partial_cmp(&self.log_std_max) != Some(std::cmp::Ordering::Less) {
            return Err(invalid("log_std_min", "must be below log_std_max"));
        }
        if self.target_entropy.is_some_and(|t| !t.is_finite()) {
            return Err(invalid("target_entropy", "must be finite"));
        }
        Ok(())
    }
}

/// Tunables of [`crate::Trainer`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainSettings {
    /// Environment steps to train for.
    pub total_steps: u64,
    /// Deterministic evaluation every this many environment steps (at the next episode end);
    /// 0 disables periodic evaluation.
    pub eval_every_steps: u64,
    /// Episodes per evaluation.
    pub eval_episodes: usize,
    /// Checkpoint every this many environment steps (at the next episode end, so that a resumed
    /// run continues exactly); 0 keeps only the final checkpoint.
    pub checkpoint_every_steps: u64,
    /// Include the replay buffer in checkpoints (needed for an exact resume; large).
    pub save_replay_buffer: bool,
    /// Observer progress report interval in environment steps.
    pub progress_every_steps: u64,
    /// Loss log (`losses.csv`) interval in gradient updates (rows are window means).
    pub log_losses_every_updates: u64,
    /// Episodes in the moving mean return of the progress report.
    pub mean_return_window: usize,
    /// Environments stepped in parallel, one thread each (the trainer then needs this many
    /// environments). Each round steps every environment once, in a fixed order, and then does
    /// the updates due for those steps, so a run is reproducible for a given count, and a resume
    /// continues exactly with the same count. Evaluations and checkpoints wait until every
    /// environment has finished its episode.
    pub num_envs: usize,
}

impl Default for TrainSettings {
    fn default() -> Self {
        Self {
            total_steps: 1_000_000,
            eval_every_steps: 10_000,
            eval_episodes: 10,
            checkpoint_every_steps: 10_000,
            save_replay_buffer: true,
            progress_every_steps: 1000,
            log_losses_every_updates: 1000,
            mean_return_window: 20,
            num_envs: 1,
        }
    }
}

impl TrainSettings {
    /// Parses TOML (unknown fields are an error) and validates.
    ///
    /// # Errors
    /// [`Error::Toml`] or [`Error::InvalidSetting`].
    pub fn from_toml_str(s: &str) -> Result<Self> {
        let v: Self = toml::from_str(s).map_err(|source| Error::Toml { source })?;
        v.validate()?;
        Ok(v)
    }

    /// Checks every value's range.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] naming the first bad setting.
    pub fn validate(&self) -> Result<()> {
        if self.eval_every_steps > 0 && self.eval_episodes == 0 {
            return Err(invalid(
                "eval_episodes",
                "must be >= 1 when evaluation is on",
            ));
        }
        if self.progress_every_steps == 0 || self.log_losses_every_updates == 0 {
            return Err(invalid(
                "progress_every_steps/log_losses_every_updates",
                "must be >= 1",
            ));
        }
        if !(1..=MAX_MEAN_RETURN_WINDOW).contains(&self.mean_return_window) {
            return Err(invalid(
                "mean_return_window",
                format!(
                    "{}: must be in 1..={MAX_MEAN_RETURN_WINDOW}",
                    self.mean_return_window
                ),
            ));
        }
        if !(1..=MAX_ENVS).contains(&self.num_envs) {
            return Err(invalid(
                "num_envs",
                format!("{}: must be in 1..={MAX_ENVS}", self.num_envs),
            ));
        }
        if self.eval_episodes > MAX_EVAL_EPISODES {
            return Err(invalid(
                "eval_episodes",
                format!(
                    "{}: must be at most {MAX_EVAL_EPISODES}",
                    self.eval_episodes
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_table_ii() {
        let s = SacSettings::default();
        assert_eq!(s.hidden_sizes, [512, 512]);
        assert_eq!(s.activation, Activation::Tanh);
        assert_eq!((s.learning_rate, s.gamma, s.tau), (3e-4, 0.99, 0.005));
        assert_eq!(
            (s.buffer_size, s.learning_starts, s.batch_size),
            (1_000_000, 1000, 64)
        );
        assert_eq!((s.target_update_interval, s.gradient_steps), (1, 1));
        s.validate().unwrap();
    }

    #[test]
    fn toml_round_trip_and_unknown_fields() {
        let s = SacSettings::from_toml_str("batch_size = 256\nactivation = \"relu\"\n").unwrap();
        assert_eq!(s.batch_size, 256);
        assert_eq!(s.activation, Activation::Relu);
        assert_eq!(s.gamma, 0.99);
        let e = SacSettings::from_toml_str("batch_szie = 3").unwrap_err();
        assert!(e.to_string().contains("TOML") && matches!(e, Error::Toml { .. }));
        let e = SacSettings::from_toml_str("tau = 0.0").unwrap_err();
        assert!(matches!(e, Error::InvalidSetting { name: "tau", .. }));
        for (name, bad) in [
            ("reward_scale", ["0.0", "-0.01", "nan"]),
            ("mean_penalty", ["-0.001", "nan", "inf"]),
        ] {
            for bad in bad {
                let e = SacSettings::from_toml_str(&format!("{name} = {bad}")).unwrap_err();
                assert!(
                    matches!(e, Error::InvalidSetting { name: n, .. } if n == name),
                    "{name} = {bad}: {e}"
                );
            }
        }
        let ok = SacSettings::from_toml_str("reward_scale = 0.01\nmean_penalty = 0.001").unwrap();
        assert_eq!((ok.reward_scale, ok.mean_penalty), (0.01, 0.001));
        let back = SacSettings::from_toml_str(&toml::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
        assert!(TrainSettings::from_toml_str("total_stepz = 1").is_err());
    }

    /// Sizes that would exhaust the machine are refused with the setting's name and its range.
    #[test]
    fn sizes_and_threads_have_upper_bounds() {
        for (text, name) in [
            ("threads = 100000", "threads"),
            ("hidden_sizes = [65536, 65536]", "hidden_sizes"),
            (
                "hidden_sizes = [64, 64, 64, 64, 64, 64, 64, 64, 64]",
                "hidden_sizes",
            ),
            ("batch_size = 1000000000000", "batch_size"),
            ("buffer_size = 1000000000000", "buffer_size"),
            ("gradient_steps = 1000000", "gradient_steps"),
        ] {
            let e = SacSettings::from_toml_str(text).unwrap_err();
            assert!(
                matches!(e, Error::InvalidSetting { name: n, .. } if n == name),
                "{text}: {e}"
            );
            assert!(
                e.to_string().contains("must be") || e.to_string().contains("needs"),
                "{e}"
            );
        }
        let ok = SacSettings::from_toml_str("threads = 256\nhidden_sizes = [4096]").unwrap();
        assert_eq!(ok.threads, MAX_THREADS);
        for (text, name) in [
            ("eval_episodes = 1000000000000000", "eval_episodes"),
            ("mean_return_window = 100000000", "mean_return_window"),
        ] {
            let e = TrainSettings::from_toml_str(text).unwrap_err();
            assert!(
                matches!(e, Error::InvalidSetting { name: n, .. } if n == name),
                "{text}: {e}"
            );
        }
    }
}
