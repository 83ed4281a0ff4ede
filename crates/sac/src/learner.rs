//! The SAC gradient update on the networks, generic over the float type so that the very code the
//! agent runs in `f32` is checked against finite differences in `f64`.

use faer::Par;

use crate::adam::{Adam, AdamConfig};
use crate::mlp::{Activation, Mlp, MlpCache};
use crate::squashed::{self, LogStdBounds};
use crate::{Rng, Scalar};

/// A sampled mini-batch in the layout the update consumes.
#[derive(Clone, Debug, Default)]
pub struct Batch<T> {
    /// Samples in the batch.
    pub size: usize,
    /// `[obs | action]`, `size x (obs_dim + act_dim)`, column-major.
    pub critic_in: Vec<T>,
    /// `[next_obs | (filled by the update)]`, `size x (obs_dim + act_dim)`, column-major.
    pub next_in: Vec<T>,
    /// Rewards (`size`).
    pub reward: Vec<T>,
    /// `1 - terminated` (`size`): 0 cuts the bootstrap; truncation keeps it.
    pub not_done: Vec<T>,
}

impl<T: Scalar> Batch<T> {
    /// A zeroed batch of `size` samples.
    pub fn zeros(size: usize, obs_dim: usize, act_dim: usize) -> Self {
        let z = T::of(0.0);
        Self {
            size,
            critic_in: vec![z; size * (obs_dim + act_dim)],
            next_in: vec![z; size * (obs_dim + act_dim)],
            reward: vec![z; size],
            not_done: vec![z; size],
        }
    }
}

/// Scalar hyper-parameters of the update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpdateConfig {
    /// Discount.
    pub gamma: f64,
    /// Factor on the rewards in the critics' target.
    pub reward_scale: f64,
    /// Weight of the penalty on the actor's pre-tanh mean (see
    /// [`crate::SacSettings::mean_penalty`]).
    pub mean_penalty: f64,
    /// Target smoothing coefficient.
    pub tau: f64,
    /// Target entropy of the temperature update.
    pub target_entropy: f64,
    /// Whether alpha is learned (else fixed at its initial value).
    pub learn_alpha: bool,
    /// Log-std clamp of the policy head.
    pub log_std: LogStdBounds,
}

/// Losses and diagnostics of one update.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UpdateStats {
    /// `0.5 * (mse(Q1, y) + mse(Q2, y))`.
    pub critic_loss: f64,
    /// `mean(alpha log pi - min Q)`.
    pub actor_loss: f64,
    /// Temperature used in this update (before its own step).
    pub alpha: f64,
    /// `-mean(log_alpha (log pi + target_entropy))`.
    pub alpha_loss: f64,
    /// `-mean(log pi)` of the batch.
    pub entropy: f64,
    /// Mean of `Q1` on the batch.
    pub mean_q: f64,
}

#[derive(Clone, Debug, Default)]
struct Workspace<T> {
    actor: MlpCache<T>,
    actor_next: MlpCache<T>,
    critic: [MlpCache<T>; 2],
    target: [MlpCache<T>; 2],
    a_pi: Vec<T>,
    logp_pi: Vec<T>,
    a_next: Vec<T>,
    logp_next: Vec<T>,
    pi_in: Vec<T>,
    y: Vec<T>,
    d_q: [Vec<T>; 2],
    d_a: [Vec<T>; 2],
    d_head: Vec<T>,
    d_logp: Vec<T>,
}

/// Networks, temperature and optimizer states of SAC.
#[derive(Clone, Debug)]
pub struct Learner<T: Scalar> {
    /// Policy network: obs -> `[mean | log_std]`.
    pub actor: Mlp<T>,
    /// Twin critics: `[obs | action]` -> Q.
    pub critics: [Mlp<T>; 2],
    /// Target copies of the critics.
    pub targets: [Mlp<T>; 2],
    /// `ln alpha` (a one-element vector so that Adam applies to it).
    pub log_alpha: Vec<T>,
    /// Actor optimizer.
    pub adam_actor: Adam<T>,
    /// Critic optimizers.
    pub adam_critics: [Adam<T>; 2],
    /// Temperature optimizer.
    pub adam_alpha: Adam<T>,
    /// Update hyper-parameters.
    pub config: UpdateConfig,
    /// Standard normal noise for the policy sample at `obs` (`batch x act_dim`); filled by the
    /// caller before [`Learner::update`].
    pub eps: Vec<T>,
    /// Standard normal noise for the policy sample at `next_obs`.
    pub eps_next: Vec<T>,
    /// Actor gradient written by [`Learner::actor_loss_grad`] (the gradient checks);
    /// [`Learner::update`] does not use it.
    pub grad_actor: Vec<T>,
    /// Critic gradients written by [`Learner::critic_loss_grad`]; [`Learner::update`] does not
    /// use them.
    pub grad_critics: [Vec<T>; 2],
    obs_dim: usize,
    act_dim: usize,
    ws: Workspace<T>,
}

