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
STRUCTURE_KEYS = ("obs_dim", "action_dim", "hidden", "joint_order", "obs_names", "commands")
"""Metadata that describes the network (export_policy writes it); the rest is provenance."""


class PolicyFileError(ValueError):
    """A policy file that cannot be used, with the file and the reason."""


class DeployedActor(nn.Module):
    """Normaliser + actor: raw observation (34-D, or 35-D with the speed command) ->
    policy output in [-1, 1]^5."""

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
    obs_dim = model.normalizer.mean.shape[0]
    commands = list(O.COMMAND_NAMES[:obs_dim - O.OBS_DIM])
    structure = (obs_dim, A.ACTION_DIM, hidden, list(R.MOTOR_JOINTS),
                 list(O.OBS_NAMES) + commands, commands)
    meta = {**dict(zip(STRUCTURE_KEYS, structure, strict=True)), **metadata}
    state = {f"actor.{k}": v for k, v in model.actor.state_dict().items()}
    state.update({f"normalizer.{k}": v for k, v in model.normalizer.state_dict().items()})
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"format": FORMAT, "metadata": json.dumps(meta), "state_dict": state}, path)


def _check(path: Path, meta: dict) -> None:
    commands = meta.get("commands", [])
    if list(commands) != list(O.COMMAND_NAMES[:len(commands)]):
        raise PolicyFileError(f"policy file {path}: commands {commands!r} are not known here "
                              f"(this stack offers {list(O.COMMAND_NAMES)!r})")
    expected = {"obs_dim": O.OBS_DIM + len(commands), "action_dim": A.ACTION_DIM,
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
    """A learned policy as a controller: observation (+ prior at time t) -> physical action.

    A speed-conditioned policy also takes the commanded speed (`set_command`); it starts
    at the v_des its metadata records."""

    def __init__(self, actor: DeployedActor, metadata: dict, name: str):
        self.actor = actor
        self.metadata = metadata
        self.name = name
        gait = metadata.get("gait")
        self.prior = BoundGait(**gait) if gait else None
        self.residual_scale = float(metadata.get("residual_scale", 0.0))
        self.takes_command = bool(metadata.get("commands"))
        env = metadata.get("env_config", {})
        self.command_range = (float(env.get("v_des_min", -np.inf)),
                              float(env.get("v_des_max", np.inf)))
        self.v_des = float(metadata.get("v_des", 0.0))

    def reset(self) -> None:
        """Stateless: nothing to reset."""

    def set_command(self, v_des: float) -> None:
        """Commanded forward speed [m/s]; ValueError outside the range it was trained on.

        A fixed-speed policy ignores it (it runs the speed it was trained for)."""
        lo, hi = self.command_range
        if not np.isfinite(v_des):
            raise ValueError(f"commanded speed must be finite, got {v_des!r}")
        if self.takes_command and not lo <= v_des <= hi:
            raise ValueError(f"commanded speed {v_des:g} m/s is outside the range "
                             f"[{lo:g}, {hi:g}] policy {self.name} was trained on")
        self.v_des = float(v_des)

    @torch.no_grad()
    def act(self, observation: np.ndarray, time_s: float) -> np.ndarray:
        """Deterministic physical action."""
        if self.takes_command:
            observation = O.with_command(observation, self.v_des)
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


def warm_start(model: ActorCritic, path: Path, command_range: tuple[float, float] | None) -> dict:
    """Load a released policy's actor and normaliser into `model` (its critic stays new).

    When `model` takes the speed command and the file does not, the command enters
    through new zero weights (so the loaded behaviour is unchanged at first) and its
    normaliser statistics start at those of a uniform draw over `command_range`.
    Returns the file's metadata."""
    actor, meta = read_policy(path)
    old_dim, new_dim = meta["obs_dim"], model.normalizer.mean.shape[0]
    if new_dim < old_dim or (new_dim > old_dim and command_range is None):
        raise PolicyFileError(f"policy file {path}: takes {old_dim} inputs, this run {new_dim}")
    targets = model.actor.state_dict()  # views of model's parameters
    with torch.no_grad():
        for name, param in actor.actor.state_dict().items():
            target = targets[name]
            if target.shape == param.shape:
                target.copy_(param)
            else:  # first layer: extra input columns
                target.zero_()
                target[:, :old_dim] = param
        model.normalizer.mean[:old_dim] = actor.normalizer.mean
        model.normalizer.var[:old_dim] = actor.normalizer.var
        if new_dim > old_dim:
            lo, hi = command_range
            model.normalizer.mean[old_dim:] = 0.5 * (lo + hi)
            model.normalizer.var[old_dim:] = (hi - lo) ** 2 / 12.0
        model.normalizer.count.copy_(actor.normalizer.count)
    return meta
