//! The deterministic policy for evaluation, and its export format.
//!
//! A policy file is a checkpoint container (see [`crate::checkpoint`]) of kind `policy` whose
//! header body is
//! `{"obs_dim", "act_dim", "sizes": [obs_dim, h1, .., 2*act_dim], "activation": "tanh"|"relu",
//! "normalizer": null | {"count", "clip"}}` and whose arrays are `actor` (`f32`, the flat MLP
//! parameters: per layer the `n_in x n_out` weight matrix in column-major order, i.e. `W[i, j]`
//! at `i + j * n_in`, then the `n_out` biases) and, with a normalizer, `norm_mean` and `norm_m2`
//! (`f64`, `obs_dim` each). The action for an observation `o` is: `x = clip((o - mean) /
//! sqrt(m2 / count + 1e-8), -clip, clip)` if there is a normalizer, then
//! `h = act(x W1 + b1)`, ..., `y = h W_L + b_L`, and `action = tanh(y[..act_dim])` (the remaining
//! `act_dim` outputs are the log-std, unused for evaluation).

use std::path::Path;

use faer::Par;
use serde::{Deserialize, Serialize};

use crate::checkpoint::{self, ArrayRef};
use crate::mlp::{Activation, Mlp, MlpCache};
use crate::normalizer::{NormMeta, ObsNormalizer};
use crate::{Error, Result, squashed};

/// A deterministic policy: `obs -> tanh(mean(obs))`, actions in `[-1, 1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Policy {
    actor: Mlp<f32>,
    act_dim: usize,
    normalizer: Option<ObsNormalizer>,
    /// The environment the policy was trained for ([`crate::Env::id`]; empty: not recorded).
    env_id: String,
    /// The normalizer's `(mean, 1 / std)`, computed once so that inference does not allocate.
    scale: Option<(Vec<f64>, Vec<f64>)>,
}

/// Buffers of [`Policy::act_into`], sized by [`Policy::scratch`]; with them, inference does not
/// allocate.
#[derive(Clone, Debug, Default)]
pub struct PolicyScratch {
    obs: Vec<f64>,
    x: Vec<f32>,
    cache: MlpCache<f32>,
    action: Vec<f32>,
}

#[derive(Serialize, Deserialize)]
struct PolicyMeta {
    obs_dim: usize,
    act_dim: usize,
    sizes: Vec<usize>,
    activation: Activation,
    normalizer: Option<NormMeta>,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    env_id: String,
}

impl Policy {
    pub(crate) fn new(actor: Mlp<f32>, act_dim: usize, normalizer: Option<ObsNormalizer>) -> Self {
        let scale = normalizer.as_ref().map(ObsNormalizer::scale);
        Self {
            actor,
            act_dim,
            normalizer,
            env_id: String::new(),
            scale,
        }
    }

    /// The policy, recorded as trained for environment `id` ([`crate::Env::id`]).
    #[must_use]
    pub fn with_env_id(mut self, id: impl Into<String>) -> Self {
        self.env_id = id.into();
        self
    }

    /// The environment the policy was trained for (empty: the file does not record it).
    pub fn env_id(&self) -> &str {
        &self.env_id
    }

    /// Checks that the policy (loaded from `path`) may run on environment `id`: refused when
    /// both are recorded and differ.
    ///
    /// # Errors
    /// [`Error::OtherEnvironment`] naming both.
    pub fn check_env_id(&self, id: &str, path: &Path) -> Result<()> {
        if self.env_id.is_empty() || id.is_empty() || self.env_id == id {
            return Ok(());
        }
        Err(Error::OtherEnvironment {
            path: path.to_path_buf(),
            recorded: self.env_id.clone(),
            found: id.to_owned(),
        })
    }

