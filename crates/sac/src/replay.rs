//! Uniform experience replay (a ring buffer of `f32` transitions, grown on demand up to its
//! capacity).

use crate::{Batch, Error, Result, Rng};

/// Per-component `(mean, 1/std, clip)` applied to observations while a batch is gathered.
pub type ObsScale<'a> = Option<(&'a [f64], &'a [f64], f64)>;

/// A ring buffer of transitions `(obs, action, reward, next_obs, terminated)`.
///
/// Memory grows with the number of stored transitions: `4 * (2 obs_dim + act_dim + 2)` bytes per
/// transition (5.7 kB for the jump policy's 700/12), up to `capacity` transitions.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayBuffer {
    obs_dim: usize,
    act_dim: usize,
    capacity: usize,
    len: usize,
    next: usize,
    pub(crate) obs: Vec<f32>,
    pub(crate) next_obs: Vec<f32>,
    pub(crate) action: Vec<f32>,
    pub(crate) reward: Vec<f32>,
    pub(crate) terminated: Vec<f32>,
}

impl ReplayBuffer {
    /// An empty buffer for `capacity` transitions (nothing is allocated up front).
    pub fn new(obs_dim: usize, act_dim: usize, capacity: usize) -> Self {
        Self {
            obs_dim,
            act_dim,
            capacity: capacity.max(1),
            len: 0,
            next: 0,
            obs: Vec::new(),
            next_obs: Vec::new(),
            action: Vec::new(),
            reward: Vec::new(),
            terminated: Vec::new(),
        }
    }

