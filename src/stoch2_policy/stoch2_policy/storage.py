"""Rollout storage: the (T, N) arrays of one rollout over N workers, and its batch."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stoch2_policy.ppo import compute_gae
from stoch2_policy.workers import INFO_KEYS

_STEP_FIELDS = ("obs", "actions", "behaviour_log_probs", "final_obs", "rewards", "terminated",
                "ended", *INFO_KEYS)


@dataclass
class RolloutStorage:
    """Steps along axis 0, workers along axis 1; `last_obs` is (N, obs_dim)."""

    obs: np.ndarray
    actions: np.ndarray
    behaviour_log_probs: np.ndarray  # log-prob of each action under the weights that sampled it
    final_obs: np.ndarray  # true final observation where an episode ended (else zeros)
    rewards: np.ndarray
    terminated: np.ndarray
    ended: np.ndarray
    speed: np.ndarray
    energy: np.ndarray
    r_vel: np.ndarray
    r_energy: np.ndarray
    last_obs: np.ndarray
    done_returns: list[float]
    done_lengths: list[int]
    inference_s: float  # summed over the workers
    worker_wall_s: float  # summed over the workers

    @classmethod
    def from_workers(cls, results: list[dict]) -> RolloutStorage:
        """Stack the workers' rollouts side by side."""
        arrays = {k: np.stack([r[k] for r in results], axis=1) for k in _STEP_FIELDS}
        return cls(**arrays, last_obs=np.stack([r["last_obs"] for r in results]),
                   done_returns=[x for r in results for x in r["done_returns"]],
                   done_lengths=[x for r in results for x in r["done_lengths"]],
                   inference_s=sum(r["inference_s"] for r in results),
                   worker_wall_s=sum(r["wall_s"] for r in results))

    @property
    def steps(self) -> int:
        """Env steps in the rollout (T * N)."""
        return self.rewards.size

    def values(self, value_fn) -> tuple[np.ndarray, np.ndarray]:
        """(V(s_t), V(s_{t+1})) from one batched call of `value_fn` (raw obs -> values).

        V(s_{t+1}) is V(s_t+1) of the rollout, except where an episode ended (the true
        final observation's value) and after the last step (V of the last observation)."""
        T, N = self.rewards.shape
        ended = self.ended.astype(bool)
        batch = np.concatenate([self.obs.reshape(T * N, -1), self.last_obs,
                                self.final_obs[ended]])
        v = value_fn(batch)
        values = v[:T * N].reshape(T, N)
        next_values = np.concatenate([values[1:], v[T * N:T * N + N][None]], axis=0)
        next_values[ended] = v[T * N + N:]
        return values, next_values

    def batch(self, value_fn, gamma: float, lam: float) -> dict[str, np.ndarray]:
        """Flattened observations, actions, advantages and returns for the update."""
        values, next_values = self.values(value_fn)
        adv, ret = compute_gae(self.rewards, values, next_values, self.terminated,
                               self.ended, gamma, lam)
        flat = lambda a: a.reshape(self.steps, *a.shape[2:])  # noqa: E731
        return {"obs": flat(self.obs), "actions": flat(self.actions), "advantages": flat(adv),
                "returns": flat(ret)}
