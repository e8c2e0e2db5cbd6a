"""What a policy's output acts on: nothing, the scripted bound, or the rhythm generator.

The one mapping from a policy's raw output in [-1, 1]^k to the physical 5-D action; the
training env and every learned controller (in-process evaluation and policy_node) hold
a Prior and call it once per control step. Output layouts (k = output_dim):

- 'none' (5): the normalised action itself (the study's method);
- 'scripted' (5): a residual of at most residual_scale, in normalised action units, on
  the scripted bound's action at sim time t (the released policies);
- 'rhythm' (7): the same residual on the rhythm generator's action at its phase phi_t,
  then the generator's frequency and its stride scale (rhythm.py: the step order).

A prior may carry the lateral stabiliser (lateral.py): its physical action is then 7-D,
the five and the left-right differentials the stabiliser takes from the observation.
A stabiliser with `steer_residual` adds one policy output after the others,
`lateral.steer_residual` in [-1, 1], which adds to the heading law's steering.
A prior with `rates` also gives the policy the body's roll, pitch and yaw rates,
differences of the observation's Euler angles over one control period (controller state
like the phase: the env, the in-process evaluation and policy_node see the same
quaternions and so the same rates; 0 at the first step after a reset).
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from stoch2_policy import action as A
from stoch2_policy import observation as O
from stoch2_policy.gait import BoundGait
from stoch2_policy.lateral import LATERAL_ADDED, QUAT, STEER_NAMES, LateralConfig, LateralStabilizer
from stoch2_policy.rhythm import RhythmConfig, RhythmGenerator
from stoch2_sim.config import SimConfig, is_real
from stoch2_sim.geometry import rpy_of, wrap_angle

PRIORS = ("scripted", "none", "rhythm")
RHYTHM_NAMES = ("rhythm.frequency_hz", "rhythm.stride_scale")
"""Outputs of a rhythm policy after the 5-D residual."""
FREQUENCY, STRIDE = 5, 6  # indices of the rhythm outputs
GENERATOR_KIND = "bound_rhythm/1"
"""The rhythm generator as policy files name it (rhythm.py's phase and step order)."""


class Prior:
    """Policy output -> physical 5-D action for one prior; holds the rhythm's phase."""

    def __init__(self, kind: str, residual_scale: float = 0.5, gait: BoundGait | None = None,
                 rhythm: RhythmConfig | None = None, lateral: LateralConfig | None = None,
                 rates: bool = False, rates_dt_s: float | None = None):
        if kind not in PRIORS:
            raise ValueError(f"prior must be one of {list(PRIORS)}, got {kind!r}")
        self.kind = kind
        self.residual_scale = 0.0 if kind == "none" else float(residual_scale)
        self.gait = None if kind == "none" else (gait or BoundGait())
        self.rhythm = RhythmGenerator(rhythm, self.gait) if kind == "rhythm" else None
        self.frequency_hz = self.gait.frequency_hz if kind == "scripted" else float("nan")
        """The generator's frequency of the last step [Hz] (the fixed clock for 'scripted')."""
        self.lateral = (LateralStabilizer(lateral) if lateral is not None and lateral.active
                        else None)
        if not isinstance(rates, bool):
            raise ValueError(f"rates must be true or false, got {rates!r}")
        self.rates = rates
        if (self.rhythm and self.lateral
                and self.rhythm.config.control_dt_s != self.lateral.config.control_dt_s):
            raise ValueError(f"lateral.control_dt_s is {self.lateral.config.control_dt_s!r}, "
                             f"but generator.control_dt_s is "
                             f"{self.rhythm.config.control_dt_s!r}: one prior, one control period")
        clocked = self.rhythm or self.lateral  # a part that records its own control period
        if clocked is not None:  # the rates use it: one copy of the period in the file
            if rates_dt_s is not None and rates_dt_s != clocked.config.control_dt_s:
                raise ValueError(f"rates_dt_s is {rates_dt_s!r}, but the prior steps every "
                                 f"{clocked.config.control_dt_s!r} s")
            rates_dt_s = clocked.config.control_dt_s
        elif rates_dt_s is None:  # files from before rates_dt_s
            rates_dt_s = SimConfig().control_dt_s
        if not (is_real(rates_dt_s) and rates_dt_s > 0):
            raise ValueError(f"rates_dt_s is {rates_dt_s!r}, needs a finite number > 0")
        self.rates_dt_s = float(rates_dt_s)
        """The control period [s] the rates are differenced over."""
        self._last_rpy: tuple[float, float, float] | None = None

    @property
    def steers(self) -> bool:
        """Whether the policy has a steering output (the last one)."""
        return self.lateral is not None and self.lateral.config.steers

    @property
    def output_names(self) -> tuple[str, ...]:
        """What each policy output drives."""
        return (A.ACTION_NAMES + (RHYTHM_NAMES if self.rhythm else ())
                + (STEER_NAMES if self.steers else ()))

    @property
    def output_dim(self) -> int:
        """Number of policy outputs."""
        return len(self.output_names)

    def output_range(self) -> tuple[list[float], list[float]]:
        """Physical (low, high) of what each output drives: the action box, then f and stride."""
        low, high = list(A.ACTION_LOW), list(A.ACTION_HIGH)
        if self.rhythm:
            c = self.rhythm.config
            low += [c.frequency_min_hz, c.stride_min]
            high += [c.frequency_max_hz, c.stride_max]
        if self.steers:
            low.append(-self.lateral.config.steer_residual)
            high.append(self.lateral.config.steer_residual)
        return [float(v) for v in low], [float(v) for v in high]

    @property
    def phase_inputs(self) -> bool:
        """Whether the policy observes the generator's phase."""
        return self.rhythm is not None

    @property
    def rate_inputs(self) -> bool:
        """Whether the policy observes the body's rates."""
        return self.rates

    def reset(self) -> None:
        """Restart the rhythm's phase, the lateral stabiliser and the rates' last angles."""
        self._last_rpy = None
        if self.lateral:
            self.lateral.reset()
        if self.rhythm:
            self.rhythm.reset()
            self.frequency_hz = float("nan")

    def observation(self, observation: np.ndarray | None = None) -> np.ndarray:
        """Inputs the prior adds to the 34-D `observation`: (sin phi, cos phi) for a rhythm,
        then the body rates / RATE_SCALE for a prior with `rates` (which advances them: call
        once per control step), or none."""
        phase = self.rhythm.observation() if self.rhythm else np.zeros(0, dtype=np.float32)
        if not self.rates:
            return phase
        if observation is None:
            raise ValueError("a prior with rates needs the observation")
        return np.concatenate([phase, self._rates(observation[QUAT])]).astype(np.float32)

    def _rates(self, quat_xyzw) -> np.ndarray:
        rpy = rpy_of(quat_xyzw)
        last = self._last_rpy or rpy
        self._last_rpy = rpy
        d = [rpy[0] - last[0], rpy[1] - last[1],
             wrap_angle(rpy[2] - last[2])]
        return np.array(d, dtype=float) / (self.rates_dt_s * O.RATE_SCALE)

    def action(self, output: np.ndarray, time_s: float,
               observation: np.ndarray | None = None) -> np.ndarray:
        """One control step: the policy's raw output -> physical 5-D action (advances phi);
        7-D with the lateral differentials from `observation`'s quaternion when the prior
        carries the stabiliser."""
        physical = self._sagittal(output, time_s)
        if self.lateral is None:
            return physical
        if observation is None:
            raise ValueError("a prior with the lateral stabiliser needs the observation")
        if self.steers:
            return self.lateral.extend(physical, observation, output[-1])
        return self.lateral.extend(physical, observation)

    def _sagittal(self, output: np.ndarray, time_s: float) -> np.ndarray:
        out = np.asarray(output, dtype=float)
        if out.shape != (self.output_dim,):
            raise ValueError(f"policy output: expected {self.output_dim} values for prior "
                             f"{self.kind!r}, got shape {out.shape}")
        if not np.all(np.isfinite(out)):
            raise ValueError(f"policy output: values must be finite, got {out.tolist()}")
        if self.steers:  # the steering output is the lateral stabiliser's (Prior.action)
            out = out[:-1]
        if self.kind == "none":
            return A.compose(out, None, 0.0)
        if self.kind == "scripted":
            return A.compose(out, self.gait.action(time_s), self.residual_scale)
        config = self.rhythm.config
        base = self.rhythm.action(config.stride_scale(out[STRIDE]))
        physical = A.compose(out[:FREQUENCY], base, self.residual_scale)
        self.frequency_hz = config.frequency_hz(out[FREQUENCY])
        self.rhythm.advance(self.frequency_hz)
        return physical

    def metadata(self) -> dict:
        """The prior as policy files record it (JSON-able)."""
        generator = None
        if self.rhythm:
            generator = {"kind": GENERATOR_KIND, **asdict(self.rhythm.config)}
        meta = {"prior": self.kind, "residual_scale": self.residual_scale,
                "gait": asdict(self.gait) if self.gait else None, "generator": generator}
        if self.lateral:  # absent: no stabiliser (and every file from before it)
            meta["lateral"] = asdict(self.lateral.config)
        if self.rates:  # absent: no rate inputs (every file from before them)
            meta["rates"] = True
            if not (self.rhythm or self.lateral):  # else their control_dt_s is the period
                meta["rates_dt_s"] = self.rates_dt_s
        return meta

    @classmethod
    def from_metadata(cls, meta: dict) -> Prior:
        """The prior a policy file records; ValueError naming the field it cannot use."""
        kind = meta.get("prior")
        if kind not in PRIORS:
            raise ValueError(f"prior is {kind!r}, this stack knows {list(PRIORS)}")
        lateral = meta.get("lateral")
        lateral = (None if lateral is None
                   else _build(LateralConfig, lateral, "lateral", optional=LATERAL_ADDED))
        rates = meta.get("rates", False)
        if not isinstance(rates, bool):
            raise ValueError(f"rates is {rates!r}, needs true or false")
        rates_dt_s = meta.get("rates_dt_s")
        if kind == "none":
            scale, gait = 0.0, None
        else:
            scale, gait = meta.get("residual_scale"), _build(BoundGait, meta.get("gait"), "gait")
            if not (is_real(scale) and scale >= 0):
                raise ValueError(f"residual_scale is {scale!r}, needs a finite number >= 0")
        generator = meta.get("generator")
        if kind != "rhythm":
            if generator is not None:
                raise ValueError(f"generator is {generator!r} for prior {kind!r}, needs null")
            return cls(kind, scale, gait, lateral=lateral, rates=rates, rates_dt_s=rates_dt_s)
        if not isinstance(generator, dict) or generator.get("kind") != GENERATOR_KIND:
            got = generator.get("kind") if isinstance(generator, dict) else generator
            raise ValueError(f"generator.kind is {got!r}, this stack knows {GENERATOR_KIND!r}")
        fields = {k: v for k, v in generator.items() if k != "kind"}
        return cls(kind, scale, gait, _build(RhythmConfig, fields, "generator"), lateral, rates,
                   rates_dt_s)


def _build(cls, fields, name: str, optional: dict | None = None):
    """cls(**fields), with an error that names the unknown or missing entries (those in
    `optional`, fields added after files were released, take their defaults)."""
    if not isinstance(fields, dict):
        raise ValueError(f"{name} is {fields!r}, needs an object of {cls.__name__} fields")
    known = cls.__dataclass_fields__
    optional = optional or {}
    unknown = sorted(set(fields) - set(known))
    missing = [k for k in known if k not in fields and k not in optional]
    if unknown:
        raise ValueError(f"{name}.{unknown[0]} is not a {cls.__name__} field this stack knows")
    if missing:
        raise ValueError(f"{name}.{missing[0]} is missing")
    return cls(**fields)

