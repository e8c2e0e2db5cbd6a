"""Speed schedules: one controller made of fixed-speed policies, the command picks which.

The study's method trains one policy per target speed, and our attempts at one
speed-conditioned policy did not learn to follow the command (docs/study/ablations). A
schedule puts the per-speed policies of one model behind the Controller interface, as
gain scheduling does with a family of linear controllers: `set_command(v)` switches to the
policy trained nearest to v (ties go to the slower one). The policies share their prior's
settings, so the schedule holds one prior (the rhythm's phase, the lateral stabiliser)
under all of their actors: a switch does not restart the bound, and over `blend_s` after
it the raw output fades linearly from the old actor's to the new one's. A command given
before the first step (the policy node's start-up v_des) is not a switch: that entry
runs from the start, in the graph as in-process. A schedule file is JSON:

    {"format": "stoch2-schedule/1", "blend_s": 0.5,
     "policies": {"0.5": "spine_lateral_v0.5.pt", "1.0": "spine_lateral_v1.0.pt"}}

with each file relative to the schedule's folder and trained at the speed it is listed
under. An optional `"commands": [lo, hi]` widens the range of commands the schedule takes
beyond its trained speeds (lo at most the slowest, hi at least the fastest): a command
outside the trained speeds runs the nearest policy, as a saturated command would. Without
it the schedule takes commands from its slowest trained speed to its fastest. Loading
refuses a schedule whose policies disagree on the robot (spine mode and spine torque limit)
or on the prior, naming the file and the field.

An optional `"interpolated": {"1.5": {"between": [1.0, 2.0], "weight": 0.3}}` adds entries
between two trained speeds, as gain scheduling interpolates between the controllers of its
design points: the entry's raw output is (1 - weight) of the slower policy's plus weight of
the faster one's, through the one prior. A command picks the nearest entry, trained or
interpolated. The speed a blend runs at is not linear in its weight, so the weight is set
by measurement (docs/study/ablations/rules.md, thirteenth stop), not from the speeds.

A trained speed may list several files, `"2.0": ["v2.pt", "v2_b.pt"]`: an ensemble, whose
raw output is the mean of its members' (action averaging over policies trained at that
speed, as a bagged controller averages its members). Every member must have been trained at
that speed, and the members of one ensemble must agree on their inputs and outputs to the
field (the body rates, the steering output and its lateral settings).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from stoch2_policy import observation as O
from stoch2_policy.controllers import SCHEDULE_SUFFIX as SUFFIX  # noqa: F401  (re-exported)
from stoch2_policy.lateral import LATERAL_ADDED, STEER_NAMES
from stoch2_policy.prior import Prior
from stoch2_sim.config import SimConfig, is_real

SCHEDULE_FORMAT = "stoch2-schedule/1"
BLEND_S = 0.5  # [s] default crossfade after a switch
SHARED = ("spine", "prior", "residual_scale", "gait", "generator", "lateral", "obs_names",
          "action_names")
"""Metadata every policy of a schedule must share (the robot, the prior, the layouts; the
body-rate inputs may differ between entries: the schedule's prior computes them for those
that take them; so may the steering output: an entry without one steers by the law alone,
and the entries that have one must agree on its steer_residual)."""


def _shared(meta: dict, field: str):
    """meta[field] as the SHARED check compares it (obs_names without the rate inputs,
    action_names without the steering output; a lateral entry without steer_residual and
    with the fields that files from before them lack at their defaults)."""
    value = meta.get(field)
    if field == "obs_names" and isinstance(value, list):
        return [n for n in value if n not in O.RATE_NAMES]
    if field == "action_names" and isinstance(value, list):
        return [n for n in value if n not in STEER_NAMES]
    if field == "lateral" and isinstance(value, dict):
        return {**LATERAL_ADDED, **value, "steer_residual": 0.0}
    return value


def _steer_residual(meta: dict) -> float:
    return float((meta.get("lateral") or {}).get("steer_residual", 0.0))


class ScheduleError(ValueError):
    """A schedule file that cannot be used; the message names the file and the field."""


def _speed(key: str, path: Path) -> float:
    try:
        v = float(key)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and v > 0.0):
        raise ScheduleError(f"{path}: policies key {key!r} is not a speed in m/s (> 0)")
    return v


def _torque_limit(meta: dict) -> float | None:
    return (meta.get("env_config") or {}).get("spine_torque_limit_nm")


@dataclass(frozen=True)
class Interpolated:
    """A schedule entry between two trained speeds: (1 - weight) of the slower one's raw
    output plus weight of the faster one's."""

    low: float
    high: float
    weight: float

    def describe(self, policies: dict) -> str:
        """e.g. '0.7 x v1.pt + 0.3 x v2.pt'."""
        return (f"{1.0 - self.weight:g} x {Path(policies[self.low].name).name} + "
                f"{self.weight:g} x {Path(policies[self.high].name).name}")