impl<T: Scalar> Learner<T> {
    /// Fresh networks (targets copied from the critics) and zeroed optimizer states.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        hidden: &[usize],
        activation: Activation,
        adam: AdamConfig,
        initial_alpha: f64,
        config: UpdateConfig,
        rng: &mut Rng,
    ) -> Self {
        let sizes = |n_in: usize, n_out: usize| {
            let mut s = vec![n_in];
            s.extend_from_slice(hidden);
            s.push(n_out);
            s
        };
        let actor = Mlp::new(&sizes(obs_dim, 2 * act_dim), activation, rng);
        let q_sizes = sizes(obs_dim + act_dim, 1);
        let critics = [
            Mlp::new(&q_sizes, activation, rng),
            Mlp::new(&q_sizes, activation, rng),
        ];
        let targets = critics.clone();
        let n_a = actor.params().len();
        let n_q = critics[0].params().len();
        Self {
            adam_actor: Adam::new(adam, n_a),
            adam_critics: [Adam::new(adam, n_q), Adam::new(adam, n_q)],
            adam_alpha: Adam::new(adam, 1),
            log_alpha: vec![T::of(initial_alpha.ln())],
            grad_actor: vec![T::of(0.0); n_a],
            grad_critics: [vec![T::of(0.0); n_q], vec![T::of(0.0); n_q]],
            actor,
            critics,
            targets,
            config,
            eps: Vec::new(),
            eps_next: Vec::new(),
            obs_dim,
            act_dim,
            ws: Workspace::default(),
        }
    }

    /// Re-initialises the actor's output layer so that the policy starts near `N(0, exp(log_std))`
    /// before the tanh for every observation: weights times `scale`, mean biases 0, log-std
    /// biases `log_std` (see [`crate::SacSettings::initial_log_std`]). The optimizer state is
    /// untouched (it is fresh when this is called from [`crate::Agent::new`]).
    pub fn init_actor_head(&mut self, scale: f64, log_std: f64) {
        let act_dim = self.act_dim;
        let (w, b) = self.actor.output_layer_mut();
        for v in w.iter_mut() {
            *v = T::of(v.to_f64() * scale);
        }
        for (j, v) in b.iter_mut().enumerate() {
            *v = T::of(if j < act_dim { 0.0 } else { log_std });
        }
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Current temperature `exp(log_alpha)`.
    pub fn alpha(&self) -> f64 {
        self.log_alpha[0].to_f64().exp()
    }

    /// Resizes the noise buffers for `batch` samples (contents unspecified).
    pub fn prepare_noise(&mut self, batch: usize) {
        self.eps.resize(batch * self.act_dim, T::of(0.0));
        self.eps_next.resize(batch * self.act_dim, T::of(0.0));
    }

    /// Multiply-adds of the matrix products of one [`Learner::update`] with batch `b`.
    pub fn update_macs(&self, b: usize) -> u64 {
        let a = &self.actor;
        let q = &self.critics[0];
        let s = q.sizes();
        let q_fwd = q.forward_macs(b);
        // Backward: weight gradients cost a forward; input gradients skip the first layer
        // except for the action columns.
        let q_in_grad = q_fwd - (b * s[0] * s[1]) as u64 + (b * self.act_dim * s[1]) as u64;
        let a_fwd = a.forward_macs(b);
        let a_in_grad = a_fwd - (b * a.sizes()[0] * a.sizes()[1]) as u64;
        let target = a_fwd + 2 * q_fwd;
        let critic = 2 * q_fwd + 2 * q_fwd + 2 * (q_in_grad - (b * self.act_dim * s[1]) as u64);
        let actor = a_fwd + 2 * q_fwd + 2 * q_in_grad + a_fwd + a_in_grad;
        target + critic + actor
    }

    /// Forward pass of the actor on `obs` with noise [`Learner::eps`]: fills the sampled actions
    /// and log-probabilities used by the temperature and actor losses.
    pub fn actor_forward(&mut self, obs: &[T], batch: usize, par: Par) {
        let ws = &mut self.ws;
        policy_sample(
            &self.actor,
            obs,
            batch,
            &mut ws.actor,
            &self.eps,
            self.config.log_std,
            (&mut ws.a_pi, &mut ws.logp_pi),
            par,
        );
    }

    /// Temperature loss and its gradient with respect to `log_alpha`, from the last
    /// [`Learner::actor_forward`].
    pub fn alpha_loss_grad(&self) -> (f64, f64) {
        let n = self.ws.logp_pi.len().max(1) as f64;
        let mean = self.ws.logp_pi.iter().map(|l| l.to_f64()).sum::<f64>() / n
            + self.config.target_entropy;
        (-self.log_alpha[0].to_f64() * mean, -mean)
    }

    /// Samples `a' ~ pi(.|s')` with [`Learner::eps_next`] and writes it into the action columns
    /// of `batch.next_in`.
    fn next_action(&mut self, batch: &mut Batch<T>, par: Par) {
        let (b, od) = (batch.size, self.obs_dim);
        let ws = &mut self.ws;
        policy_sample(
            &self.actor,
            &batch.next_in[..b * od],
            b,
            &mut ws.actor_next,
            &self.eps_next,
            self.config.log_std,
            (&mut ws.a_next, &mut ws.logp_next),
            par,
        );
        batch.next_in[b * od..].copy_from_slice(&ws.a_next);
    }

    /// Critic loss on `batch` with temperature `alpha`; leaves the gradients in
    /// [`Learner::grad_critics`]. Uses [`Learner::eps_next`] for the next-state action.
    pub fn critic_loss_grad(&mut self, batch: &mut Batch<T>, alpha: T, par: Par) -> f64 {
        self.next_action(batch, par);
        self.critic_loss_grad_after_next(batch, alpha, par, None)
    }

    /// [`Learner::critic_loss_grad`] once [`Learner::next_action`] has run. With a parallel
    /// `par` the two critics (and the two targets) run as parallel tasks, each sequential.
    ///
    /// `step`: `None` leaves the gradients in [`Learner::grad_critics`]; `Some(tau)` instead
    /// applies the critics' Adam steps inside their backward passes (fused, no gradient vector),
    /// together with the Polyak update of the targets when `tau` is `Some`.
    fn critic_loss_grad_after_next(
        &mut self,
        batch: &mut Batch<T>,
        alpha: T,
        par: Par,
        step: Option<Option<f64>>,
    ) -> f64 {
        let b = batch.size;
        let (parallel, inner) = split_par(par);
        let ws = &mut self.ws;
        // Soft target y = c r + gamma (1 - terminated) (min Q_targ(s', a') - alpha log pi(a'|s')).
        let [t0, t1] = &mut ws.target;
        let [n0, n1] = &self.targets;
        let x = &batch.next_in;
        join(
            parallel,
            || {
                n0.forward(x, b, t0, inner);
            },
            || {
                n1.forward(x, b, t1, inner);
            },
        );
        let (q0, q1) = (t0.output(), t1.output());
        let gamma = T::of(self.config.gamma);
        let scale = T::of(self.config.reward_scale);
        ws.y.resize(b, T::of(0.0));
        for i in 0..b {
            let next_v = q0[i].min(q1[i]) - alpha * ws.logp_next[i];
            ws.y[i] = scale * batch.reward[i] + gamma * batch.not_done[i] * next_v;
        }
        let [c0, c1] = &mut ws.critic;
        let [d0, d1] = &mut ws.d_q;
        let [m0, m1] = &mut self.critics;
        let (x, y) = (&batch.critic_in, &ws.y);
        let (out0, out1) = match step {
            None => {
                let [g0, g1] = &mut self.grad_critics;
                (CriticOut::Grad(g0), CriticOut::Grad(g1))
            }
            Some(tau) => {
                let [o0, o1] = &mut self.adam_critics;
                let [tg0, tg1] = &mut self.targets;
                (
                    CriticOut::Step {
                        adam: o0,
                        target: tau.map(|tau| (tg0.params_mut(), tau)),
                    },
                    CriticOut::Step {
                        adam: o1,
                        target: tau.map(|tau| (tg1.params_mut(), tau)),
                    },
                )
            }
        };
        let (l0, l1) = join(
            parallel,
            || critic_fit(m0, x, y, c0, d0, out0, inner),
            || critic_fit(m1, x, y, c1, d1, out1, inner),
        );
        l0 + l1
    }

    /// Actor loss at `obs` with temperature `alpha`, from the last [`Learner::actor_forward`]
    /// on the same `obs`; leaves the gradient in [`Learner::grad_actor`]. Returns the loss.
    pub fn actor_loss_grad(&mut self, obs: &[T], batch: usize, alpha: T, par: Par) -> f64 {
        self.actor_loss_grad_or_step(obs, batch, alpha, par, false)
    }

    /// [`Learner::actor_loss_grad`], or with `step` the actor's Adam step fused into its
    /// backward pass (no gradient vector).
    fn actor_loss_grad_or_step(
        &mut self,
        obs: &[T],
        batch: usize,
        alpha: T,
        par: Par,
        step: bool,
    ) -> f64 {
        let (b, od, ad) = (batch, self.obs_dim, self.act_dim);
        let (parallel, inner) = split_par(par);
        let ws = &mut self.ws;
        ws.pi_in.resize(b * (od + ad), T::of(0.0));
        ws.pi_in[..b * od].copy_from_slice(obs);
        ws.pi_in[b * od..].copy_from_slice(&ws.a_pi);
        let [c0, c1] = &mut ws.critic;
        let [m0, m1] = &self.critics;
        let x = &ws.pi_in;
        join(
            parallel,
            || {
                m0.forward(x, b, c0, inner);
            },
            || {
                m1.forward(x, b, c1, inner);
            },
        );
        let (q0, q1) = (c0.output(), c1.output());
        let (zero, neg) = (T::of(0.0), T::of(-1.0 / b as f64));
        let [d0, d1] = &mut ws.d_q;
        d0.resize(b, zero);
        d1.resize(b, zero);
        ws.d_logp.resize(b, zero);
        let mut loss = 0.0;
        for i in 0..b {
            let first = q0[i] <= q1[i];
            let q_min = if first { q0[i] } else { q1[i] };
            loss += (alpha * ws.logp_pi[i] - q_min).to_f64() / b as f64;
            d0[i] = if first { neg } else { zero };
            d1[i] = if first { zero } else { neg };
            ws.d_logp[i] = alpha * T::of(1.0 / b as f64);
        }
        let [a0, a1] = &mut ws.d_a;
        a0.resize(b * ad, zero);
        a1.resize(b * ad, zero);
        join(
            parallel,
            || m0.backward(x, c0, d0, None, Some((a0, od)), inner),
            || m1.backward(x, c1, d1, None, Some((a1, od)), inner),
        );
        for (x, &y) in a0.iter_mut().zip(a1.iter()) {
            *x += y;
        }
        ws.d_head.resize(b * 2 * ad, zero);
        squashed::sample_backward(
            ws.actor.output(),
            &self.eps,
            &ws.a_pi,
            &ws.d_a[0],
            &ws.d_logp,
            b,
            self.config.log_std,
            &mut ws.d_head,
        );
        let c = self.config.mean_penalty;
        if c > 0.0 {
            // c/2 * (1/b) sum_i |mu_i|^2; the means are the first b*ad entries of the head.
            let mu = &ws.actor.output()[..b * ad];
            let w = T::of(c / b as f64);
            let mut sq = 0.0;
            for (d, &m) in ws.d_head[..b * ad].iter_mut().zip(mu) {
                sq += m.to_f64() * m.to_f64();
                *d += w * m;
            }
            loss += 0.5 * c * sq / b as f64;
        }
        if step {
            let k = self.adam_actor.begin_step();
            self.actor.backward_step(
                obs,
                &mut ws.actor,
                &ws.d_head,
                None,
                par,
                &mut self.adam_actor,
                &k,
                None,
            );
        } else {
            self.actor.backward(
                obs,
                &mut ws.actor,
                &ws.d_head,
                Some(&mut self.grad_actor),
                None,
                par,
            );
        }
        loss
    }

    /// One SAC update in Stable-Baselines3's order: temperature step, critic step, actor step.
    /// The noise buffers ([`Learner::eps`], [`Learner::eps_next`]) must be filled for
    /// `batch.size` samples.
    ///
    /// The Adam steps of the critics and the actor (and the Polyak update of the targets) are
    /// fused into their backward passes: each 128-column block of a weight gradient is applied
    /// while it is in cache, so no full gradient vector is written ([`Learner::grad_actor`] and
    /// [`Learner::grad_critics`] are left untouched). The result equals computing the gradients
    /// first and stepping afterwards, bit for bit (tested).
    ///
    /// With a parallel `par` (inside a rayon pool) the independent pieces run as parallel tasks:
    /// the two actor passes (at `obs` and `next_obs`), the two targets, the two critics and their
    /// optimizer steps; only the actor's backward pass splits its matrix products. The result
    /// does not depend on the scheduling.
    /// With `update_targets` false the targets are left unchanged (target update interval > 1).
    pub fn update(&mut self, batch: &mut Batch<T>, par: Par, update_targets: bool) -> UpdateStats {
        let (b, od) = (batch.size, self.obs_dim);
        let obs_len = b * od;
        let (parallel, inner) = split_par(par);
        {
            let ws = &mut self.ws;
            let bounds = self.config.log_std;
            let (obs, next_obs) = (&batch.critic_in[..obs_len], &batch.next_in[..obs_len]);
            let (actor, eps, eps_next) = (&self.actor, &self.eps, &self.eps_next);
            let (ca, cn) = (&mut ws.actor, &mut ws.actor_next);
            let (pi, next) = (
                (&mut ws.a_pi, &mut ws.logp_pi),
                (&mut ws.a_next, &mut ws.logp_next),
            );
            join(
                parallel,
                || policy_sample(actor, obs, b, ca, eps, bounds, pi, inner),
                || policy_sample(actor, next_obs, b, cn, eps_next, bounds, next, inner),
            );
            batch.next_in[obs_len..].copy_from_slice(&ws.a_next);
        }
        let alpha_used = self.alpha();
        let (alpha_loss, g_alpha) = self.alpha_loss_grad();
        if self.config.learn_alpha {
            self.adam_alpha.step(&mut self.log_alpha, &[T::of(g_alpha)]);
        }
        let alpha = T::of(alpha_used);
        // Critic step, with its Adam step and the targets' Polyak update fused into the
        // backward pass.
        let tau = update_targets.then_some(self.config.tau);
        let critic_loss = self.critic_loss_grad_after_next(batch, alpha, par, Some(tau));
        let mean_q = self.ws.critic[0]
            .output()
            .iter()
            .map(|q| q.to_f64())
            .sum::<f64>()
            / b as f64;
        let obs = &batch.critic_in[..obs_len];
        let actor_loss = self.actor_loss_grad_or_step(obs, b, alpha, par, true);
        let entropy = -self.ws.logp_pi.iter().map(|l| l.to_f64()).sum::<f64>() / b as f64;
        UpdateStats {
            critic_loss,
            actor_loss,
            alpha: alpha_used,
            alpha_loss,
            entropy,
            mean_q,
        }
    }
}

