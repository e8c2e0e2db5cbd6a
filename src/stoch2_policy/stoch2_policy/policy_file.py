"""Exported policies: one safe, validated file with the normaliser folded in.

The file is a `torch.save` of plain tensors and JSON-able metadata, read back with
`torch.load(weights_only=True)`, which refuses arbitrary pickled code.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch
from torch import nn

from stoch2_policy import observation as O
from stoch2_policy.gait import BoundGait
from stoch2_policy.lateral import STEER_NAMES
from stoch2_policy.ppo import ActorCritic, Normalizer, mlp
from stoch2_policy.prior import Prior
from stoch2_sim import robot as R

FORMAT = "stoch2-policy/2"
"""Files that record their whole layout: observation names and scales, action names and
ranges, the prior and its generator."""
FORMAT_V1 = "stoch2-policy/1"
"""The released files before the layout was recorded; read as the layout they were
trained with (scales 10 rad/s and 7 N m, the 5-D action, the prior their gait names)."""
LAYOUT_KEYS = ("obs_dim", "obs_names", "obs_scales", "commands", "action_dim", "action_names",
               "action_low", "action_high", "joint_order")
"""The layout a file records, checked entry by entry against what this stack builds."""
STRUCTURE_KEYS = ("hidden", "generator", *LAYOUT_KEYS)
"""Metadata that describes the network and its layout (export_policy writes it); the rest,
with the prior, its residual scale and gait, is provenance."""


class PolicyFileError(ValueError):
    """A policy file that cannot be used, with the file and the reason."""


class DeployedActor(nn.Module):
    """Normaliser + actor: raw policy input (layout: `layout`) -> policy output in [-1, 1]^k."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: list[int]):
        super().__init__()
        self.normalizer = Normalizer(obs_dim)
        self.actor = mlp([obs_dim, *hidden, act_dim], nn.Tanh())

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Deterministic action (the mean)."""
        return self.actor(self.normalizer(obs))


def layout(prior: Prior, command: bool) -> dict:
    """The observation and action layout of a policy on `prior` (JSON-able)."""
    names, scales = O.input_layout(prior.phase_inputs, command, prior.rate_inputs)
    low, high = prior.output_range()
    return {"obs_dim": len(names), "obs_names": list(names), "obs_scales": list(scales),
            "commands": list(O.COMMAND_NAMES) if command else [],
            "action_dim": prior.output_dim, "action_names": list(prior.output_names),
            "action_low": low, "action_high": high, "joint_order": list(R.MOTOR_JOINTS),
            **prior.metadata()}


def _env_config(metadata: dict):
    from stoch2_policy.env import EnvConfig  # training's side: the node never loads the env

    settings = metadata.get("env_config") or {}
    unknown = sorted(set(settings) - set(EnvConfig.__dataclass_fields__))
    if unknown:
        raise ValueError(f"export_policy: env_config.{unknown[0]} is not an EnvConfig field")
    return EnvConfig(**settings)


def export_policy(model: ActorCritic, path: Path, metadata: dict) -> None:
    """Write the deployable part of `model` with its metadata; the layout comes from
    metadata["env_config"] (EnvConfig defaults where absent) and must fit the model."""
    linear = [m.out_features for m in model.actor if isinstance(m, nn.Linear)]
    env = _env_config(metadata)
    lay = layout(env.make_prior(), env.speed_command)
    sizes = {"obs_dim": model.normalizer.mean.shape[0], "action_dim": linear[-1]}
    for key, size in sizes.items():
        if size != lay[key]:
            raise ValueError(f"export_policy: the model's {key} is {size}, env_config (prior "
                             f"{env.prior!r}, speed_command {env.speed_command}) gives {lay[key]}")
    for key, want in lay.items():
        if key in metadata and json.loads(json.dumps(metadata[key])) != want:
            raise ValueError(f"export_policy: metadata {key} is {metadata[key]!r}, its "
                             f"env_config gives {want!r}")
    meta = {**metadata, **lay, "hidden": linear[:-1]}
    state = {f"actor.{k}": v for k, v in model.actor.state_dict().items()}
    state.update({f"normalizer.{k}": v for k, v in model.normalizer.state_dict().items()})
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"format": FORMAT, "metadata": json.dumps(meta), "state_dict": state}, path)


def _differs(key: str, got, want) -> str | None:
    """Where a recorded layout field differs from this stack's, in words (None: it agrees)."""
    if not isinstance(want, list):
        return None if got == want else f"{key} is {got!r}, this stack needs {want!r}"
    if not isinstance(got, list) or len(got) != len(want):
        return f"{key} is {got!r}, this stack needs {want!r}"
    for i, (g, w) in enumerate(zip(got, want, strict=True)):
        same = (isinstance(g, (int, float)) and not isinstance(w, str)
                and math.isclose(g, w, rel_tol=1e-12)) or g == w
        if not same:
            return f"{key}[{i}] is {g!r}, this stack needs {w!r}"
    return None


