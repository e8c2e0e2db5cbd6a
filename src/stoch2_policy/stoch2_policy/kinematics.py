"""Five-bar leg kinematics (numpy and math only): polar foot targets <-> hip and knee motor angles.

All functions broadcast over any leading shape (legs, batches). Positions are in the
leg's sagittal frame at the hip motor H: x forward, y up. Polar targets are (r, alpha)
with r the distance from H and alpha measured from straight down, positive forward.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from stoch2_sim.geometry import circle_intersection, unit, wrap_angle
from stoch2_sim.robot import (
    FOOT_ALPHA_RANGE_RAD,
    FOOT_R_RANGE_M,
    HIP_LIMIT_RAD,
    KNEE_LIMIT_RAD,
    LEG,
    zero_pose,
)

_ZERO = zero_pose()


class LegAngles(NamedTuple):
    """Motor angles [rad] and whether the target had to be clamped to the workspace."""

    hip: np.ndarray
    knee: np.ndarray
    clamped: np.ndarray


def _angle(v: np.ndarray) -> np.ndarray:
    return np.arctan2(v[..., 1], v[..., 0])


class _Ops(NamedTuple):
    """The maths the IK needs, for arrays (numpy) or for one target (math)."""

    atan2: object
    acos: object
    hypot: object
    cos: object
    sin: object
    minimum: object
    maximum: object


_NP = _Ops(np.arctan2, np.arccos, np.hypot, np.cos, np.sin, np.minimum, np.maximum)
_MATH = _Ops(math.atan2, math.acos, math.hypot, math.cos, math.sin, min, max)
"""One set of IK equations serves both: numpy for batches, math for the control loop's two
pair targets a step (numpy's per-call overhead on 1-element arrays is ~20x the maths)."""


def _clip(x, lo: float, hi: float, ops: _Ops = _NP):
    return ops.minimum(ops.maximum(x, lo), hi)


def _inner_angle(a: float, b, c: float, ops: _Ops = _NP):
    """Angle between sides a and b of a triangle whose third side is c (law of cosines)."""
    return ops.acos(_clip((a * a + b * b - c * c) / (2.0 * a * b), -1.0, 1.0, ops))


def polar_to_xy(r: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Polar foot target -> sagittal (x, y); shape (..., 2)."""
    r = np.asarray(r, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    return np.stack([r * np.sin(alpha), -r * np.cos(alpha)], axis=-1)


def clamp_polar(r: np.ndarray, alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clamp polar targets into the workspace box; returns (r, alpha, clamped)."""
    r = np.asarray(r, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    if not np.isfinite(r.sum() + alpha.sum()):
        raise ValueError("foot target (r, alpha) must be finite")
    r_c = _clip(r, *FOOT_R_RANGE_M)
    a_c = _clip(alpha, *FOOT_ALPHA_RANGE_RAD)
    return r_c, a_c, (r_c != r) | (a_c != alpha)


def _closure_parts(x, y, ops: _Ops = _NP) -> tuple:
    """Hip chain for a foot point (x, y): upper-hip direction, lower-hip joint J and
    closure point C, component by component."""
    theta_u = ops.atan2(y, x) - _inner_angle(LEG.l1, ops.hypot(x, y), LEG.l2, ops)  # knee back
    jx, jy = LEG.l1 * ops.cos(theta_u), LEG.l1 * ops.sin(theta_u)
    theta_c = ops.atan2(y - jy, x - jx) - LEG.alpha1
    return theta_u, jx, jy, jx + LEG.l2a * ops.cos(theta_c), jy + LEG.l2a * ops.sin(theta_c)


def closure_point(foot_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hip chain for a foot point: (upper-hip direction, lower-hip joint J, closure point C)."""
    foot_xy = np.asarray(foot_xy, dtype=float)
    theta_u, jx, jy, cx, cy = _closure_parts(foot_xy[..., 0], foot_xy[..., 1])
    return theta_u, np.stack([jx, jy], axis=-1), np.stack([cx, cy], axis=-1)


_KNEE_X, _KNEE_Y = (float(v) for v in LEG.knee_position)


def _ik_parts(x, y, ops: _Ops = _NP) -> tuple:
    theta_u, _, _, cx, cy = _closure_parts(x, y, ops)
    kx, ky = cx - _KNEE_X, cy - _KNEE_Y
    theta_k = ops.atan2(ky, kx) + _inner_angle(LEG.l4, ops.hypot(kx, ky), LEG.l3, ops)
    return wrap_angle(theta_u - LEG.hip_zero), wrap_angle(theta_k - LEG.knee_zero)


def ik_xy(foot_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sagittal foot point -> (hip, knee) motor angles, unclamped."""
    foot_xy = np.asarray(foot_xy, dtype=float)
    return _ik_parts(foot_xy[..., 0], foot_xy[..., 1])


def ik_polar(r: np.ndarray, alpha: np.ndarray) -> LegAngles:
    """Polar foot target -> motor angles, clamped to the workspace and motor limits."""
    r_c, a_c, clamped = clamp_polar(r, alpha)
    hip, knee = _ik_parts(r_c * np.sin(a_c), -r_c * np.cos(a_c))
    hip_c = _clip(hip, -HIP_LIMIT_RAD, HIP_LIMIT_RAD)
    knee_c = _clip(knee, -KNEE_LIMIT_RAD, KNEE_LIMIT_RAD)
    return LegAngles(hip_c, knee_c, clamped | (hip_c != hip) | (knee_c != knee))


def ik_polar_one(r: float, alpha: float) -> tuple[float, float, bool]:
    """ik_polar for one foot target, in Python floats: (hip, knee, clamped)."""
    r, alpha = float(r), float(alpha)
    if not (math.isfinite(r) and math.isfinite(alpha)):
        raise ValueError("foot target (r, alpha) must be finite")
    r_c = min(max(r, FOOT_R_RANGE_M[0]), FOOT_R_RANGE_M[1])
    a_c = min(max(alpha, FOOT_ALPHA_RANGE_RAD[0]), FOOT_ALPHA_RANGE_RAD[1])
    hip, knee = _ik_parts(r_c * math.sin(a_c), -r_c * math.cos(a_c), _MATH)
    hip_c = min(max(hip, -HIP_LIMIT_RAD), HIP_LIMIT_RAD)
    knee_c = min(max(knee, -KNEE_LIMIT_RAD), KNEE_LIMIT_RAD)
    return hip_c, knee_c, r_c != r or a_c != alpha or hip_c != hip or knee_c != knee


def fk_links(hip: np.ndarray, knee: np.ndarray) -> dict[str, np.ndarray]:
    """Motor angles -> every joint point of the leg (J, Kj, C, foot) and link directions."""
    hip = np.asarray(hip, dtype=float)
    knee = np.asarray(knee, dtype=float)
    theta_u = hip + LEG.hip_zero
    theta_k = knee + LEG.knee_zero
    joint = LEG.l1 * unit(theta_u)
    knee_joint = LEG.knee_position + LEG.l4 * unit(theta_k)
    c = circle_intersection(joint, LEG.l2a, knee_joint, LEG.l3)
    theta_2 = _angle(c - joint) + LEG.alpha1
    return {
        "J": joint, "Kj": knee_joint, "C": c, "foot": joint + LEG.l2 * unit(theta_2),
        "theta_upper_hip": theta_u, "theta_upper_knee": theta_k,
        "theta_lower_hip": theta_2, "theta_lower_knee": _angle(c - knee_joint),
    }


def fk_xy(hip: np.ndarray, knee: np.ndarray) -> np.ndarray:
    """Motor angles -> sagittal foot point."""
    return fk_links(hip, knee)["foot"]


def passive_angles(hip: np.ndarray, knee: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """URDF angles of the passive lower-hip and lower-knee joints that close the loop."""
    links = fk_links(hip, knee)
    lower_hip = wrap_angle(links["theta_lower_hip"] - _ZERO["lower_hip"] - np.asarray(hip))
    lower_knee = wrap_angle(links["theta_lower_knee"] - _ZERO["lower_knee"] - np.asarray(knee))
    return lower_hip, lower_knee


def feet_in_base_frame(position: np.ndarray) -> np.ndarray:
    """Foot centres in the spine-link (base) frame from the 10 joint angles; (..., 4, 3).

    Needs only joint states, so it works on hardware logs as well as in simulation.
    """
    from stoch2_sim import robot as R

    q = np.asarray(position, dtype=float)
    out = np.zeros((*q.shape[:-1], len(R.LEGS), 3))
    for k, leg in enumerate(R.LEGS):
        foot = fk_xy(q[..., R.HIP_INDEX[leg]], q[..., R.KNEE_INDEX[leg]])
        front = leg[0] == "f"
        joint_x = R.FRONT_SPINE_X_M if front else R.BACK_SPINE_X_M
        spine = q[..., R.SPINE_INDEX[0] if front else R.SPINE_INDEX[1]]
        local = R.hip_mount(leg) - np.array([joint_x, 0.0, 0.0])
        x = local[0] + foot[..., 0]
        z = local[2] + foot[..., 1]
        c, s = np.cos(spine), np.sin(spine)  # rotation about +y by the spine angle
        out[..., k, 0] = joint_x + c * x + s * z
        out[..., k, 1] = local[1]
        out[..., k, 2] = -s * x + c * z
    return out
