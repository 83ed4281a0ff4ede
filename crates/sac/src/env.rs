//! The environment interface the agent trains on (implemented by the jump env).

/// The result of one environment step.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// Observation after the step (`observation_dim` values).
    pub obs: Vec<f64>,
    /// Reward of the transition.
    pub reward: f64,
    /// The episode ended in a terminal state of the MDP (fall, goal): the value of `obs` is zero
    /// and the update does not bootstrap from it.
    pub terminated: bool,
    /// The episode was cut for a reason outside the MDP (time limit): the update still
    /// bootstraps from `obs`.
    pub truncated: bool,
    /// The environment could not simulate the step faithfully (e.g. its physics became
    /// unstable) and ended the episode. The transition is stored like any other end; the
    /// trainer counts such episodes and marks them in `episodes.csv` (column `failed`).
    pub failed: bool,
}

/// An episodic environment with continuous observations and actions.
///
/// Actions are normalized: every component lies in `[-1, 1]` (the squashed policy's range); the
/// environment maps them to its physical units. Observations are raw values; the agent can
/// normalize them (see `SacSettings::normalize_observations`).
pub trait Env {
    /// Error type of the environment (e.g. a simulator failure).
    type Error: std::error::Error + Send + Sync + 'static;

    /// What the environment is and is for (e.g. `jump/a1`: the jump task on the robot `a1`),
    /// recorded in checkpoints and policy files: resuming a run, or loading a policy, for an
    /// environment of another id is refused. Empty (the default): not recorded, not checked.
    fn id(&self) -> String {
        String::new()
    }

    /// Length of an observation vector.
    fn observation_dim(&self) -> usize;

    /// Length of an action vector.
    fn action_dim(&self) -> usize;

    /// Starts a new episode; the same `seed` must give the same initial state.
    ///
    /// # Errors
    /// Whatever the environment cannot do.
    fn reset(&mut self, seed: u64) -> Result<Vec<f64>, Self::Error>;

    /// Applies `action` (`action_dim` values in `[-1, 1]`) and advances one step.
    ///
    /// # Errors
    /// Whatever the environment cannot do.
    fn step(&mut self, action: &[f64]) -> Result<Step, Self::Error>;
}