@dataclass(frozen=True)
class Ensemble:
    """A trained speed's entry of several policies: the mean of their raw outputs."""

    members: tuple

    @property
    def metadata(self) -> dict:
        """The first member's (the members agree on every field a schedule checks)."""
        return self.members[0].metadata

    @property
    def prior(self):
        return self.members[0].prior

    @property
    def name(self) -> str:
        """e.g. 'mean of v2.pt, v2_b.pt'."""
        return "mean of " + ", ".join(Path(m.name).name for m in self.members)


class ScheduledController:
    """Fixed-speed policies keyed by their target speed over one prior (and entries
    interpolated between them); the command picks the active entry."""

    def __init__(self, policies: dict[float, object], name: str, blend_s: float = BLEND_S,
                 commands: tuple[float, float] | None = None,
                 interpolated: dict[float, Interpolated] | None = None):
        if not policies:
            raise ScheduleError(f"{name}: a schedule needs at least one policy")
        self.name = name
        self.policies = dict(sorted(policies.items()))
        interpolated = check_interpolated(interpolated or {}, tuple(self.policies), name)
        self.entries = dict(sorted({**self.policies, **interpolated}.items()))
        self.speeds = tuple(self.entries)
        self.commands = check_commands(commands, tuple(self.policies), name)
        self.v_des = self.speeds[-1]
        self.active = self.entries[self.v_des]
        first = self.active.metadata
        rates = any(p.prior.rate_inputs for p in self.policies.values())
        prior = {**first, "rates": rates}
        steering = [p for p in reversed(self.policies.values()) if _steer_residual(p.metadata)]
        for other in steering[1:]:  # the fastest steering entry against the others
            mine, theirs = _steer_residual(steering[0].metadata), _steer_residual(other.metadata)
            if mine != theirs:
                raise ScheduleError(f"{name}: {steering[0].name} and {other.name} differ in "
                                    f"lateral.steer_residual: {mine!r} against {theirs!r}")
        if steering:  # entries without the output give 0: the law's steering, to the bit
            prior["lateral"] = {**first["lateral"],
                                "steer_residual": _steer_residual(steering[0].metadata)}
        self.prior = Prior.from_metadata(prior)
        rhythm = self.prior.rhythm
        dt = rhythm.config.control_dt_s if rhythm else SimConfig().control_dt_s
        self.blend_steps = max(0, round(blend_s / dt))
        self._previous, self._blend_left, self._steps = None, 0, 0
        schedule = {f"{v:g}": (e.describe(self.policies) if isinstance(e, Interpolated)
                               else e.name) for v, e in self.entries.items()}
        self.metadata = {**first, "v_des": self.v_des, "schedule": schedule}

    def nearest(self, v_des: float) -> float:
        """The entry's speed the schedule uses for command `v_des` (ties: the slower)."""
        return min(self.speeds, key=lambda v: (abs(v - v_des), v))

    def set_command(self, v_des: float) -> None:
        """Switch to the policy nearest `v_des`; ValueError outside the scheduled range."""
        if not np.isfinite(v_des):
            raise ValueError(f"commanded speed must be finite, got {v_des!r}")
        lo, hi = self.commands
        if not lo <= v_des <= hi:
            raise ValueError(f"commanded speed {v_des:g} m/s is outside the range [{lo:g}, "
                             f"{hi:g}] schedule {self.name} covers")
        speed = self.nearest(v_des)
        if self.entries[speed] is not self.active:
            if self._steps > 0:  # the bound is running: crossfade (before it: at once)
                self._previous, self._blend_left = self.active, self.blend_steps
            self.active = self.entries[speed]
        self.v_des = speed
        self.metadata["v_des"] = speed

    def reset(self) -> None:
        """Restart the prior (the phase, the stabiliser) and end any crossfade."""
        self.prior.reset()
        self._previous, self._blend_left, self._steps = None, 0, 0

    @torch.no_grad()
    def act(self, observation: np.ndarray, time_s: float) -> np.ndarray:
        """The active actor's output (crossfaded from the previous one's just after a
        switch) through the schedule's prior: as PolicyController.act for one policy."""
        extra = self.prior.observation(observation)
        out = self._output(self.active, observation, extra)
        self._steps += 1
        if self._blend_left > 0:
            w = self._blend_left / (self.blend_steps + 1)
            out = w * self._output(self._previous, observation, extra) + (1.0 - w) * out
            self._blend_left -= 1
        return self.prior.action(out, time_s, observation)

    def _output(self, policy, observation: np.ndarray, extra: np.ndarray) -> np.ndarray:
        """One entry's output; `extra` is the schedule prior's inputs, without the rates
        for an entry that does not take them."""
        if isinstance(policy, Ensemble):
            return np.mean([self._output(m, observation, extra) for m in policy.members],
                           axis=0, dtype=np.float64).astype(np.float32)
        if isinstance(policy, Interpolated):
            low = self._output(self.policies[policy.low], observation, extra)
            high = self._output(self.policies[policy.high], observation, extra)
            return (1.0 - policy.weight) * low + policy.weight * high
        if self.prior.rate_inputs and not policy.prior.rate_inputs:
            extra = extra[:len(extra) - len(O.RATE_NAMES)]
        x = torch.as_tensor(O.policy_input(observation, extra, None), dtype=torch.float32)
        out = policy.actor(x).numpy()
        if self.prior.steers and not policy.prior.steers:
            out = np.append(out, np.float32(0.0))
        return out


