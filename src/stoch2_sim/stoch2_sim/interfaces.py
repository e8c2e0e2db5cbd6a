"""The ROS 2 topic contract of the Stoch 2 stack, in one place, and its pure-Python cores.

Topic names, message types, QoS, frame ids and rates (docs/interfaces.md), the command
checker every driver applies to /joint_commands, the command watchdog, the node
parameters that map onto SimConfig, and the stamp <-> controller-time conversion.
No rclpy here: the *_node.py files turn these descriptions into rclpy objects.
"""

from __future__ import annotations

import importlib
import math
from collections import Counter
from dataclasses import dataclass, field, fields
from typing import Literal

import numpy as np

from stoch2_sim import robot as R
from stoch2_sim.config import SPINE_MODES, SimConfig, field_comments

# --- frames (REP-105) ------------------------------------------------------------------
ODOM_FRAME = "odom"  # world-fixed, z up, starts at the robot's reset position
BASE_FRAME = "base_link"  # the URDF root link (spine_link), x forward, y left, z up
IMU_FRAME = "imu_link"  # coincides with base_link (the simulated IMU sits on the spine link)


@dataclass(frozen=True)
class QosSpec:
    """A QoS profile described as data (rosbag2's offered_qos_profiles fields)."""

    reliability: str = "reliable"  # 'reliable' or 'best_effort'
    history: str = "keep_last"  # 'keep_last' or 'keep_all'
    depth: int = 100  # [messages] kept by keep_last (1 s at 100 Hz: a lagging reader loses none)
    durability: str = "volatile"  # 'volatile' or 'transient_local'


STATE_QOS = QosSpec()
CLOCK_QOS = QosSpec()  # reliable too, so a recorder keeps every tick (ClockQoS readers match)


@dataclass(frozen=True)
class Topic:
    """One topic of the contract."""

    name: str
    msg_type: str  # 'pkg/msg/Type'
    qos: QosSpec
    publisher: str  # the node that publishes it
    description: str


JOINT_STATES = Topic(
    "/joint_states", "sensor_msgs/msg/JointState", STATE_QOS, "sim",
    "the 10 actuated joints in MOTOR_JOINTS order: position [rad], velocity [rad/s], "
    "effort [N m]; header.stamp = sim time of the state")
IMU = Topic(
    "/imu/data", "sensor_msgs/msg/Imu", STATE_QOS, "sim",
    "orientation (x, y, z, w) of imu_link in odom, angular_velocity [rad/s] and proper "
    "linear_acceleration [m/s^2] in imu_link; covariances all zero (unknown)")
JOINT_COMMANDS = Topic(
    "/joint_commands", "sensor_msgs/msg/JointState", STATE_QOS, "policy",
    "a command: names + position targets [rad], optional velocity targets [rad/s] "
    "(empty: zero), effort unused; header.stamp = stamp of the state it answers")
ODOM = Topic(
    "/odom", "nav_msgs/msg/Odometry", STATE_QOS, "sim",
    "ground-truth odom -> base_link pose; twist in base_link (body frame)")
CLOCK = Topic("/clock", "rosgraph_msgs/msg/Clock", CLOCK_QOS, "sim",
              "sim time, one tick per control step")

TOPICS = (JOINT_STATES, IMU, JOINT_COMMANDS, ODOM, CLOCK)
TOPIC_BY_NAME = {t.name: t for t in TOPICS}
STATE_TOPICS = (IMU, JOINT_STATES, ODOM, CLOCK)  # published every control step, in this order


def state_rate_hz(config: SimConfig = SimConfig()) -> float:
    """Rate of every state topic and /clock [Hz] (one message per control step)."""
    return config.control_hz


def message_class(msg_type: str):
    """'pkg/msg/Type' -> the generated Python message class."""
    pkg, kind, name = msg_type.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


