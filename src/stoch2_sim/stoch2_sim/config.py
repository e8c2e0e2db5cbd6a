"""Simulator settings and state: plain data (no PyBullet), shared with nodes and tools."""

from __future__ import annotations

import inspect
import math
import re
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from stoch2_sim import robot as R

SpineMode = Literal["active", "rigid"]
SPINE_MODES = ("active", "rigid")


def is_real(value) -> bool:
    """Whether `value` is a finite int or float (a bool, which Python counts as an int, is
    not): the check every numeric setting read from a file or a parameter starts with."""
    if isinstance(value, bool):
        return False
    return isinstance(value, int) or (isinstance(value, float) and math.isfinite(value))


def check_spine_mode(value: str, name: str = "spine_mode") -> str:
    """Return `value` if it is a known spine mode, else raise ValueError naming `name`."""
    if value not in SPINE_MODES:
        raise ValueError(f"{name} must be one of {list(SPINE_MODES)}, got {value!r}")
    return value


def check_pushes(interval_s: float, speed_mps: float) -> None:
    """Raise ValueError naming the setting unless both push settings are finite and >= 0
    (SimConfig's check, for tools that take them before they build one)."""
    for name, value in (("push_interval_s", interval_s), ("push_speed_mps", speed_mps)):
        if not (is_real(value) and value >= 0):
            raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")


@dataclass(frozen=True)
class SimConfig:
    """Settings of the simulator; the defaults are the measured choice (docs/robot.md)."""

    physics_dt_s: float = 0.002  # [s] physics step
    control_dt_s: float = 0.01  # [s] control period (100 Hz)
    solver_iterations: int = 40  # constraint solver iterations per physics step
    erp: float = 0.8  # global error reduction parameter (tightens the loop closures)
    kp: float = 40.0  # [N m/rad] leg motor PD stiffness
    kd: float = 0.3  # [N m s/rad] leg motor PD damping
    spine_kp: float = 100.0  # [N m/rad] spine motor PD stiffness
    spine_kd: float = 0.3  # [N m s/rad] spine motor PD damping
    torque_limit_nm: float = R.TORQUE_LIMIT_NM  # [N m] per leg motor
    spine_torque_limit_nm: float = R.TORQUE_LIMIT_NM  # [N m] per spine motor (active spine)
    friction: float = 0.6  # foot-ground friction coefficient
    plane_friction: float = 1.0  # ground-plane friction coefficient (PyBullet combines both)
    spine_mode: SpineMode = "active"  # "rigid" locks both spine joints at 0
    rigid_spine_hold_nm: float = 200.0  # [N m] strength of the rigid spine's lock
    seed: int = 0  # seeds the start-pose noise and any randomisation
    start_height_m: float = 0.27  # [m] spine-link height at reset
    start_noise_rad: float = 0.0  # [rad] uniform noise on the start pitch (0: exact)
    closure_max_force_n: float = 200.0  # [N] loop-closure constraint strength
    push_interval_s: float = 0.0  # [s] mean time between pushes on the body (0: none)
    push_speed_mps: float = 0.0  # [m/s] horizontal velocity change of a push (random heading)
    gui: bool = False  # open PyBullet's window (only when no client is injected)
    urdf: str = ""  # URDF path; empty: the installed / source-tree urdf/stoch2.urdf

    def __post_init__(self):
        check_spine_mode(self.spine_mode)
        if self.physics_dt_s <= 0 or self.control_dt_s <= 0:
            raise ValueError(f"physics_dt_s and control_dt_s must be > 0, got "
                             f"{self.physics_dt_s} and {self.control_dt_s}")
        check_pushes(self.push_interval_s, self.push_speed_mps)
        if abs(self.substeps * self.physics_dt_s - self.control_dt_s) > 1e-9:
            raise ValueError(f"control_dt_s {self.control_dt_s} must be a whole multiple of "
                             f"physics_dt_s {self.physics_dt_s}")

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return max(1, round(self.control_dt_s / self.physics_dt_s))

    @property
    def pushes(self) -> bool:
        """Whether the simulator pushes the body (both push settings > 0)."""
        return self.push_interval_s > 0 and self.push_speed_mps > 0

    @property
    def control_dt_ns(self) -> int:
        """Control period in integer nanoseconds (the clock of every stamp)."""
        return round(self.control_dt_s * 1e9)

    @property
    def control_hz(self) -> float:
        """Control rate [Hz]."""
        return 1.0 / self.control_dt_s


@dataclass(frozen=True)
class SimState:
    """One control step's measurements; joint arrays follow robot.MOTOR_JOINTS."""

    time_s: float
    position: np.ndarray  # [rad]
    velocity: np.ndarray  # [rad/s]
    effort: np.ndarray  # [N m] applied in the last physics substep
    imu_orientation: np.ndarray  # (x, y, z, w), spine link in the world
    imu_angular_velocity: np.ndarray  # [rad/s] body frame
    imu_linear_acceleration: np.ndarray  # [m/s^2] body frame, proper (reads +g up at rest)
    base_position: np.ndarray  # [m] world
    base_linear_velocity: np.ndarray  # [m/s] body frame
    base_angular_velocity: np.ndarray  # [rad/s] body frame
    foot_contacts: np.ndarray  # bool per leg in robot.LEGS
    energy_j: float  # sum |tau * omega| dt over the last control period, all motors
    positive_work_j: float  # sum max(tau * omega, 0) dt over the last control period
    clamped: int = 0  # targets clamped to the joint limits in this step
    extra: dict = field(default_factory=dict)


def stamp_seconds(stamp_ns: int) -> float:
    """Nanosecond stamp -> seconds; the simulator's time_s is this of its step stamp,
    so a controller fed message stamps sees bit-identical times to one run in-process."""
    return int(stamp_ns) * 1e-9


def validate_targets(name: str, values, length: int = R.NUM_MOTORS) -> np.ndarray:
    """Return `values` as a float array or raise ValueError naming the field."""
    arr = np.asarray(values, dtype=float)
    if arr.shape != (length,):
        raise ValueError(f"{name}: expected {length} values, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: values must be finite, got {arr.tolist()}")
    return arr


def field_comments(cls) -> dict[str, str]:
    """Each field's trailing comment in the source of dataclass `cls` (its description)."""
    pattern = re.compile(r"^\s+(\w+): [^#]*#\s*(.+)$")
    return {m.group(1): m.group(2).strip() for m in map(pattern.match,
                                                         inspect.getsource(cls).splitlines())
            if m}