def check_commands(commands, speeds: tuple[float, ...], name: str) -> tuple[float, float]:
    """The command range (lo, hi) of a schedule with trained `speeds` (None: the trained
    speeds' own range); ScheduleError naming `commands` when it does not cover them."""
    if commands is None:
        return speeds[0], speeds[-1]
    ok = (isinstance(commands, (list, tuple)) and len(commands) == 2
          and all(is_real(v) for v in commands))
    if not ok or not 0.0 < commands[0] <= speeds[0] or commands[1] < speeds[-1]:
        raise ScheduleError(f"{name}: commands is {commands!r}, needs [lo, hi] m/s with "
                            f"0 < lo <= {speeds[0]:g} (the slowest trained speed) and "
                            f"hi >= {speeds[-1]:g} (the fastest)")
    return float(commands[0]), float(commands[1])


def check_interpolated(interpolated: dict[float, Interpolated], trained: tuple[float, ...],
                       name: str) -> dict[float, Interpolated]:
    """Interpolated entries checked against the trained speeds; ScheduleError naming the
    entry when one is not strictly between two trained speeds or its weight not in [0, 1]."""
    for speed, entry in interpolated.items():
        where = f"{name}: interpolated entry {speed:g} m/s"
        if speed in trained:
            raise ScheduleError(f"{where} is also a trained speed")
        if entry.low not in trained or entry.high not in trained:
            raise ScheduleError(f"{where}: between {[entry.low, entry.high]} must name two "
                                f"trained speeds of {list(trained)}")
        if not entry.low < speed < entry.high:
            raise ScheduleError(f"{where} is not between {entry.low:g} and {entry.high:g}")
        if not (is_real(entry.weight) and 0.0 <= entry.weight <= 1.0):
            raise ScheduleError(f"{where}: weight is {entry.weight!r}, needs 0 <= weight <= 1")
    return dict(sorted(interpolated.items()))