    /// A policy from an actor network (`obs_dim -> 2 * act_dim`: the means, then the log-stds)
    /// and an optional observation normalizer.
    ///
    /// # Errors
    /// [`Error::ShapeMismatch`] if the actor's output is not `2 * act_dim` wide, `act_dim` is 0,
    /// or the normalizer's width is not the actor's input width.
    pub fn from_parts(
        actor: Mlp<f32>,
        act_dim: usize,
        normalizer: Option<ObsNormalizer>,
    ) -> Result<Self> {
        if act_dim == 0 || actor.n_out() != 2 * act_dim {
            return Err(Error::ShapeMismatch {
                what: "policy network output width",
                found: actor.n_out().to_string(),
                expected: format!("2 x {act_dim} (act_dim > 0)"),
            });
        }
        if let Some(n) = &normalizer {
            let (m, s) = (n.mean.len(), n.m2.len());
            if m != actor.n_in() || s != actor.n_in() {
                return Err(Error::ShapeMismatch {
                    what: "normalizer width",
                    found: format!("mean {m}, m2 {s}"),
                    expected: actor.n_in().to_string(),
                });
            }
        }
        Ok(Self::new(actor, act_dim, normalizer))
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.actor.n_in()
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// The actor network.
    pub fn actor(&self) -> &Mlp<f32> {
        &self.actor
    }

    /// The observation normalizer, if the policy has one.
    pub fn normalizer(&self) -> Option<&ObsNormalizer> {
        self.normalizer.as_ref()
    }

    /// The deterministic action for `obs`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for a wrongly sized observation.
    pub fn act(&self, obs: &[f64]) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.act_dim];
        self.act_into(obs, &mut out, &mut PolicyScratch::default())?;
        Ok(out)
    }

    /// Buffers for [`Policy::act_into`], sized for this policy.
    pub fn scratch(&self) -> PolicyScratch {
        let mut s = PolicyScratch {
            obs: Vec::with_capacity(self.obs_dim()),
            x: Vec::with_capacity(self.obs_dim()),
            cache: MlpCache::new(),
            action: vec![0.0; self.act_dim],
        };
        // One pass sizes the network's layer buffers.
        let zeros = vec![0.0; self.obs_dim()];
        let mut out = vec![0.0; self.act_dim];
        let _ = self.act_into(&zeros, &mut out, &mut s);
        s
    }

    /// [`Policy::act`] into `out` (`act_dim` values), with buffers from [`Policy::scratch`]: the
    /// same numbers, and no allocation once the buffers are sized.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for a wrongly sized observation or output.
    pub fn act_into(
        &self,
        obs: &[f64],
        out: &mut [f64],
        scratch: &mut PolicyScratch,
    ) -> Result<()> {
        if obs.len() != self.obs_dim() {
            return Err(Error::LengthMismatch {
                what: "observation",
                expected: self.obs_dim(),
                got: obs.len(),
            });
        }
        if out.len() != self.act_dim {
            return Err(Error::LengthMismatch {
                what: "action",
                expected: self.act_dim,
                got: out.len(),
            });
        }
        let s = scratch;
        s.obs.clear();
        s.obs.extend_from_slice(obs);
        if let (Some(n), Some((mean, inv))) = (&self.normalizer, &self.scale) {
            n.normalize_with(&mut s.obs, mean, inv);
        }
        s.x.clear();
        s.x.extend(s.obs.iter().map(|&v| v as f32));
        let head = self.actor.forward(&s.x, 1, &mut s.cache, Par::Seq);
        s.action.resize(self.act_dim, 0.0);
        squashed::deterministic(head, 1, &mut s.action);
        for (o, &a) in out.iter_mut().zip(&s.action) {
            *o = f64::from(a);
        }
        Ok(())
    }

    /// Writes the policy file (format in the module docs) atomically.
    ///
    /// # Errors
    /// [`Error::Io`].
    pub fn save(&self, path: &Path) -> Result<()> {
        let meta = PolicyMeta {
            obs_dim: self.obs_dim(),
            act_dim: self.act_dim,
            sizes: self.actor.sizes().to_vec(),
            activation: self.actor.activation(),
            normalizer: self.normalizer.as_ref().map(|n| NormMeta {
                count: n.count,
                clip: n.clip,
            }),
            env_id: self.env_id.clone(),
        };
        let mut arrays = vec![("actor", ArrayRef::F32(self.actor.params()))];
        if let Some(n) = &self.normalizer {
            arrays.push(("norm_mean", ArrayRef::F64(&n.mean)));
            arrays.push(("norm_m2", ArrayRef::F64(&n.m2)));
        }
        checkpoint::write(path, "policy", &meta, &arrays)
    }

    /// Loads a policy file.
    ///
    /// # Errors
    /// [`Error::NotACheckpoint`], [`Error::UnsupportedVersion`], [`Error::CorruptCheckpoint`],
    /// [`Error::WrongCheckpointKind`], [`Error::ShapeMismatch`], [`Error::Io`].
    pub fn load(path: &Path) -> Result<Self> {
        let (meta, mut r) = checkpoint::open::<PolicyMeta>(path, "policy")?;
        let s = &meta.sizes;
        let n_out = meta.act_dim.checked_mul(2);
        if s.len() < 2 || s[0] != meta.obs_dim || s.last().copied() != n_out {
            return Err(Error::ShapeMismatch {
                what: "policy network sizes",
                found: format!("{s:?}"),
                expected: format!("[{}, .., 2 x {}]", meta.obs_dim, meta.act_dim),
            });
        }
        let n = Mlp::<f32>::checked_param_count(s).ok_or_else(|| Error::ShapeMismatch {
            what: "policy network sizes",
            found: format!("{s:?}"),
            expected: "widths whose parameter count fits in memory".into(),
        })?;
        let params = r.f32("actor", n)?;
        let actor = Mlp::from_params(s, meta.activation, params)?;
        let normalizer = match meta.normalizer {
            Some(nm) => Some(ObsNormalizer {
                count: nm.count,
                mean: r.f64("norm_mean", meta.obs_dim)?,
                m2: r.f64("norm_m2", meta.obs_dim)?,
                clip: nm.clip,
            }),
            None => None,
        };
        r.finish()?;
        Ok(Self::new(actor, meta.act_dim, normalizer).with_env_id(meta.env_id))
    }

    /// Loads a policy file and checks it fits an environment.
    ///
    /// # Errors
    /// As [`Policy::load`], and [`Error::ShapeMismatch`] for other dimensions.
    pub fn load_for(path: &Path, obs_dim: usize, act_dim: usize) -> Result<Self> {
        let p = Self::load(path)?;
        for (what, found, expected) in [
            ("observation dimension", p.obs_dim(), obs_dim),
            ("action dimension", p.act_dim(), act_dim),
        ] {
            if found != expected {
                return Err(Error::ShapeMismatch {
                    what,
                    found: found.to_string(),
                    expected: expected.to_string(),
                });
            }
        }
        Ok(p)
    }
}
