"""How well a run's critic knows its returns: its values on one deterministic episode
against that episode's discounted return-to-go.

    python -m stoch2_policy.critic_check runs/sweeps/value_norm/spine7_v1.5_vn [--seed 123]

The episode runs the checkpoint's actor (its mean action) in the run's own env settings,
with the robot's fall criterion, for `seconds` (default: the run's episode length). The
return-to-go G_t = sum_k gamma^k r_{t+k} is complete only where the rest of the episode
covers the horizon, so the comparison uses the states at least `tail` steps before the end
(all of them when the episode ended in a fall, where the return-to-go is exact).
Prints one JSON object: steps, fell, return_mean, value_mean, rms_error.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from stoch2_policy.env import Stoch2BoundEnv
from stoch2_policy.ppo import ActorCritic, compute_gae
from stoch2_policy.runner import read_checkpoint
from stoch2_policy.train_config import config_from_dict


def returns_to_go(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """G_t = r_t + gamma G_{t+1}, with G after the last step 0: GAE's returns with lambda 1
    and no values."""
    r = np.asarray(rewards, dtype=np.float64)[:, None]
    zeros = np.zeros_like(r)
    return compute_gae(r, zeros, zeros, zeros, zeros, gamma, 1.0)[1][:, 0]


def critic_check(run: Path, seed: int = 123, steps: int | None = None,
                 tail: int = 1000) -> dict:
    """The comparison for RUN/checkpoint.pt (see the module's doc)."""
    ckpt = read_checkpoint(run / "checkpoint.pt")
    config = config_from_dict(json.loads(ckpt["config"]))
    model = ActorCritic.from_state_dict(ckpt["model"])
    env_config = config.env.robot_criterion()
    steps = steps or env_config.episode_steps
    env = Stoch2BoundEnv(**{**asdict(env_config), "episode_steps": steps})
    obs, _ = env.reset(seed=seed)
    observations, rewards, fell = [], [], False
    for _ in range(steps):
        with torch.no_grad():
            x = model.normalizer(torch.as_tensor(obs[None], dtype=torch.float32))
            action = model.actor(x)[0].numpy()
        observations.append(obs)
        obs, reward, terminated, truncated, _ = env.step(action)
        rewards.append(reward)
        if terminated or truncated:
            fell = bool(terminated)
            break
    g = returns_to_go(np.asarray(rewards), config.ppo.gamma)
    keep = len(g) if fell else max(1, len(g) - tail)
    with torch.no_grad():
        o = torch.as_tensor(np.asarray(observations[:keep]), dtype=torch.float32)
        values = model.value(model.normalizer(o)).numpy()
    return {"steps": len(rewards), "fell": fell, "compared": keep,
            "return_mean": round(float(g[:keep].mean()), 2),
            "value_mean": round(float(values.mean()), 2),
            "rms_error": round(float(np.sqrt(np.mean((values - g[:keep]) ** 2))), 2)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="training output folder (with checkpoint.pt)")
    ap.add_argument("--seed", type=int, default=123, help="reset seed of the episode")
    ap.add_argument("--steps", type=int, help="control steps (default: the run's episode)")
    ap.add_argument("--tail", type=int, default=1000,
                    help="steps at the end left out when the episode does not fall")
    a = ap.parse_args(argv)
    try:
        print(json.dumps(critic_check(a.run, a.seed, a.steps, a.tail)))
    except ValueError as exc:
        print(f"critic_check: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