def qos_yaml(qos: QosSpec) -> str:
    """rosbag2's offered_qos_profiles string for one publisher with this profile."""
    zero = "\n    sec: 0\n    nsec: 0\n"
    return (f"- history: {qos.history}\n  depth: {qos.depth}\n"
            f"  reliability: {qos.reliability}\n  durability: {qos.durability}\n"
            f"  deadline:{zero}  lifespan:{zero}  liveliness: automatic\n"
            f"  liveliness_lease_duration:{zero}  avoid_ros_namespace_conventions: false\n")


# --- time ------------------------------------------------------------------------------
def time_to_stamp_ns(time_s: float) -> int:
    """Sim time [s] -> header stamp [ns] (rounded to the nanosecond)."""
    return int(round(time_s * 1e9))


def split_stamp(stamp_ns: int) -> tuple[int, int]:
    """Stamp [ns] -> (sec, nanosec) as builtin_interfaces/Time holds it."""
    return stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000


def join_stamp(sec: int, nanosec: int) -> int:
    """builtin_interfaces/Time (sec, nanosec) -> stamp [ns]."""
    return int(sec) * 1_000_000_000 + int(nanosec)


REJECT_REASONS = ("nan", "inf", "unknown_joint", "missing_joint", "duplicate_joint",
                  "wrong_length", "stale_stamp", "future_stamp")


@dataclass(frozen=True)
class Checked:
    """A command accepted by the checker: targets in MOTOR_JOINTS order."""

    position: np.ndarray  # [rad], clamped to the joint limits
    velocity: np.ndarray | None  # [rad/s] or None (zero velocity targets)
    clamped: int  # how many position targets were clamped


@dataclass(frozen=True)
class Rejected:
    """A command refused by the checker, with one of REJECT_REASONS and details."""

    reason: str
    detail: str


@dataclass(frozen=True)
class CheckerConfig:
    """How strict the command checker is about stamps."""

    max_age_ns: int = 0  # [ns] oldest accepted answer behind the newest state (0: exact)


class CommandChecker:
    """Validates /joint_commands: reject bad input, clamp out-of-limit targets, count both."""

    def __init__(self, config: CheckerConfig = CheckerConfig()):
        self.config = config
        self.counts: Counter = Counter()

    def check(self, names, positions, velocities, stamp_ns: int,
              state_stamp_ns: int) -> Checked | Rejected:
        """One command against the newest published state stamp."""
        result = self._check(list(names), positions, velocities, stamp_ns, state_stamp_ns)
        key = result.reason if isinstance(result, Rejected) else "accepted"
        self.counts[key] += 1
        if isinstance(result, Checked) and result.clamped:
            self.counts["clamped"] += 1
        return result

    def _check(self, names, positions, velocities, stamp_ns, state_stamp_ns):
        if stamp_ns < state_stamp_ns - self.config.max_age_ns:
            return Rejected("stale_stamp", f"stamp {stamp_ns} ns answers an old state "
                                           f"(newest {state_stamp_ns} ns)")
        if stamp_ns > state_stamp_ns:
            return Rejected("future_stamp", f"stamp {stamp_ns} ns is newer than the newest "
                                            f"state {state_stamp_ns} ns")
        in_order = names == _MOTOR_JOINT_LIST  # the usual command: no reordering needed
        bad = None if in_order else _check_names(names)
        if bad is not None:
            return bad
        pos = np.asarray(positions, dtype=float).ravel()
        vel = np.asarray(velocities, dtype=float).ravel()
        if len(pos) != len(names) or len(vel) not in (0, len(names)):
            return Rejected("wrong_length", f"{len(names)} names, {len(pos)} positions, "
                                            f"{len(vel)} velocities")
        bad = _check_finite(pos, vel)
        if bad is not None:
            return bad
        if not in_order:
            order = [names.index(n) for n in R.MOTOR_JOINTS]
            pos, vel = pos[order], vel[order] if len(vel) else vel
        clipped = np.minimum(np.maximum(pos, R.MOTOR_LOWER_RAD), R.MOTOR_UPPER_RAD)
        return Checked(clipped, vel if len(vel) else None,
                       int(np.count_nonzero(clipped != pos)))