def _check(path: Path, meta: dict, version: str) -> dict:
    """The file's metadata with its layout checked (and, for v1, filled in); PolicyFileError
    naming the first field that differs from what this stack builds."""
    commands = meta.get("commands") or []
    if list(commands) != list(O.COMMAND_NAMES[:len(commands)]):
        raise PolicyFileError(f"policy file {path}: commands {commands!r} are not known here "
                              f"(this stack offers {list(O.COMMAND_NAMES)!r})")
    if version == FORMAT_V1:
        meta = {**meta, "prior": "scripted" if meta.get("gait") else "none", "generator": None}
    try:
        prior = Prior.from_metadata(meta)
    except ValueError as exc:
        raise PolicyFileError(f"policy file {path}: {exc}") from exc
    want = layout(prior, bool(commands))
    for key in LAYOUT_KEYS:
        if key not in meta and version == FORMAT_V1:
            continue  # v1 files did not record it: the layout they were trained with
        problem = _differs(key, meta.get(key), want[key]) if key in meta else f"{key} is missing"
        if problem:
            raise PolicyFileError(f"policy file {path}: {problem}")
    return {**meta, **{k: want[k] for k in LAYOUT_KEYS}, "format": version}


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
    version = blob.get("format") if isinstance(blob, dict) else None
    if version not in (FORMAT, FORMAT_V1):
        raise PolicyFileError(f"policy file {path}: format {version!r} is not one this stack "
                              f"reads ({FORMAT!r}, {FORMAT_V1!r})")
    try:
        meta = json.loads(blob["metadata"])
    except (KeyError, TypeError, ValueError) as exc:
        raise PolicyFileError(f"policy file {path}: metadata missing or not JSON") from exc
    if not isinstance(meta, dict):
        raise PolicyFileError(f"policy file {path}: metadata is not an object")
    meta = _check(path, meta, version)
    hidden = meta.get("hidden")
    if not (isinstance(hidden, list) and all(isinstance(h, int) and h > 0 for h in hidden)):
        raise PolicyFileError(f"policy file {path}: hidden is {hidden!r}, needs layer sizes")
    actor = DeployedActor(meta["obs_dim"], meta["action_dim"], hidden)
    try:
        actor.load_state_dict(blob.get("state_dict", {}))
    except (RuntimeError, TypeError, AttributeError) as exc:
        raise PolicyFileError(f"policy file {path}: weights do not match its metadata "
                              f"({str(exc).splitlines()[0][:200]})") from exc
    actor.eval()
    return actor, meta


class PolicyController:
    """A learned policy as a controller: observation -> actor -> its prior -> physical action.

    The prior is the env's (`prior.Prior`): for a rhythm policy it holds the phase, which
    `reset()` restarts and every `act()` advances by one control step. A speed-conditioned
    policy also takes the commanded speed (`set_command`); it starts at the v_des its
    metadata records."""

    def __init__(self, actor: DeployedActor, metadata: dict, name: str):
        self.actor = actor
        self.metadata = metadata
        self.name = name
        self.prior = Prior.from_metadata(metadata)
        self.takes_command = bool(metadata.get("commands"))
        env = metadata.get("env_config", {})
        self.command_range = (float(env.get("v_des_min", -np.inf)),
                              float(env.get("v_des_max", np.inf)))
        self.v_des = float(metadata.get("v_des", 0.0))

    def reset(self) -> None:
        """Restart the prior's state (the rhythm's phase, the stabiliser, the rates)."""
        self.prior.reset()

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
        """Deterministic physical action for the 34-D observation at sim time `time_s`."""
        command = self.v_des if self.takes_command else None
        x = O.policy_input(observation, self.prior.observation(observation), command)
        out = self.actor(torch.as_tensor(x, dtype=torch.float32)).numpy()
        return self.prior.action(out, time_s, observation)