def _interpolated(raw, path: Path) -> dict[float, Interpolated]:
    """A schedule document's "interpolated" field ({} when absent), checked for form;
    ScheduleError naming what is wrong."""
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise ScheduleError(f"{path}: interpolated must map speeds to entries")
    out = {}
    for key, entry in raw.items():
        speed = _speed(key, path)
        between = entry.get("between") if isinstance(entry, dict) else None
        weight = entry.get("weight") if isinstance(entry, dict) else None
        if not (isinstance(between, list) and len(between) == 2
                and all(is_real(v) for v in between) and is_real(weight)):
            raise ScheduleError(f"{path}: interpolated entry {key!r} is {entry!r}, needs "
                                '{"between": [slower, faster], "weight": w}')
        out[speed] = Interpolated(float(between[0]), float(between[1]), float(weight))
    return out


def read_entries(path: Path) -> tuple[dict[float, str | tuple[str, ...]], float,
                                      tuple[float, float] | None, dict[float, Interpolated]]:
    """A schedule file's entries (speed -> file as written, or a tuple of files for an
    ensemble), blend_s, command range (None
    when the file names none) and interpolated entries ({} when none), checked for form only
    (no policy is loaded); ScheduleError naming what is wrong."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ScheduleError(f"{path}: cannot read a schedule: {exc}") from exc
    if not isinstance(doc, dict) or doc.get("format") != SCHEDULE_FORMAT:
        got = doc.get("format") if isinstance(doc, dict) else doc
        raise ScheduleError(f"{path}: format {got!r}, this stack reads {SCHEDULE_FORMAT!r}")
    raw = doc.get("policies")
    if not isinstance(raw, dict) or not raw:
        raise ScheduleError(f"{path}: policies must map speeds to policy files")
    entries: dict[float, str | tuple[str, ...]] = {}
    for key, file in raw.items():
        speed = _speed(key, path)
        if speed in entries:
            raise ScheduleError(f"{path}: speed {speed:g} m/s is listed twice")
        if isinstance(file, list):
            if not file or not all(isinstance(f, str) and f for f in file):
                raise ScheduleError(f"{path}: policies entry {key!r} is {file!r}, needs a "
                                    "file or a non-empty list of files (an ensemble)")
            if len(set(file)) != len(file):
                raise ScheduleError(f"{path}: ensemble {key!r} lists a file twice: {file!r}")
            entries[speed] = tuple(file)
        elif isinstance(file, str) and file:
            entries[speed] = file
        else:
            raise ScheduleError(f"{path}: policies entry {key!r} is {file!r}, needs a file "
                                "or a non-empty list of files (an ensemble)")
    blend = doc.get("blend_s", BLEND_S)
    if not (is_real(blend) and blend >= 0.0):
        raise ScheduleError(f"{path}: blend_s is {blend!r}, needs a number of seconds >= 0")
    commands = doc.get("commands")
    if commands is not None:
        commands = check_commands(commands, tuple(sorted(entries)), str(path))
    return entries, float(blend), commands, _interpolated(doc.get("interpolated"), path)


def read_schedule(path: Path) -> ScheduledController:
    """A schedule file as a controller; ScheduleError naming what is wrong."""
    path = Path(path)
    entries, blend, commands, interpolated = read_entries(path)
    policies, first = {}, None
    for speed, files in entries.items():
        members = []
        for file in (files if isinstance(files, tuple) else (files,)):
            policy = _entry_policy(path, speed, file)
            if first is None:
                first = (file, policy.metadata)
            else:
                _check_shared(path, file, policy.metadata, *first)
            if members:
                _check_member(path, speed, file, policy.metadata, members[0].metadata)
            members.append(policy)
        policies[speed] = Ensemble(tuple(members)) if isinstance(files, tuple) else members[0]
    return ScheduledController(policies, str(path), blend, commands, interpolated)


def _entry_policy(path: Path, speed: float, file: str):
    """The policy `file` of schedule `path` listed under `speed`, loaded and checked to be a
    fixed-speed policy trained at that speed."""
    from stoch2_policy.policy_file import PolicyFileError, load_policy

    try:
        policy = load_policy(path.parent / file)
    except (PolicyFileError, OSError) as exc:
        raise ScheduleError(f"{path}: policy for {speed!r} m/s: {exc}") from exc
    if policy.takes_command:
        raise ScheduleError(f"{path}: {file} is speed-conditioned; a schedule holds "
                            "fixed-speed policies")
    trained = float(policy.metadata.get("v_des", math.nan))
    if not math.isclose(trained, speed, abs_tol=1e-9):
        raise ScheduleError(f"{path}: {file} was trained at v_des {trained:g} m/s, "
                            f"listed under {speed!r}")
    return policy


def _check_shared(path: Path, file: str, meta: dict, first_file: str, first: dict) -> None:
    """ScheduleError naming the field where `meta` and the schedule's first policy's differ
    in what every entry must share."""
    for field in SHARED:
        mine, theirs = _shared(meta, field), _shared(first, field)
        if mine != theirs:
            raise ScheduleError(f"{path}: {file} and {first_file} differ in {field}: "
                                f"{mine!r} against {theirs!r}")
    if _torque_limit(meta) != _torque_limit(first):
        raise ScheduleError(f"{path}: {file} and {first_file} differ in "
                            f"env_config.spine_torque_limit_nm: {_torque_limit(meta)!r}"
                            f" against {_torque_limit(first)!r}")


ENSEMBLE_SAME = ("obs_names", "action_names", "lateral")
"""What the members of one ensemble must agree on as written (the rate inputs, the steering
output and its setting included), beyond what every schedule entry shares."""


def _as_written(meta: dict, field: str):
    """meta[field], a lateral entry with the fields files from before them lack at their
    defaults (steer_residual 0: no steering output)."""
    value = meta.get(field)
    if field == "lateral" and isinstance(value, dict):
        return {**LATERAL_ADDED, **value}
    return value


def _check_member(path: Path, speed: float, file: str, meta: dict, first: dict) -> None:
    for field in ENSEMBLE_SAME:
        mine, theirs = _as_written(meta, field), _as_written(first, field)
        if mine != theirs:
            raise ScheduleError(f"{path}: ensemble {speed:g} m/s: {file} differs from its "
                                f"first member in {field}: {mine!r} against {theirs!r}")


def write_schedule(path: Path, files: dict[float, str | tuple[str, ...]],
                   blend_s: float = BLEND_S,
                   commands: tuple[float, float] | None = None,
                   interpolated: dict[float, Interpolated] | None = None) -> Path:
    """Write a schedule of `files` (speed -> file relative to the schedule's folder, or a
    tuple of them for an ensemble) taking `commands` (None: its trained speeds' range), with
    `interpolated` entries if any."""
    doc = {"format": SCHEDULE_FORMAT, "blend_s": blend_s,
           "policies": {f"{v:g}": ([str(x) for x in f] if isinstance(f, (tuple, list))
                                   else str(f)) for v, f in sorted(files.items())}}
    if commands is not None:
        doc["commands"] = [float(v) for v in check_commands(commands, tuple(sorted(files)),
                                                            str(path))]
    if interpolated:
        check_interpolated(interpolated, tuple(sorted(files)), str(path))
        doc["interpolated"] = {f"{v:g}": {"between": [e.low, e.high], "weight": e.weight}
                               for v, e in sorted(interpolated.items())}
    Path(path).write_text(json.dumps(doc, indent=2) + "\n")
    return Path(path)