_MOTOR_JOINT_LIST = list(R.MOTOR_JOINTS)


def _check_names(names: list[str]) -> Rejected | None:
    unknown = sorted(set(names) - set(R.MOTOR_JOINTS))
    if unknown:
        return Rejected("unknown_joint", f"unknown joints {unknown}")
    if len(set(names)) != len(names):
        return Rejected("duplicate_joint", f"joint names repeat: {names}")
    missing = [n for n in R.MOTOR_JOINTS if n not in names]
    if missing:
        return Rejected("missing_joint", f"missing joints {missing}")
    return None


def _check_finite(pos: np.ndarray, vel: np.ndarray) -> Rejected | None:
    if np.isfinite(pos).all() and np.isfinite(vel).all():  # the usual case: one test each
        return None
    values = np.concatenate([pos, vel])
    if np.any(np.isnan(values)):
        return Rejected("nan", "NaN in the targets")
    return Rejected("inf", "inf in the targets")


# --- watchdog --------------------------------------------------------------------------
WatchdogAction = Literal["hold", "damp"]


@dataclass(frozen=True)
class WatchdogConfig:
    """What the driver does when the commands stop.

    'hold': keep applying the last good targets. 'damp': position target = the measured
    position, velocity target 0, re-anchored every control step, so the stiffness acts
    only over one control period and the motors behave as dampers (a zero-stiffness
    approximation: the Simulator has fixed PD gains).
    """

    timeout_s: float = 0.5  # [s] wall time without a good command before the watchdog trips
    action: WatchdogAction = "hold"


