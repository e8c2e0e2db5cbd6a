"""PPO in PyTorch behind a narrow interface: act, record a step, compute returns, update."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

MAX_LAG_WEIGHT = 2.0
"""Cap of the per-sample weight pi_start / pi_behaviour of an update on a rollout that ran
one update behind (a bound on its variance; with one update of lag the weights stay near 1:
the curve's lag_weight_capped column gives the share that met the cap)."""


@dataclass(frozen=True)
class PPOConfig:
    """PPO hyper-parameters."""

    steps_per_env: int = 512  # rollout length per worker per update
    epochs: int = 5
    minibatches: int = 4
    lr: float = 3e-4
    gamma: float = 0.995  # 2 s horizon at 100 Hz: a fall 2-3 s ahead must still count
    gae_lambda: float = 0.95
    clip: float = 0.2
    value_coef: float = 0.5
    entropy_coef: float = 0.0
    max_grad_norm: float = 0.5
    init_log_std: float = -1.0  # initial exploration noise (std 0.37 in action units)
    value_norm: bool = False  # the critic predicts returns scaled by their running mean and
    #                           std, rescaled so its outputs keep (PopArt); False: raw returns


def mlp(sizes: list[int], out_act: nn.Module | None) -> nn.Sequential:
    """Linear layers with ReLU between them and an optional output activation."""
    layers: list[nn.Module] = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    if out_act is not None:
        layers.append(out_act)
    return nn.Sequential(*layers)


class Normalizer(nn.Module):
    """Running mean and variance of observations (Chan et al. parallel update)."""

    def __init__(self, dim: int, clip: float = 10.0):
        super().__init__()
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("var", torch.ones(dim))
        self.register_buffer("count", torch.tensor(1e-4))
        self.clip = clip

    def update(self, x: torch.Tensor) -> None:
        """Fold a batch into the running statistics."""
        b_mean, b_var, b_count = x.mean(0), x.var(0, unbiased=False), x.shape[0]
        delta = b_mean - self.mean
        total = self.count + b_count
        self.mean += delta * b_count / total
        self.var = (self.var * self.count + b_var * b_count
                    + delta**2 * self.count * b_count / total) / total
        self.count = total

    @property
    def std(self) -> torch.Tensor:
        """sqrt(variance + 1e-8)."""
        return torch.sqrt(self.var + 1e-8)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Normalise and clip."""
        return ((x - self.mean) / self.std).clamp(-self.clip, self.clip)


class ActorCritic(nn.Module):
    """The study's networks: actor 34-128-64-5 (ReLU, ReLU, tanh), critic 34-128-64-1."""

    def __init__(self, obs_dim: int, act_dim: int, hidden=(128, 64), init_log_std: float = -1.0,
                 value_norm: bool = False):
        super().__init__()
        self.normalizer = Normalizer(obs_dim)
        # running mean and variance of the returns the critic is fitted to (value_norm only:
        # without it the state_dict is as it always was, so older checkpoints load)
        self.value_scale = Normalizer(1) if value_norm else None
        self.actor = mlp([obs_dim, *hidden, act_dim], nn.Tanh())
        self.critic = mlp([obs_dim, *hidden, 1], None)
        self.log_std = nn.Parameter(torch.full((act_dim,), init_log_std))
        with torch.no_grad():  # start near the prior (or the box centre)
            self.actor[-2].weight.mul_(0.01)
            self.actor[-2].bias.zero_()

    @classmethod
    def from_state_dict(cls, state: dict) -> ActorCritic:
        """The model a checkpoint's state_dict describes (its sizes, whether it normalises
        values), with that state loaded."""
        model = cls(state["normalizer.mean"].shape[0], state["log_std"].shape[0],
                    value_norm="value_scale.mean" in state)
        model.load_state_dict(state)
        return model

    def distribution(self, obs_n: torch.Tensor, validate: bool = True
                     ) -> torch.distributions.Normal:
        """Action distribution for normalised observations. validate=False skips torch's
        argument checks (the update's inner loop, where they cost a tenth of its time)."""
        return torch.distributions.Normal(self.actor(obs_n), self.log_std.exp(),
                                          validate_args=None if validate else False)

    def value(self, obs_n: torch.Tensor) -> torch.Tensor:
        """State value for normalised observations (in return units)."""
        out = self.critic(obs_n).squeeze(-1)
        if self.value_scale is None:
            return out
        return out * self.value_scale.std + self.value_scale.mean

    def rescale_value(self, returns: torch.Tensor) -> None:
        """Fold `returns` into the value statistics and change the critic's last layer so
        that its values stay what they were (PopArt, van Hasselt et al. 2016: "Learning
        values across many orders of magnitude"); the first call only sets the statistics,
        so a new critic starts at the mean return. A warm-started actor gets a new critic;
        fitting raw returns of about 160 at lr 1e-4 takes hundreds of updates,
        and until then a fall costs the actor only as much as the critic has learned."""
        scale, x = self.value_scale, returns.reshape(-1, 1)
        if scale.count < 1.0:  # nothing folded in yet: a new critic's outputs mean nothing,
            scale.mean.copy_(x.mean(0))  # so they start at the mean return
            scale.var.copy_(x.var(0, unbiased=False))
            scale.count.fill_(x.shape[0])
            return
        old_mean, old_std = scale.mean.clone(), scale.std.clone()
        scale.update(x)
        last = self.critic[-1]
        last.weight.mul_(old_std / scale.std)
        last.bias.mul_(old_std).add_(old_mean - scale.mean).div_(scale.std)


def compute_gae(rewards: np.ndarray, values: np.ndarray, next_values: np.ndarray,
                terminated: np.ndarray, episode_end: np.ndarray, gamma: float,
                lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Generalised advantage estimation over a (T, N) rollout.

    next_values[t] is V of the state after step t (the true final state when an episode
    was truncated there), so truncation bootstraps and termination does not;
    episode_end stops the advantage from flowing across episodes.
    Returns (advantages, returns).
    """
    T = rewards.shape[0]
    adv = np.zeros_like(rewards, dtype=np.float64)
    running = np.zeros(rewards.shape[1:], dtype=np.float64)
    for t in reversed(range(T)):
        delta = rewards[t] + gamma * (1.0 - terminated[t]) * next_values[t] - values[t]
        running = delta + gamma * lam * (1.0 - episode_end[t]) * running
        adv[t] = running
    return adv, adv + values


class PPO:
    """Proximal policy optimisation on an ActorCritic."""

    def __init__(self, model: ActorCritic, config: PPOConfig):
        self.model = model
        self.config = config
        self.optimizer = torch.optim.Adam(model.parameters(), lr=config.lr, fused=True)

    @torch.no_grad()
    def log_prob(self, obs: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """Log-probabilities of `actions` for raw observations under the current policy."""
        obs_n = self.model.normalizer(torch.as_tensor(obs, dtype=torch.float32))
        dist = self.model.distribution(obs_n)
        return dist.log_prob(torch.as_tensor(actions, dtype=torch.float32)).sum(-1).numpy()

    @torch.no_grad()
    def value(self, obs: np.ndarray) -> np.ndarray:
        """Values of raw observations."""
        obs_n = self.model.normalizer(torch.as_tensor(obs, dtype=torch.float32))
        return self.model.value(obs_n).numpy()

    def update(self, batch: dict[str, np.ndarray], critic_only: bool = False) -> dict[str, float]:
        """PPO epochs over a flattened rollout; returns named losses.

        batch: obs, actions, advantages, returns, and optionally
        - log_probs: those of the policy the update starts from (default: computed here);
        - behaviour_log_probs: those of the policy that sampled the actions, when it is
          not the one the update starts from (an overlapped rollout ran one update
          behind). The loss is then decoupled PPO (Hilton et al. 2021, "Batch
          size-invariance for policy optimization"): the clipped ratio is taken against
          the policy the update starts from, and each sample is weighted by
          pi_start / pi_behaviour (capped at MAX_LAG_WEIGHT). Without it the weight is 1
          and the loss is PPO's.

        critic_only: fit the value function alone (warm-up of a new critic under a
        loaded actor); the actor and its noise stay as they are."""
        cfg = self.config
        if "log_probs" not in batch:
            batch = {**batch, "log_probs": self.log_prob(batch["obs"], batch["actions"])}
        t = {k: torch.as_tensor(v, dtype=torch.float32) for k, v in batch.items()}
        fields, to_return_units = self._fields(batch, t)
        lagged = "lag_weight" in fields
        n = fields["obs"].shape[0]
        params = list(self.model.parameters())
        size = -(-n // cfg.minibatches)  # the minibatches torch.randperm(n).chunk() gives
        stats = {"loss/policy": 0.0, "loss/value": 0.0, "loss/entropy": 0.0, "approx_kl": 0.0}
        count = 0
        for _ in range(cfg.epochs):
            perm = torch.randperm(n)  # one gather per field and epoch; minibatches are views
            shuffled = {k: v[perm] for k, v in fields.items()}
            for start in range(0, n, size):
                mb = {k: v[start:start + size] for k, v in shuffled.items()}
                terms = self._losses(mb, lagged)
                loss = cfg.value_coef * terms["value"]
                if not critic_only:
                    loss = loss + terms["policy"] - cfg.entropy_coef * terms["entropy"]
                self.optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(params, cfg.max_grad_norm)
                self.optimizer.step()
                stats["loss/policy"] += terms["policy"].item()
                stats["loss/value"] += terms["value"].item() * to_return_units
                stats["loss/entropy"] += terms["entropy"].item()
                stats["approx_kl"] += (mb["log_probs"] - terms["logp"]).mean().item()
                count += 1
        with torch.no_grad():  # the next rollout sees the new statistics
            self.model.normalizer.update(t["obs"])
        out = {k: v / count for k, v in stats.items()}
        if lagged:
            lag_weight = fields["lag_weight"]
            out["lag_weight_mean"] = float(lag_weight.mean())
            out["lag_weight_capped"] = float((lag_weight >= MAX_LAG_WEIGHT).float().mean())
        return out

    def _fields(self, batch: dict[str, np.ndarray], t: dict[str, torch.Tensor]
                ) -> tuple[dict[str, torch.Tensor], float]:
        """The per-sample tensors an update shuffles into minibatches (normalised
        observations, actions, starting log-probabilities, normalised advantages, value
        targets, and the lag weights of an overlapped rollout), and the factor that brings
        the value loss back to return units."""
        to_return_units = 1.0
        with torch.no_grad():
            obs_n = self.model.normalizer(t["obs"])
            scale = self.model.value_scale
            targets = t["returns"]
            if scale is not None:  # fit the critic to normalised returns
                self.model.rescale_value(t["returns"])
                targets = (t["returns"] - scale.mean) / scale.std
                to_return_units = float(scale.var)  # the curve's value loss stays in them
        adv = (t["advantages"] - t["advantages"].mean()) / (t["advantages"].std() + 1e-8)
        fields = {"obs": obs_n, "actions": t["actions"], "log_probs": t["log_probs"],
                  "adv": adv, "targets": targets}
        if "behaviour_log_probs" in batch:
            lag_weight = torch.exp(torch.as_tensor(batch["log_probs"], dtype=torch.float64)
                                   - torch.as_tensor(batch["behaviour_log_probs"],
                                                     dtype=torch.float64))
            fields["lag_weight"] = lag_weight.clamp(max=MAX_LAG_WEIGHT).float()
        return fields, to_return_units

    def _losses(self, mb: dict[str, torch.Tensor], lagged: bool) -> dict[str, torch.Tensor]:
        """One minibatch's clipped surrogate (weighted by the lag weights when the
        rollout ran behind), value loss, entropy, and the actions' new log-probabilities."""
        cfg = self.config
        dist = self.model.distribution(mb["obs"], validate=False)
        logp = dist.log_prob(mb["actions"]).sum(-1)
        ratio = torch.exp(logp - mb["log_probs"])
        a = mb["adv"]
        surrogate = torch.min(ratio * a, ratio.clamp(1 - cfg.clip, 1 + cfg.clip) * a)
        if lagged:
            surrogate = mb["lag_weight"] * surrogate
        if self.model.value_scale is None:
            value = self.model.value(mb["obs"])
        else:
            value = self.model.critic(mb["obs"]).squeeze(-1)
        return {"policy": -surrogate.mean(), "value": (value - mb["targets"]).pow(2).mean(),
                "entropy": dist.entropy().sum(-1).mean(), "logp": logp}
