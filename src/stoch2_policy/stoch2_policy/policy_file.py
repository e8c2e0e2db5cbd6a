"""Exported policies: one safe, validated file with the normaliser folded in.

The file is a `torch.save` of plain tensors and JSON-able metadata, read back with
`torch.load(weights_only=True)`, which refuses arbitrary pickled code.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch
from torch import nn

from stoch2_policy import action as A
from stoch2_policy import observation as O
from stoch2_policy.gait import BoundGait
from stoch2_policy.ppo import ActorCritic, Normalizer, mlp
from stoch2_sim import robot as R

FORMAT = "stoch2-policy/1"


class PolicyFileError(ValueError):
    """A policy file that cannot be used, with the file and the reason."""


class DeployedActor(nn.Module):
    """Normaliser + actor: raw 34-D observation -> policy output in [-1, 1]^5."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: list[int]):
        super().__init__()
        self.normalizer = Normalizer(obs_dim)
        self.actor = mlp([obs_dim, *hidden, act_dim], nn.Tanh())

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Deterministic action (the mean)."""
        return self.actor(self.normalizer(obs))


def export_policy(model: ActorCritic, path: Path, metadata: dict) -> None:
    """Write the deployable part of `model` with its metadata."""
    hidden = [m.out_features for m in model.actor if isinstance(m, nn.Linear)][:-1]
    meta = {"obs_dim": O.OBS_DIM, "action_dim": A.ACTION_DIM, "hidden": hidden,
            "joint_order": list(R.MOTOR_JOINTS), "obs_names": list(O.OBS_NAMES), **metadata}
    state = {f"actor.{k}": v for k, v in model.actor.state_dict().items()}
    state.update({f"normalizer.{k}": v for k, v in model.normalizer.state_dict().items()})
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"format": FORMAT, "metadata": json.dumps(meta), "state_dict": state}, path)


def _check(path: Path, meta: dict) -> None:
    expected = {"obs_dim": O.OBS_DIM, "action_dim": A.ACTION_DIM,
                "joint_order": list(R.MOTOR_JOINTS)}
    for key, want in expected.items():
        if meta.get(key) != want:
            raise PolicyFileError(f"policy file {path}: {key} is {meta.get(key)!r}, "
                                  f"this stack needs {want!r}")


def read_policy(path: Path) -> tuple[DeployedActor, dict]:
    """Load and validate a policy file; PolicyFileError on any problem."""
    path = Path(path)
    if not path.is_file():
        raise PolicyFileError(f"policy file {path}: not found")
    try:
        blob = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # truncated, corrupt, or carrying pickled code
        raise PolicyFileError(f"policy file {path}: cannot be read ({exc.__class__.__name__}:"
                              f" {str(exc).splitlines()[0][:200]})") from exc
    if not isinstance(blob, dict) or blob.get("format") != FORMAT:
        raise PolicyFileError(f"policy file {path}: not a {FORMAT} file")
    meta = json.loads(blob["metadata"])
    _check(path, meta)
    actor = DeployedActor(meta["obs_dim"], meta["action_dim"], meta["hidden"])
    try:
        actor.load_state_dict(blob["state_dict"])
    except RuntimeError as exc:
        raise PolicyFileError(f"policy file {path}: weights do not match its metadata "
                              f"({str(exc).splitlines()[0][:200]})") from exc
    actor.eval()
    return actor, meta


class PolicyController:
    """A learned policy as a controller: observation (+ prior at time t) -> physical action."""

    def __init__(self, actor: DeployedActor, metadata: dict, name: str):
        self.actor = actor
        self.metadata = metadata
        self.name = name
        gait = metadata.get("gait")
        self.prior = BoundGait(**gait) if gait else None
        self.residual_scale = float(metadata.get("residual_scale", 0.0))

    def reset(self) -> None:
        """Stateless: nothing to reset."""

    @torch.no_grad()
    def act(self, observation: np.ndarray, time_s: float) -> np.ndarray:
        """Deterministic physical action."""
        out = self.actor(torch.as_tensor(observation, dtype=torch.float32)).numpy()
        prior = self.prior.action(time_s) if self.prior is not None else None
        return A.compose(out, prior, self.residual_scale)


def load_policy(path: Path) -> PolicyController:
    """A policy file as a controller."""
    actor, meta = read_policy(path)
    return PolicyController(actor, meta, str(path))


def gait_metadata(gait: BoundGait | None) -> dict | None:
    """The prior gait as JSON-able metadata."""
    return asdict(gait) if gait is not None else None