@dataclass
class Watchdog:
    """Trips when no good command arrived within timeout_s; counts trips, reports each once."""

    config: WatchdogConfig = field(default_factory=WatchdogConfig)
    last_feed_s: float | None = None  # None: not armed yet (no command so far)
    tripped: bool = False
    trips: int = 0

    def feed(self, now_s: float) -> None:
        """A good command arrived at `now_s` (wall seconds)."""
        self.last_feed_s = now_s
        self.tripped = False

    def poll(self, now_s: float) -> bool:
        """True exactly when the watchdog trips at this call (log it then, once)."""
        if self.tripped or self.last_feed_s is None:
            return False
        if now_s - self.last_feed_s <= self.config.timeout_s:
            return False
        self.tripped = True
        self.trips += 1
        return True

    def targets(self, last_good: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """Position targets while tripped (velocity targets are zero)."""
        return np.array(last_good if self.config.action == "hold" else measured, dtype=float)


# --- node parameters -------------------------------------------------------------------
Mode = Literal["lockstep", "realtime"]


@dataclass(frozen=True)
class SimNodeSettings:
    """sim_node parameters beyond SimConfig."""

    mode: Mode = "lockstep"  # 'lockstep': step on the command answering t; 'realtime': wall grid
    duration_s: float = 0.0  # [s] sim time after which the node exits (0: run until stopped)
    watchdog_timeout_s: float = WatchdogConfig().timeout_s  # [s] wall without a good command
    watchdog_action: WatchdogAction = WatchdogConfig().action  # 'hold' or 'damp' when tripped
    max_command_age_s: float = 0.05  # [s] realtime: oldest state a command may answer
    wait_subscribers: int = 1  # lockstep: /joint_states subscriptions before the first step
    wait_all_topics: bool = False  # also wait for a reader of each state topic, and of commands
    settle_s: float = 0.3  # [s] wall pause after discovery before publishing t = 0
    log_throttle_s: float = 1.0  # [s] at most one bad-command log line per reason per period
    stats_file: str = ""  # write loop timing and counts here as JSON at exit (empty: don't)
    rt_priority: int = 0  # SCHED_FIFO priority 1-99 of the loop thread (0: normal scheduling)


@dataclass(frozen=True)
class ParamSpec:
    """A node parameter as `ros2 param describe` shows it, and the range it must lie in."""

    description: str
    low: float | None = None  # inclusive lower bound (None: none)
    high: float | None = None  # inclusive upper bound (None: none)
    dynamic: bool = False  # takes effect when set while running (else read-only)


def check_parameter(name: str, value, spec: ParamSpec) -> None:
    """Raise ValueError naming `name` when a numeric value lies outside the spec's range."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return
    if (spec.low is not None and value < spec.low) or (spec.high is not None
                                                       and value > spec.high):
        raise ValueError(f"{name} must be in [{spec.low}, {spec.high}], got {value}")


SIM_PARAMETER_RANGES = {
    "physics_dt_s": (1e-4, 0.05), "control_dt_s": (1e-3, 0.1), "solver_iterations": (1, 1000),
    "erp": (0.0, 1.0), "kp": (0.0, 1e4), "kd": (0.0, 1e3), "spine_kp": (0.0, 1e4),
    "spine_kd": (0.0, 1e3), "torque_limit_nm": (0.0, 100.0),
    "spine_torque_limit_nm": (0.0, 100.0), "friction": (0.0, 10.0),
    "plane_friction": (0.0, 10.0), "rigid_spine_hold_nm": (0.0, 1e4), "seed": (0, 2**31 - 1),
    "start_height_m": (0.05, 2.0), "start_noise_rad": (0.0, 1.0),
    "closure_max_force_n": (0.0, 1e5), "push_interval_s": (0.0, 3600.0),
    "push_speed_mps": (0.0, 10.0), "duration_s": (0.0, 1e6),
    "watchdog_timeout_s": (1e-3, 3600.0), "max_command_age_s": (0.0, 10.0),
    "wait_subscribers": (0, 100), "settle_s": (0.0, 60.0), "log_throttle_s": (0.0, 3600.0),
    "rt_priority": (0, 99),
}
"""Valid ranges of sim_node's numeric parameters (SimConfig + SimNodeSettings)."""


def sim_parameter_specs() -> dict[str, ParamSpec]:
    """Descriptors of every sim_node parameter: the field comments, ranges, all read-only
    (the node reads them at start; a change while running would be ignored)."""
    notes = {**field_comments(SimConfig), **field_comments(SimNodeSettings)}
    notes["spine_mode"] = f"one of {list(SPINE_MODES)}; {notes['spine_mode']}"
    return {name: ParamSpec(notes.get(name, ""), *SIM_PARAMETER_RANGES.get(name, (None, None)))
            for name in parameter_defaults()}


def parameter_defaults() -> dict:
    """Every sim_node parameter with its default (SimConfig fields + SimNodeSettings)."""
    out = {f.name: getattr(SimConfig(), f.name) for f in fields(SimConfig)}
    out.update({f.name: getattr(SimNodeSettings(), f.name) for f in fields(SimNodeSettings)})
    return out


def from_parameters(values: dict) -> tuple[SimConfig, SimNodeSettings]:
    """Parameter values -> (SimConfig, SimNodeSettings); unknown keys raise ValueError."""
    sim_keys = {f.name for f in fields(SimConfig)}
    node_keys = {f.name for f in fields(SimNodeSettings)}
    unknown = set(values) - sim_keys - node_keys
    if unknown:
        raise ValueError(f"unknown sim_node parameters {sorted(unknown)}")
    settings = SimNodeSettings(**{k: v for k, v in values.items() if k in node_keys})
    if settings.mode not in ("lockstep", "realtime"):
        raise ValueError(f"mode must be 'lockstep' or 'realtime', got {settings.mode!r}")
    if settings.watchdog_action not in ("hold", "damp"):
        raise ValueError(f"watchdog_action must be 'hold' or 'damp', got "
                         f"{settings.watchdog_action!r}")
    return SimConfig(**{k: v for k, v in values.items() if k in sim_keys}), settings


def to_parameters(config: SimConfig, settings: SimNodeSettings = SimNodeSettings()) -> dict:
    """The inverse of from_parameters (for writing ros__parameters files)."""
    out = {f.name: getattr(config, f.name) for f in fields(SimConfig)}
    out.update({f.name: getattr(settings, f.name) for f in fields(SimNodeSettings)})
    return {k: (float(v) if isinstance(v, float) and math.isfinite(v) else v)
            for k, v in out.items()}


@dataclass
class WallGrid:
    """The wall-time grid of a realtime driver: slot k is due at t0_s + k * period_s.

    Slot 0 is the state at t = 0. `next_slot` is the first slot not yet run; after a
    stall, the slots between it and the current one are the missed ones.
    """

    t0_s: float  # [s] wall time of slot 0
    period_s: float  # [s] control period
    next_slot: int = 1

    def slot(self, now_s: float) -> int:
        """The slot whose time has come at `now_s` (the latest one due)."""
        return math.floor((now_s - self.t0_s) / self.period_s + 1e-9)

    def time_of(self, slot: int) -> float:
        """Wall time [s] at which `slot` is due."""
        return self.t0_s + slot * self.period_s

    def take(self, now_s: float) -> tuple[int, int] | None:
        """(slot to run now, slots missed before it), or None when none is due yet."""
        slot = self.slot(now_s)
        if slot < self.next_slot:
            return None
        missed = slot - self.next_slot
        self.next_slot = slot + 1
        return slot, missed


class RecentValues:
    """The latest `size` values of a stream, in one float64 buffer (8 bytes a value, all of it
    written at the start, so a node's memory does not grow as it fills): a driver that runs
    for days keeps its percentiles' memory bounded. `count` is every value appended;
    `values()` the kept ones, in no particular order."""

    def __init__(self, size: int):
        self._buf = np.full(size, np.nan)
        self.count = 0

    def append(self, value: float) -> None:
        """Keep `value`, overwriting the oldest once the buffer is full."""
        self._buf[self.count % self._buf.shape[0]] = value
        self.count += 1

    def __len__(self) -> int:
        return min(self.count, self._buf.shape[0])

    def values(self) -> np.ndarray:
        """The kept values (a view)."""
        return self._buf[:len(self)]


KEEP_TIMINGS = 360_000
"""Timings a driver keeps for its percentiles: the latest hour at 100 Hz (2.9 MB each)."""


class LoopStats:
    """Timing of a driver loop: command latency per state, realtime punctuality on the grid.

    A realtime step is on time when it starts within half a period of its slot; a missed
    slot (stepped unpublished to catch up after a stall) counts as late; an overrun is a
    step whose work took longer than a period. Counts cover the whole run, percentiles the
    latest KEEP_TIMINGS values.
    """

    def __init__(self, period_s: float, keep: int = 1000):
        self.period_s = period_s
        self._published: dict[int, float] = {}
        self._keep = keep
        self.latencies_s = RecentValues(KEEP_TIMINGS)  # the latest commands' latencies
        self.steps = 0  # steps are counted, not kept: hours of running stay in bounds
        self._first_step_s = self._last_step_s = math.nan
        self.late_s = RecentValues(KEEP_TIMINGS)  # the latest realtime steps' lateness
        self._slots = self._on_time = self._late = 0  # realtime slots on the wall grid
        self.missed_slots = 0
        self.overruns = 0
        self.resume_slots: list[int] = []  # per watchdog release: slots to the command's use
        self.sim_s = 0.0  # [s] wall time inside the simulator's step, summed
        self.sim_steps = 0

    def published(self, stamp_ns: int, wall_s: float) -> None:
        """A state went out at wall time `wall_s`."""
        self._published[stamp_ns] = wall_s
        if len(self._published) > self._keep:
            self._published.pop(next(iter(self._published)))

    def commanded(self, stamp_ns: int, wall_s: float) -> None:
        """A good command answering `stamp_ns` arrived at `wall_s`."""
        sent = self._published.pop(stamp_ns, None)
        if sent is not None:
            self.latencies_s.append(wall_s - sent)

    def stepped(self, wall_s: float, late_s: float | None = None, missed: int = 0,
                work_s: float = 0.0) -> None:
        """A control step started at `wall_s` (realtime: `late_s` after its slot, after
        `missed` unpublished catch-up steps) and its work took `work_s`."""
        if not self.steps:
            self._first_step_s = wall_s
        self.steps += 1
        self._last_step_s = wall_s
        if late_s is not None:
            self.late_s.append(late_s)
            self._slots += 1
            self._on_time += late_s < 0.5 * self.period_s
            self._late += late_s >= 0.5 * self.period_s
        self._slots += missed
        self.missed_slots += missed
        self.overruns += int(work_s > self.period_s)

    @property
    def last_step_s(self) -> float:
        """Wall time of the latest step (nan before the first)."""
        return self._last_step_s

    def simulated(self, wall_s: float) -> None:
        """One published step's Simulator.step took `wall_s`."""
        self.sim_s += wall_s
        self.sim_steps += 1

    def resumed(self, slots: int) -> None:
        """A command that released the watchdog was applied `slots` slots after it came."""
        self.resume_slots.append(int(slots))

    def on_time_fraction(self) -> float:
        """Realtime slots run within half a period of their time, over all slots so far."""
        return self._on_time / self._slots if self._slots else math.nan

    def summary(self) -> dict:
        """Figures for the stats file."""
        lat = self.latencies_s.values() * 1e3
        late = self.late_s.values() * 1e3
        n, span = self.steps, self._last_step_s - self._first_step_s
        return {
            "steps": n,
            "steps_per_s": (n - 1) / span if n > 1 else math.nan,
            "on_time_fraction": self.on_time_fraction(),
            "missed_slots": self.missed_slots,
            "late_steps": self._late,
            "overruns": self.overruns,
            "resume_slots": list(self.resume_slots),
            "sim_step_ms_mean": 1e3 * self.sim_s / self.sim_steps if self.sim_steps else math.nan,
            "late_ms_p99": float(np.percentile(late, 99)) if len(late) else math.nan,
            "latency_ms_p50": float(np.percentile(lat, 50)) if len(lat) else math.nan,
            "latency_ms_p99": float(np.percentile(lat, 99)) if len(lat) else math.nan,
            "commands_timed": self.latencies_s.count,
        }


class StampPairer:
    """Pairs the /joint_states and /imu/data messages of one state by stamp, keeping at
    most `keep` unmatched messages per topic (a topic that stops cannot fill memory)."""

    def __init__(self, keep: int = 100):
        self.keep = keep
        self._waiting: tuple[dict, dict] = ({}, {})
        self.dropped = 0  # unmatched messages given up (evicted or older than a pair)

    def add(self, which: int, stamp_ns: int, msg) -> tuple | None:
        """Message of topic `which` (0: joints, 1: IMU); (joints, imu) once both are in."""
        mine, other = self._waiting[which], self._waiting[1 - which]
        mine[stamp_ns] = msg
        if stamp_ns not in other:
            if len(mine) > self.keep:
                mine.pop(next(iter(mine)))  # the oldest to arrive
                self.dropped += 1
            return None
        pair = (mine.pop(stamp_ns), other.pop(stamp_ns))
        for store in self._waiting:
            for old in [k for k in store if k < stamp_ns]:
                del store[old]
                self.dropped += 1
        return pair if which == 0 else pair[::-1]

    def waiting(self) -> int:
        """Unmatched messages held."""
        return sum(len(store) for store in self._waiting)
