"""The 34-D observation of the study, assembled in one place for training and deployment.

Layout: 10 joint angles [rad], 10 joint velocities [rad/s] / VELOCITY_SCALE,
10 joint torques [N m] / TORQUE_SCALE (all in robot.MOTOR_JOINTS order), then the
body orientation quaternion (x, y, z, w).

A policy on the rhythm generator (env prior "rhythm") also takes the generator's phase
as (sin phi, cos phi) after the 34, and a speed-conditioned policy (one policy for every
target speed, instead of the study's one policy per speed) takes the commanded forward
speed [m/s] last: `policy_input` assembles 34 [+ 2 phase] [+ 3 rates] [+ 1 command], in
that order. The rates (a prior with `rates`, not the study's inputs) are the body's roll,
pitch and yaw rates [rad/s] / RATE_SCALE, taken by the prior from the quaternions of two
successive control steps: the study's observation has no gyro, and a policy without
memory cannot tell a body pitching over from one at the same angle coming back.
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
OBS_SCALES = tuple([1.0] * R.NUM_MOTORS + [VELOCITY_SCALE] * R.NUM_MOTORS
                   + [TORQUE_SCALE] * R.NUM_MOTORS + [1.0] * 4)
"""Physical units per observation unit, entry by entry with OBS_NAMES."""
RATE_SCALE = 10.0  # [rad/s] per unit of the body-rate inputs
RATE_NAMES = ("rate.roll", "rate.pitch", "rate.yaw")
"""Inputs a prior with `rates` adds after the phase: Euler-angle rates of the body."""
PHASE_NAMES = ("phase.sin", "phase.cos")
"""Inputs a policy on the rhythm generator takes after the 34-D observation."""
COMMAND_NAMES = ("cmd.v_des",)
"""Inputs a speed-conditioned policy takes last."""


def input_layout(phase: bool, command: bool,
                 rates: bool = False) -> tuple[tuple[str, ...], tuple[float, ...]]:
    """Names and scales of a policy's inputs: 34 [+ phase] [+ rates] [+ command]."""
    names = OBS_NAMES + (PHASE_NAMES if phase else ())
    scales = OBS_SCALES + (1.0,) * (len(PHASE_NAMES) if phase else 0)
    if rates:
        names, scales = names + RATE_NAMES, scales + (RATE_SCALE,) * len(RATE_NAMES)
    if command:
        names, scales = names + COMMAND_NAMES, scales + (1.0,)
    return names, scales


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


def policy_input(obs: np.ndarray, phase: np.ndarray, v_des: float | None) -> np.ndarray:
    """34-D observation + the prior's inputs (phase, rates; may be empty) + the command
    (None: no command)."""
    full = np.concatenate([obs, phase]).astype(np.float32)
    return full if v_des is None else with_command(full, v_des)
