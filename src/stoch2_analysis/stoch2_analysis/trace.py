"""A run's time series, the common input of every metric: from the simulator or a bag."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Trace:
    """Control-rate samples of one run; joint arrays follow robot.MOTOR_JOINTS.

    Any field can be None when its source (a topic) is missing.
    """

    time_s: np.ndarray  # (T,)
    position: np.ndarray | None = None  # (T, 10) [rad]
    velocity: np.ndarray | None = None  # (T, 10) [rad/s]
    effort: np.ndarray | None = None  # (T, 10) [N m]
    orientation: np.ndarray | None = None  # (T, 4) (x, y, z, w)
    base_position: np.ndarray | None = None  # (T, 3) [m] world (odom)
    base_velocity: np.ndarray | None = None  # (T, 3) [m/s] body frame
    foot_contacts: np.ndarray | None = None  # (T, 4) bool, robot.LEGS order
    settings: dict = field(default_factory=dict)
    fell: bool = False


class TraceRecorder:
    """Collects simulator states into a Trace."""

    def __init__(self):
        self._rows: dict[str, list] = {k: [] for k in (
            "time_s", "position", "velocity", "effort", "orientation", "base_position",
            "base_velocity", "foot_contacts")}

    def add(self, state) -> None:
        """Append one SimState."""
        r = self._rows
        r["time_s"].append(state.time_s)
        r["position"].append(state.position)
        r["velocity"].append(state.velocity)
        r["effort"].append(state.effort)
        r["orientation"].append(state.imu_orientation)
        r["base_position"].append(state.base_position)
        r["base_velocity"].append(state.base_linear_velocity)
        r["foot_contacts"].append(state.foot_contacts)

    def trace(self, settings: dict | None = None, fell: bool = False) -> Trace:
        """The samples so far as arrays."""
        arrays = {k: np.asarray(v) for k, v in self._rows.items()}
        return Trace(**arrays, settings=dict(settings or {}), fell=fell)