    /// Rebuilds a buffer from its parts (checkpoint loading).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn from_parts(
        obs_dim: usize,
        act_dim: usize,
        capacity: usize,
        next: usize,
        obs: Vec<f32>,
        next_obs: Vec<f32>,
        action: Vec<f32>,
        reward: Vec<f32>,
        terminated: Vec<f32>,
    ) -> Result<Self> {
        let len = reward.len();
        let check = |what, expected: usize, got: usize| {
            if expected == got {
                Ok(())
            } else {
                Err(Error::LengthMismatch {
                    what,
                    expected,
                    got,
                })
            }
        };
        check("replay observations", len * obs_dim, obs.len())?;
        check("replay next observations", len * obs_dim, next_obs.len())?;
        check("replay actions", len * act_dim, action.len())?;
        check("replay terminated flags", len, terminated.len())?;
        if len > capacity || next > len || (len < capacity && next != len) {
            return Err(Error::LengthMismatch {
                what: "replay ring position",
                expected: len.min(capacity),
                got: next,
            });
        }
        Ok(Self {
            obs_dim,
            act_dim,
            capacity,
            len,
            next,
            obs,
            next_obs,
            action,
            reward,
            terminated,
        })
    }

    /// Stored transitions.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Maximum number of transitions.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Index the next transition is written to.
    pub fn write_position(&self) -> usize {
        self.next
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Stores one transition, overwriting the oldest when full. `terminated` must be the MDP
    /// termination only (not a time-limit truncation).
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for wrongly sized vectors.
    pub fn push(
        &mut self,
        obs: &[f64],
        action: &[f64],
        reward: f64,
        next_obs: &[f64],
        terminated: bool,
    ) -> Result<()> {
        for (what, expected, got) in [
            ("observation", self.obs_dim, obs.len()),
            ("next observation", self.obs_dim, next_obs.len()),
            ("action", self.act_dim, action.len()),
        ] {
            if expected != got {
                return Err(Error::LengthMismatch {
                    what,
                    expected,
                    got,
                });
            }
        }
        let (od, ad, i) = (self.obs_dim, self.act_dim, self.next);
        let cvt = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<_>>();
        if self.len < self.capacity {
            self.obs.extend(obs.iter().map(|&x| x as f32));
            self.next_obs.extend(next_obs.iter().map(|&x| x as f32));
            self.action.extend(action.iter().map(|&x| x as f32));
            self.reward.push(reward as f32);
            self.terminated.push(if terminated { 1.0 } else { 0.0 });
            self.len += 1;
        } else {
            self.obs[i * od..(i + 1) * od].copy_from_slice(&cvt(obs));
            self.next_obs[i * od..(i + 1) * od].copy_from_slice(&cvt(next_obs));
            self.action[i * ad..(i + 1) * ad].copy_from_slice(&cvt(action));
            self.reward[i] = reward as f32;
            self.terminated[i] = if terminated { 1.0 } else { 0.0 };
        }
        self.next = (self.next + 1) % self.capacity;
        Ok(())
    }

    /// Reward of stored transition `i` (in storage order).
    pub fn reward(&self, i: usize) -> Option<f32> {
        self.reward.get(i).copied()
    }

    /// Draws `indices.len()` indices uniformly (with replacement) from the stored transitions.
    pub fn sample_indices(&self, rng: &mut Rng, indices: &mut [usize]) {
        for ix in indices.iter_mut() {
            *ix = rng.below(self.len);
        }
    }

    /// Gathers the transitions `indices` into `batch` (resized as needed), normalizing the
    /// observations with `scale` if given.
    pub fn gather(&self, indices: &[usize], scale: ObsScale<'_>, batch: &mut Batch<f32>) {
        let (b, od, ad) = (indices.len(), self.obs_dim, self.act_dim);
        if batch.size != b || batch.critic_in.len() != b * (od + ad) {
            *batch = Batch::zeros(b, od, ad);
        }
        for (i, &t) in indices.iter().enumerate() {
            let o = &self.obs[t * od..(t + 1) * od];
            let no = &self.next_obs[t * od..(t + 1) * od];
            for j in 0..od {
                let (x, y) = match scale {
                    Some((m, s, c)) => (
                        ((f64::from(o[j]) - m[j]) * s[j]).clamp(-c, c) as f32,
                        ((f64::from(no[j]) - m[j]) * s[j]).clamp(-c, c) as f32,
                    ),
                    None => (o[j], no[j]),
                };
                batch.critic_in[j * b + i] = x;
                batch.next_in[j * b + i] = y;
            }
            for j in 0..ad {
                batch.critic_in[(od + j) * b + i] = self.action[t * ad + j];
            }
            batch.reward[i] = self.reward[t];
            batch.not_done[i] = 1.0 - self.terminated[t];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_is_uniform_and_in_range_after_wrap() {
        let mut buf = ReplayBuffer::new(2, 1, 10);
        for k in 0..23 {
            let x = k as f64;
            buf.push(&[x, -x], &[0.5], x, &[x + 1.0, 0.0], k % 7 == 0)
                .unwrap();
        }
        assert_eq!(buf.len(), 10);
        assert_eq!(buf.write_position(), 3);
        let mut rng = Rng::new(1);
        let mut idx = vec![0; 100_000];
        buf.sample_indices(&mut rng, &mut idx);
        let mut counts = [0usize; 10];
        for &i in &idx {
            assert!(i < 10);
            counts[i] += 1;
        }
        // Chi-square with 9 degrees of freedom: 99.9th percentile is 27.9.
        let e = 10_000.0;
        let chi2: f64 = counts.iter().map(|&c| (c as f64 - e).powi(2) / e).sum();
        assert!(chi2 < 27.9, "chi2 {chi2}, counts {counts:?}");
        // The buffer holds exactly the last 10 transitions (rewards 13..=22).
        let mut rewards: Vec<f32> = (0..10).map(|i| buf.reward(i).unwrap()).collect();
        rewards.sort_by(f32::total_cmp);
        assert_eq!(rewards, (13..23).map(|k| k as f32).collect::<Vec<_>>());
    }

    #[test]
    fn gather_lays_out_columns_and_masks_terminals() {
        let mut buf = ReplayBuffer::new(2, 1, 10);
        buf.push(&[1.0, 2.0], &[0.1], 5.0, &[3.0, 4.0], false)
            .unwrap();
        buf.push(&[6.0, 7.0], &[0.2], -1.0, &[8.0, 9.0], true)
            .unwrap();
        let mut batch = Batch::default();
        buf.gather(&[1, 0, 1], None, &mut batch);
        assert_eq!(
            batch.critic_in,
            [6.0, 1.0, 6.0, 7.0, 2.0, 7.0, 0.2, 0.1, 0.2]
        );
        assert_eq!(&batch.next_in[..6], [8.0, 3.0, 8.0, 9.0, 4.0, 9.0]);
        assert_eq!(batch.reward, [-1.0, 5.0, -1.0]);
        assert_eq!(batch.not_done, [0.0, 1.0, 0.0]);
        let (m, s) = (vec![1.0, 2.0], vec![0.5, 100.0]);
        buf.gather(&[0], Some((&m, &s, 5.0)), &mut batch);
        assert_eq!(&batch.critic_in[..2], [0.0, 0.0]);
        assert_eq!(&batch.next_in[..2], [1.0, 5.0]);
    }

    #[test]
    fn rejects_wrong_lengths() {
        let mut buf = ReplayBuffer::new(2, 1, 4);
        let e = buf
            .push(&[1.0], &[0.0], 0.0, &[1.0, 2.0], false)
            .unwrap_err();
        assert!(matches!(
            e,
            Error::LengthMismatch {
                expected: 2,
                got: 1,
                ..
            }
        ));
    }
}