/// Whether to run independent tasks in parallel, and the parallelism inside each task.
fn split_par(par: Par) -> (bool, Par) {
    match par {
        Par::Seq => (false, Par::Seq),
        _ => (true, Par::Seq),
    }
}

fn join<RA: Send, RB: Send>(
    parallel: bool,
    a: impl FnOnce() -> RA + Send,
    b: impl FnOnce() -> RB + Send,
) -> (RA, RB) {
    if parallel {
        rayon::join(a, b)
    } else {
        (a(), b())
    }
}

/// Actor forward pass and squashed-Gaussian sample into `out = (actions, log_probs)`.
#[allow(clippy::too_many_arguments)]
fn policy_sample<T: Scalar>(
    actor: &Mlp<T>,
    obs: &[T],
    batch: usize,
    cache: &mut MlpCache<T>,
    eps: &[T],
    bounds: LogStdBounds,
    out: (&mut Vec<T>, &mut Vec<T>),
    par: Par,
) {
    let act_dim = actor.n_out() / 2;
    let head = actor.forward(obs, batch, cache, par);
    out.0.resize(batch * act_dim, T::of(0.0));
    out.1.resize(batch, T::of(0.0));
    squashed::sample(head, eps, batch, bounds, out.0, out.1);
}

/// What a critic's backward pass does with the parameter gradient.
enum CriticOut<'a, T: Scalar> {
    /// Write it here.
    Grad(&'a mut [T]),
    /// Apply an Adam step fused into the backward pass, and the Polyak update of the target
    /// (`(target params, tau)`) if given.
    Step {
        adam: &'a mut Adam<T>,
        target: Option<(&'a mut [T], f64)>,
    },
}

/// Forward and backward pass of one critic on the squared error against `y`; returns its half
/// mean squared error.
fn critic_fit<T: Scalar>(
    net: &mut Mlp<T>,
    x: &[T],
    y: &[T],
    cache: &mut MlpCache<T>,
    d: &mut Vec<T>,
    out: CriticOut<'_, T>,
    par: Par,
) -> f64 {
    let b = y.len();
    let q = net.forward(x, b, cache, par);
    d.resize(b, T::of(0.0));
    let scale = T::of(1.0 / b as f64);
    let mut loss = 0.0;
    for i in 0..b {
        let r = q[i] - y[i];
        loss += 0.5 * r.to_f64() * r.to_f64() / b as f64;
        d[i] = r * scale;
    }
    match out {
        CriticOut::Grad(grad) => net.backward(x, cache, d, Some(grad), None, par),
        CriticOut::Step { adam, target } => {
            let k = adam.begin_step();
            net.backward_step(x, cache, d, None, par, adam, &k, target);
        }
    }
    loss
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;

    const OD: usize = 3;
    const AD: usize = 2;
    const B: usize = 5;

    fn learner(rng: &mut Rng) -> Learner<f64> {
        let cfg = UpdateConfig {
            gamma: 0.9,
            reward_scale: 1.0,
            mean_penalty: 0.0,
            tau: 0.05,
            target_entropy: -(AD as f64),
            learn_alpha: true,
            log_std: LogStdBounds {
                min: -20.0,
                max: 2.0,
            },
        };
        let mut l = Learner::<f64>::new(
            OD,
            AD,
            &[8, 6],
            Activation::Tanh,
            AdamConfig::with_learning_rate(1e-3),
            0.7,
            cfg,
            rng,
        );
        // Make the targets differ from the critics.
        for p in l.targets[1].params_mut() {
            *p *= 0.9;
        }
        l.prepare_noise(B);
        rng.fill_normal(&mut l.eps);
        rng.fill_normal(&mut l.eps_next);
        l
    }

    fn batch(rng: &mut Rng) -> Batch<f64> {
        let mut b = Batch::<f64>::zeros(B, OD, AD);
        rng.fill_normal(&mut b.critic_in);
        for a in &mut b.critic_in[B * OD..] {
            *a = a.tanh();
        }
        rng.fill_normal(&mut b.next_in);
        rng.fill_normal(&mut b.reward);
        b.not_done = vec![1.0, 0.0, 1.0, 1.0, 0.0];
        b
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn critic_gradient_matches_finite_differences() {
        let mut rng = Rng::new(7);
        let mut l = learner(&mut rng);
        let mut b = batch(&mut rng);
        l.critic_loss_grad(&mut b, 0.3, Par::Seq);
        let g = l.grad_critics.clone();
        let h = 1e-6;
        for k in 0..2 {
            for p in (0..l.critics[k].params().len()).step_by(3) {
                let mut lp = l.clone();
                lp.critics[k].params_mut()[p] += h;
                let fp = lp.critic_loss_grad(&mut b.clone(), 0.3, Par::Seq);
                let mut lm = l.clone();
                lm.critics[k].params_mut()[p] -= h;
                let fm = lm.critic_loss_grad(&mut b.clone(), 0.3, Par::Seq);
                let fd = (fp - fm) / (2.0 * h);
                assert!(
                    rel(fd, g[k][p]) < 1e-7,
                    "critic {k} param {p}: fd {fd} vs {}",
                    g[k][p]
                );
            }
        }
    }

    #[test]
    fn actor_gradient_matches_finite_differences() {
        actor_gradient_matches_finite_differences_with(0.0);
    }

    #[test]
    fn actor_gradient_with_a_mean_penalty_matches_finite_differences() {
        actor_gradient_matches_finite_differences_with(0.5);
    }

    #[test]
    fn the_mean_penalty_adds_half_c_times_the_mean_square_of_the_means() {
        let mut rng = Rng::new(8);
        let mut l = learner(&mut rng);
        let b = batch(&mut rng);
        let obs = b.critic_in[..B * OD].to_vec();
        l.actor_forward(&obs, B, Par::Seq);
        let plain = l.actor_loss_grad(&obs, B, 0.3, Par::Seq);
        let mu = l.ws.actor.output()[..B * AD].to_vec();
        let sq: f64 = mu.iter().map(|m| m * m).sum::<f64>() / B as f64;
        assert!(sq > 0.0);
        l.config.mean_penalty = 0.25;
        l.actor_forward(&obs, B, Par::Seq);
        let penalised = l.actor_loss_grad(&obs, B, 0.3, Par::Seq);
        assert!(
            (penalised - plain - 0.125 * sq).abs() < 1e-12,
            "{penalised} - {plain} vs {}",
            0.125 * sq
        );
    }

    fn actor_gradient_matches_finite_differences_with(mean_penalty: f64) {
        let mut rng = Rng::new(8);
        let mut l = learner(&mut rng);
        l.config.mean_penalty = mean_penalty;
        let b = batch(&mut rng);
        let obs = b.critic_in[..B * OD].to_vec();
        let f = |l: &mut Learner<f64>| {
            l.actor_forward(&obs, B, Par::Seq);
            l.actor_loss_grad(&obs, B, 0.3, Par::Seq)
        };
        f(&mut l);
        let g = l.grad_actor.clone();
        let h = 1e-6;
        let mut nonzero = 0;
        for p in 0..l.actor.params().len() {
            let mut lp = l.clone();
            lp.actor.params_mut()[p] += h;
            let mut lm = l.clone();
            lm.actor.params_mut()[p] -= h;
            let fd = (f(&mut lp) - f(&mut lm)) / (2.0 * h);
            assert!(rel(fd, g[p]) < 1e-6, "actor param {p}: fd {fd} vs {}", g[p]);
            nonzero += usize::from(g[p].abs() > 1e-6);
        }
        assert!(nonzero > l.actor.params().len() / 2);
    }

    #[test]
    fn temperature_moves_towards_target_entropy() {
        let mut rng = Rng::new(9);
        let mut l = learner(&mut rng);
        let b = batch(&mut rng);
        let obs = b.critic_in[..B * OD].to_vec();
        l.actor_forward(&obs, B, Par::Seq);
        let entropy = -l.ws.logp_pi.iter().sum::<f64>() / B as f64;
        let (_, g) = l.alpha_loss_grad();
        // d loss / d log_alpha = entropy - target_entropy: alpha must fall when the policy is
        // more random than the target and rise when it is less random.
        assert!((g - (entropy - l.config.target_entropy)).abs() < 1e-12);
        let before = l.alpha();
        l.update(&mut b.clone(), Par::Seq, true);
        if entropy > l.config.target_entropy {
            assert!(l.alpha() < before);
        } else {
            assert!(l.alpha() > before);
        }
        // Force a very low target entropy: the first update must lower alpha.
        let mut l2 = learner(&mut Rng::new(9));
        l2.config.target_entropy = -1e3;
        let a0 = l2.alpha();
        l2.update(&mut b.clone(), Par::Seq, true);
        assert!(l2.alpha() < a0);
        let mut l3 = learner(&mut Rng::new(9));
        l3.config.target_entropy = 1e3;
        l3.update(&mut b.clone(), Par::Seq, true);
        assert!(l3.alpha() > a0);
    }

    #[test]
    fn the_reward_scale_multiplies_only_the_reward_in_the_target() {
        let mut rng = Rng::new(10);
        let mut l = learner(&mut rng);
        let mut b = batch(&mut rng);
        l.config.reward_scale = 0.01;
        l.critic_loss_grad(&mut b, 0.3, Par::Seq);
        let mut checked_bootstrap = false;
        for i in 0..B {
            let y = l.ws.y[i];
            let q = l.ws.target[0].output()[i].min(l.ws.target[1].output()[i]);
            let v = q - 0.3 * l.ws.logp_next[i];
            let want = 0.01 * b.reward[i] + 0.9 * b.not_done[i] * v;
            assert!((y - want).abs() < 1e-12, "sample {i}: y {y} against {want}");
            if b.not_done[i] != 0.0 {
                checked_bootstrap = true;
                // the bootstrapped value is not scaled a second time
                assert!((y - 0.01 * (b.reward[i] + 0.9 * v)).abs() > 1e-6);
            }
        }
        assert!(checked_bootstrap, "the batch needs a non-terminal sample");
    }

    #[test]
    fn terminal_transitions_do_not_bootstrap() {
        let mut rng = Rng::new(10);
        let mut l = learner(&mut rng);
        let mut b = batch(&mut rng);
        l.critic_loss_grad(&mut b, 0.3, Par::Seq);
        for i in 0..B {
            let y = l.ws.y[i];
            if b.not_done[i] == 0.0 {
                assert_eq!(y, b.reward[i], "terminated sample {i} must have y = r");
            } else {
                let q = l.ws.target[0].output()[i].min(l.ws.target[1].output()[i]);
                let v = q - 0.3 * l.ws.logp_next[i];
                assert!((y - (b.reward[i] + 0.9 * v)).abs() < 1e-12);
                assert!((y - b.reward[i]).abs() > 1e-6);
            }
        }
    }

    #[test]
    fn fused_update_equals_gradient_then_adam() {
        // The update applies Adam inside the backward passes, block by block; it must equal
        // computing the full gradients first and stepping Adam on whole vectors afterwards.
        for update_targets in [true, false] {
            let mut rng = Rng::new(13);
            let mut fused = learner(&mut rng);
            let b = batch(&mut rng);
            let mut reference = fused.clone();
            let stats = fused.update(&mut b.clone(), Par::Seq, update_targets);

            let l = &mut reference;
            let obs = b.critic_in[..B * OD].to_vec();
            l.actor_forward(&obs, B, Par::Seq);
            let alpha = l.alpha();
            let (_, g_alpha) = l.alpha_loss_grad();
            l.adam_alpha.step(&mut l.log_alpha, &[g_alpha]);
            let critic_loss = l.critic_loss_grad(&mut b.clone(), alpha, Par::Seq);
            for k in 0..2 {
                let (c, t) = (&mut l.critics[k], &mut l.targets[k]);
                if update_targets {
                    let tau = l.config.tau;
                    l.adam_critics[k].step_with_polyak(
                        c.params_mut(),
                        &l.grad_critics[k],
                        t.params_mut(),
                        tau,
                    );
                } else {
                    l.adam_critics[k].step(c.params_mut(), &l.grad_critics[k]);
                }
            }
            let actor_loss = l.actor_loss_grad(&obs, B, alpha, Par::Seq);
            l.adam_actor.step(l.actor.params_mut(), &l.grad_actor);

            assert_eq!(stats.critic_loss, critic_loss);
            assert_eq!(stats.actor_loss, actor_loss);
            assert_eq!(fused.actor.params(), reference.actor.params());
            assert_eq!(fused.log_alpha, reference.log_alpha);
            for k in 0..2 {
                assert_eq!(fused.critics[k].params(), reference.critics[k].params());
                assert_eq!(fused.targets[k].params(), reference.targets[k].params());
                assert_eq!(fused.adam_critics[k], reference.adam_critics[k]);
            }
            assert_eq!(fused.adam_actor, reference.adam_actor);
            // The update changed every network (and the targets only when asked).
            let fresh = learner(&mut Rng::new(13));
            assert_ne!(fused.actor.params(), fresh.actor.params());
            assert_ne!(fused.critics[0].params(), fresh.critics[0].params());
            assert_eq!(
                fused.targets[0].params() == fresh.targets[0].params(),
                !update_targets
            );
        }
    }

    #[test]
    fn fused_update_is_exact_with_wide_layers() {
        // Layers wider than one gradient block (128 columns) are stepped in several blocks.
        let mut rng = Rng::new(21);
        let cfg = UpdateConfig {
            gamma: 0.99,
            reward_scale: 1.0,
            mean_penalty: 0.0,
            tau: 0.01,
            target_entropy: -1.0,
            learn_alpha: true,
            log_std: LogStdBounds {
                min: -20.0,
                max: 2.0,
            },
        };
        let mut fused = Learner::<f32>::new(
            4,
            1,
            &[300, 130],
            Activation::Tanh,
            AdamConfig::with_learning_rate(1e-3),
            1.0,
            cfg,
            &mut rng,
        );
        fused.prepare_noise(8);
        rng.fill_normal(&mut fused.eps);
        rng.fill_normal(&mut fused.eps_next);
        let mut b = Batch::<f32>::zeros(8, 4, 1);
        rng.fill_normal(&mut b.critic_in);
        rng.fill_normal(&mut b.next_in);
        rng.fill_normal(&mut b.reward);
        b.not_done.fill(1.0);
        let mut reference = fused.clone();
        fused.update(&mut b.clone(), Par::Seq, true);
        let l = &mut reference;
        let obs = b.critic_in[..8 * 4].to_vec();
        l.actor_forward(&obs, 8, Par::Seq);
        let alpha = l.alpha() as f32;
        let (_, g_alpha) = l.alpha_loss_grad();
        l.adam_alpha.step(&mut l.log_alpha, &[g_alpha as f32]);
        l.critic_loss_grad(&mut b.clone(), alpha, Par::Seq);
        for k in 0..2 {
            let tau = l.config.tau;
            l.adam_critics[k].step_with_polyak(
                l.critics[k].params_mut(),
                &l.grad_critics[k],
                l.targets[k].params_mut(),
                tau,
            );
        }
        l.actor_loss_grad(&obs, 8, alpha, Par::Seq);
        l.adam_actor.step(l.actor.params_mut(), &l.grad_actor);
        assert_eq!(fused.actor.params(), reference.actor.params());
        for k in 0..2 {
            assert_eq!(fused.critics[k].params(), reference.critics[k].params());
            assert_eq!(fused.targets[k].params(), reference.targets[k].params());
        }
    }

    #[test]
    fn update_moves_targets_by_tau() {
        let mut rng = Rng::new(12);
        let mut l = learner(&mut rng);
        let mut b = batch(&mut rng);
        let old_t = l.targets[1].params().to_vec();
        l.update(&mut b, Par::Seq, true);
        let tau = l.config.tau;
        for ((t, o), p) in l.targets[1]
            .params()
            .iter()
            .zip(&old_t)
            .zip(l.critics[1].params())
        {
            assert!((t - ((1.0 - tau) * o + tau * p)).abs() < 1e-14);
        }
    }
}
