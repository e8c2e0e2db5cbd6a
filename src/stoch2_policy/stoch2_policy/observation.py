"""The 34-D observation of the study, assembled in one place for training and deployment.

Layout: 10 joint angles [rad], 10 joint velocities [rad/s] / VELOCITY_SCALE,
10 joint torques [N m] / TORQUE_SCALE (all in robot.MOTOR_JOINTS order), then the
body orientation quaternion (x, y, z, w).

A speed-conditioned policy (one policy for every target speed, instead of the study's
one policy per speed) takes the commanded forward speed [m/s] as a 35th input,
appended by `with_command`.
"""

from __future__ import annotations

import numpy as np

from stoch2_sim import robot as R

OBS_DIM = 3 * R.NUM_MOTORS + 4
VELOCITY_SCALE = 10.0  # [rad/s] per unit
TORQUE_SCALE = R.TORQUE_LIMIT_NM  # [N m] per unit
OBS_NAMES = tuple(
    [f"q.{n}" for n in R.MOTOR_JOINTS] + [f"dq.{n}" for n in R.MOTOR_JOINTS]
    + [f"tau.{n}" for n in R.MOTOR_JOINTS] + ["quat.x", "quat.y", "quat.z", "quat.w"]
)
COMMAND_NAMES = ("cmd.v_des",)
"""Inputs a speed-conditioned policy takes after the 34-D observation."""


def assemble(position, velocity, effort, orientation_xyzw) -> np.ndarray:
    """Joint states and the IMU quaternion -> the 34-D observation (float32)."""
    parts = []
    for name, values, n in (("position", position, R.NUM_MOTORS),
                            ("velocity", velocity, R.NUM_MOTORS),
                            ("effort", effort, R.NUM_MOTORS),
                            ("orientation", orientation_xyzw, 4)):
        arr = np.asarray(values, dtype=float)
        if arr.shape != (n,):
            raise ValueError(f"observation {name}: expected {n} values, got shape {arr.shape}")
        parts.append(arr)
    obs = np.concatenate([parts[0], parts[1] / VELOCITY_SCALE, parts[2] / TORQUE_SCALE,
                          parts[3]])
    if not np.all(np.isfinite(obs)):
        raise ValueError("observation contains NaN or inf")
    return obs.astype(np.float32)


def from_state(state) -> np.ndarray:
    """Observation from a simulator state (or anything with the same fields)."""
    return assemble(state.position, state.velocity, state.effort, state.imu_orientation)


def with_command(obs: np.ndarray, v_des: float) -> np.ndarray:
    """The observation with the commanded forward speed [m/s] appended."""
    if not np.isfinite(v_des):
        raise ValueError(f"commanded speed v_des must be finite, got {v_des!r}")
    return np.append(obs, np.float32(v_des)).astype(np.float32)
