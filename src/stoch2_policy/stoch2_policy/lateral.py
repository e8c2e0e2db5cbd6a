"""Lateral stabiliser: roll and heading, which the study's sagittal 5-D action cannot reach.

The bound's action gives both legs of a pair the same foot target, so nothing the policy
outputs makes a left-right difference: roll and yaw are driven only by disturbances, and a
long run tips over sideways or turns off its heading (docs/study/claims.md, endurance).
This layer splits the sagittal decomposition of Raibert's hoppers the other way round: the
policy keeps the bound (pitch, height, speed, rhythm) and a fixed PD law adds two
left-right differentials from the IMU orientation alone:

- roll: dr = clip(-(kp_roll * roll + kd_roll * roll_rate), +-max_dr_m), added to the leg
  length r of the left legs and taken from the right ones (the low side pushes up);
- heading: s = clip(kp_yaw * e + ki_yaw * integral(e dt) + kd_yaw * yaw_rate, +-max_steer),
  e = yaw - yaw at the first step, scales the left pairs' alpha swing about the gait's
  centre by (1 + s) and the right pairs' by (1 - s) (the outer side's longer stride turns
  the body back). The integral term (0 unless set) removes the steady heading error that
  a proportional law leaves against a steady turning moment; it integrates only while
  the output is not saturated in the direction the error pushes (no wind-up).
- steering output (`steer_residual` > 0; 0 unless set): the policy gets one more output
  u in [-1, 1], and the heading's s becomes clip(s_law + steer_residual * u,
  +-(max_steer + steer_residual)), s_law the law's own clipped output above. The law
  still turns the body back; the policy can add to it or hold it back, and is trained with
  a heading term in the reward (EnvConfig.w_heading). With u = 0 it is the law to the bit.

Rates are differences of the IMU angles over one control period (the layer is controller
state like the rhythm's phase; `reset` restarts it). Its inputs are the observation's
quaternion, so training, in-process evaluation and policy_node compute the same offsets
bit for bit. Zero gains (the default, and every policy file without a `lateral` entry)
leave the action exactly as it was.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stoch2_sim.config import is_real
from stoch2_sim.geometry import rpy_of, wrap_angle

LATERAL_NAMES = ("lateral.dr_m", "lateral.steer")
"""The two differentials the layer appends to the physical 5-D action."""
QUAT = slice(30, 34)  # the quaternion (x, y, z, w) in the 34-D observation
STEER_NAMES = ("lateral.steer_residual",)
"""The policy output a prior with a steering output adds after its others."""
LATERAL_ADDED = {"ki_yaw_per_s": 0.0, "steer_residual": 0.0}
"""LateralConfig fields added after policy files were released, at the value that leaves
those files' behaviour as it was (a file's lateral entry may lack them)."""


@dataclass(frozen=True)
class LateralConfig:
    """Gains and limits of the lateral stabiliser (all zero gains: off)."""

    kp_roll_m_per_rad: float = 0.0  # [m/rad] leg-length difference per rad of roll
    kd_roll_m_s_per_rad: float = 0.0  # [m s/rad] per rad/s of roll rate
    kp_yaw: float = 0.0  # [1/rad] swing scale difference per rad of heading error
    kd_yaw_s: float = 0.0  # [s/rad] per rad/s of yaw rate
    ki_yaw_per_s: float = 0.0  # [1/(rad s)] per rad s of integrated heading error
    max_dr_m: float = 0.02  # [m] largest leg-length difference (each side)
    max_steer: float = 0.3  # largest swing scale difference (each side)
    control_dt_s: float = 0.01  # [s] control period the rates are taken over
    steer_residual: float = 0.0  # largest steering the policy's own output adds (0: none)

    def __post_init__(self):
        for name in ("kp_roll_m_per_rad", "kd_roll_m_s_per_rad", "kp_yaw", "kd_yaw_s",
                     "ki_yaw_per_s", "max_dr_m", "max_steer", "control_dt_s", "steer_residual"):
            value = getattr(self, name)
            if not is_real(value):
                raise ValueError(f"lateral {name} must be a finite number, got {value!r}")
        for name in ("max_dr_m", "max_steer", "control_dt_s", "steer_residual"):
            if getattr(self, name) < 0 or (name == "control_dt_s" and self.control_dt_s == 0):
                raise ValueError(f"lateral {name} must be > 0, got {getattr(self, name)!r}")
        if self.steer_residual and not (self.kp_yaw or self.kd_yaw_s or self.ki_yaw_per_s):
            raise ValueError(f"lateral steer_residual is {self.steer_residual!r} without a "
                             "heading law (kp_yaw, kd_yaw_s and ki_yaw_per_s all 0): the "
                             "policy's steering adds to the law's")

    @property
    def steers(self) -> bool:
        """Whether the policy has a steering output (steer_residual > 0)."""
        return self.steer_residual > 0.0

    @property
    def active(self) -> bool:
        """Whether any gain is non-zero."""
        return any((self.kp_roll_m_per_rad, self.kd_roll_m_s_per_rad, self.kp_yaw,
                    self.kd_yaw_s, self.ki_yaw_per_s))


class LateralStabilizer:
    """The law of `LateralConfig` with its state (last roll and yaw, heading reference and
    the heading error's integral)."""

    def __init__(self, config: LateralConfig):
        self.config = config
        self.reset()

    def reset(self) -> None:
        """Forget the last angles; the next step's heading becomes the reference."""
        self._last: tuple[float, float] | None = None
        self.heading_ref = 0.0
        self.heading_integral = 0.0  # [rad s]

    def offsets(self, quat_xyzw, steer_output: float = 0.0) -> tuple[float, float]:
        """(dr_m, steer) for this control step from the IMU quaternion (x, y, z, w) and, for
        a config with steer_residual, the policy's steering output in [-1, 1] (clipped)."""
        c = self.config
        roll, _, yaw = rpy_of(quat_xyzw)
        if self._last is None:
            self._last, self.heading_ref = (roll, yaw), yaw
        roll_rate = (roll - self._last[0]) / c.control_dt_s
        yaw_rate = wrap_angle(yaw - self._last[1]) / c.control_dt_s
        self._last = (roll, yaw)
        dr = -(c.kp_roll_m_per_rad * roll + c.kd_roll_m_s_per_rad * roll_rate)
        error = wrap_angle(yaw - self.heading_ref)
        steer = c.kp_yaw * error + c.kd_yaw_s * yaw_rate
        if c.ki_yaw_per_s:  # (a PD law's output stays bit for bit what it was)
            steer += c.ki_yaw_per_s * self.heading_integral
            if abs(steer) < c.max_steer or (steer > 0) != (error > 0):
                self.heading_integral += error * c.control_dt_s
        steer = min(max(steer, -c.max_steer), c.max_steer)
        if c.steer_residual:
            u = float(steer_output)
            if not math.isfinite(u):
                raise ValueError(f"steering output must be finite, got {steer_output!r}")
            u = min(max(u, -1.0), 1.0)
            wide = c.max_steer + c.steer_residual
            steer = min(max(steer + c.steer_residual * u, -wide), wide)
        return min(max(dr, -c.max_dr_m), c.max_dr_m), steer

    def extend(self, physical: np.ndarray, observation: np.ndarray,
               steer_output: float = 0.0) -> np.ndarray:
        """The physical 5-D action with (dr_m, steer) appended (7-D), from the observation's
        quaternion and the policy's steering output (Prior holds a stabiliser only when its
        gains are non-zero)."""
        return np.append(physical, self.offsets(observation[QUAT], steer_output))
