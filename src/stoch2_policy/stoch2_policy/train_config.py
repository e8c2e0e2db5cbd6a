"""Settings of a training run, and the one way to override them by name.

Names: every TrainConfig field (`steps`, `envs`, `seed`, ...), every EnvConfig field
(`spine`, `v_des`, `sigma`, `prior`, ...; also as `env.<name>`), and every PPOConfig field
as `ppo.<name>`. The train CLI's `--set NAME=VALUE` and the sweep files use them.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import asdict, dataclass, field

from stoch2_policy.checks import CHECK_SECONDS
from stoch2_policy.env import EnvConfig
from stoch2_policy.ppo import PPOConfig


class SettingError(ValueError):
    """A setting that does not exist or whose value does not fit, named."""


@dataclass(frozen=True)
class TrainConfig:
    """One training run (the checkpoint records it; resume refuses a different one)."""

    env: EnvConfig = field(default_factory=EnvConfig)
    steps: int = 2_000_000  # total env steps
    envs: int = field(default_factory=lambda: os.cpu_count() or 1)  # rollout workers
    seed: int = 0
    eval_every: int = 10  # updates between periodic deterministic checks (0: none)
    check_seconds: float = CHECK_SECONDS  # [s] length of each periodic check (> 0)
    init_from: str = ""  # released policy name or file to start the actor from
    critic_warmup: int = 0  # first updates fit only the critic (after init_from)
    critic_warmup_mc: bool = False  # those updates fit lambda = 1 returns (Monte Carlo to the
    #                                 episode's end, bootstrapped only where the rollout cuts)
    overlap: bool = False  # the next rollout runs during the update, one update behind
    ppo: PPOConfig = field(default_factory=PPOConfig)

    def __post_init__(self):
        if not self.check_seconds > 0:  # also refuses NaN
            raise SettingError(f"setting 'check_seconds': {self.check_seconds!r} is not > 0")

    def comparable(self) -> dict:
        """What a resumed run must share with its checkpoint (all but the budget)."""
        d = asdict(self)
        d.pop("steps")
        return d


def _fields(cls) -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(cls)}


def setting_names() -> list[str]:
    """Every name `apply_settings` accepts."""
    top = [n for n in _fields(TrainConfig) if n not in ("env", "ppo")]
    return (top + list(_fields(EnvConfig)) + [f"env.{n}" for n in _fields(EnvConfig)]
            + [f"ppo.{n}" for n in _fields(PPOConfig)])


def _where(name: str) -> tuple[str | None, str]:
    """(sub-config or None for the top level, field name) of a setting name."""
    head, _, tail = name.partition(".")
    if tail and head in ("env", "ppo"):
        return head, tail
    if not tail and name in _fields(TrainConfig) and name not in ("env", "ppo"):
        return None, name
    if not tail and name in _fields(EnvConfig):
        return "env", name
    raise SettingError(f"unknown setting {name!r} (known: {', '.join(setting_names())})")


def _convert(name: str, value, default):
    """`value` as the type of the field's default; SettingError naming the setting."""
    kind = type(default)
    if kind is bool:
        if isinstance(value, str) and value.lower() in ("true", "false", "1", "0"):
            return value.lower() in ("true", "1")
        if isinstance(value, bool):
            return value
    elif kind in (int, float, str):
        try:
            converted = kind(value)
        except (TypeError, ValueError):
            converted = None
        if converted is not None and (kind is not int or float(value) == converted):
            return converted
    raise SettingError(f"setting {name!r}: {value!r} is not a valid {kind.__name__}")


def apply_settings(config: TrainConfig, settings: dict) -> TrainConfig:
    """A copy of `config` with the named settings changed (the original is untouched)."""
    changes: dict[str | None, dict] = {None: {}, "env": {}, "ppo": {}}
    for name, value in settings.items():
        part, key = _where(name)
        target = config if part is None else getattr(config, part)
        default = getattr(target, key)
        changes[part][key] = _convert(name, value, default)
    env = dataclasses.replace(config.env, **changes["env"])
    ppo = dataclasses.replace(config.ppo, **changes["ppo"])
    return dataclasses.replace(config, env=env, ppo=ppo, **changes[None])


def config_from_dict(d: dict) -> TrainConfig:
    """The inverse of `asdict` for a TrainConfig (provenance, checkpoints, sweeps).

    Also reads the flat layout of runs before the env settings had their own section
    (env fields at the top level); names neither layout knows are left out."""
    env_names, top_names = _fields(EnvConfig), _fields(TrainConfig)
    env = dict(d.get("env", {}))
    env.update({k: v for k, v in d.items() if k in env_names and k not in top_names})
    top = {k: v for k, v in d.items() if k in top_names and k not in ("env", "ppo")}
    ppo = {k: v for k, v in d.get("ppo", {}).items() if k in _fields(PPOConfig)}
    return TrainConfig(env=EnvConfig(**env), ppo=PPOConfig(**ppo), **top)