def load_policy(path: Path) -> PolicyController:
    """A policy file as a controller."""
    actor, meta = read_policy(path)
    return PolicyController(actor, meta, str(path))


def _grown_shapes(state: dict, obs_dim: int, act_dim: int) -> list[tuple[int, ...]]:
    """The shapes of actor state dict `state` with `obs_dim` inputs and `act_dim` outputs."""
    keys = list(state)
    shapes = []
    for k in keys:
        shape = list(state[k].shape)
        if k == keys[0]:  # the first layer's weight: (hidden, inputs)
            shape[1] = obs_dim
        if k in keys[-2:]:  # the last layer's weight and bias: outputs first
            shape[0] = act_dim
        shapes.append(tuple(shape))
    return shapes


def gait_metadata(gait: BoundGait | None) -> dict | None:
    """The prior gait as JSON-able metadata."""
    return asdict(gait) if gait is not None else None


def warm_start(model: ActorCritic, path: Path, command_range: tuple[float, float] | None,
               obs_names: tuple[str, ...] | None = None,
               action_names: tuple[str, ...] | None = None) -> dict:
    """Load a released policy's actor and normaliser into `model` (its critic stays new).

    When `model` takes inputs the file does not, after the file's own (the speed command,
    the body rates: `obs_names`, the run's input names; without them, extra inputs are
    taken to be the command), they enter through new zero weights, so the loaded
    behaviour is unchanged at first. Their normaliser statistics start at those of a
    uniform draw over `command_range` for the command, and at mean 0, variance 1 (the
    scaled rates' own order) for the rates.

    A run may also add the steering output after the file's outputs (`action_names`, the
    run's output names): its row of the last layer starts at zero, so the policy first
    steers by the law alone (tanh(0) = 0). Returns the file's metadata."""
    actor, meta = read_policy(path)
    old_dim, new_dim = meta["obs_dim"], model.normalizer.mean.shape[0]
    old_out, new_out = meta["action_dim"], model.log_std.shape[0]
    outputs = list(action_names) if action_names is not None else list(meta["action_names"])
    added = outputs[old_out:]
    if (new_out < old_out or outputs[:old_out] != list(meta["action_names"])
            or len(outputs) != new_out or any(n not in STEER_NAMES for n in added)):
        raise PolicyFileError(f"policy file {path}: has {old_out} outputs, this run {new_out}"
                              f" (a run may only add the steering output after the file's)")
    old_names = list(meta["obs_names"])
    names = list(obs_names) if obs_names is not None else (
        old_names + list(O.COMMAND_NAMES) * (new_dim - old_dim))
    extra = names[old_dim:]
    if new_dim < old_dim or names[:old_dim] != old_names or len(names) != new_dim:
        raise PolicyFileError(f"policy file {path}: takes {old_dim} inputs, this run {new_dim}"
                              f" (a run may only add inputs after the file's own)")
    if set(O.COMMAND_NAMES) & set(extra) and command_range is None:
        raise PolicyFileError(f"policy file {path}: takes {old_dim} inputs, this run {new_dim}")
    unknown = [n for n in extra if n not in O.COMMAND_NAMES + O.RATE_NAMES]
    if unknown:
        raise PolicyFileError(f"policy file {path}: this run adds input {unknown[0]!r}, which "
                              f"a warm start cannot fill")
    targets = model.actor.state_dict()  # views of model's parameters
    if [tuple(v.shape) for v in targets.values()] != _grown_shapes(actor.actor.state_dict(),
                                                                  new_dim, new_out):
        raise PolicyFileError(f"policy file {path}: hidden layers {meta['hidden']} differ "
                              f"from this run's")
    with torch.no_grad():
        for name, param in actor.actor.state_dict().items():
            target = targets[name]
            if target.shape == param.shape:
                target.copy_(param)
            else:  # first layer: extra input columns; last layer: extra output rows
                target.zero_()
                target[tuple(slice(0, n) for n in param.shape)] = param
        model.normalizer.mean[:old_dim] = actor.normalizer.mean
        model.normalizer.var[:old_dim] = actor.normalizer.var
        for k, name in enumerate(extra, start=old_dim):
            if name in O.COMMAND_NAMES:
                lo, hi = command_range
                mean, var = 0.5 * (lo + hi), (hi - lo) ** 2 / 12.0
            else:
                mean, var = 0.0, 1.0
            model.normalizer.mean[k], model.normalizer.var[k] = mean, var
        model.normalizer.count.copy_(actor.normalizer.count)
    return meta
