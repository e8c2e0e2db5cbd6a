"""Five-bar leg kinematics (numpy only): polar foot targets <-> hip and knee motor angles.

All functions broadcast over any leading shape (legs, batches). Positions are in the
leg's sagittal frame at the hip motor H: x forward, y up. Polar targets are (r, alpha)
with r the distance from H and alpha measured from straight down, positive forward.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from stoch2_sim.geometry import circle_intersection, unit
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


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def _clip(x, lo: float, hi: float):
    """np.clip without its dispatch overhead (this runs every control step)."""
    return np.minimum(np.maximum(x, lo), hi)


def _inner_angle(a: float, b: np.ndarray, c: float) -> np.ndarray:
    """Angle between sides a and b of a triangle whose third side is c (law of cosines)."""
    return np.arccos(_clip((a * a + b * b - c * c) / (2.0 * a * b), -1.0, 1.0))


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


def _closure_parts(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
    """Hip chain for a foot point (x, y): upper-hip direction, lower-hip joint J and
    closure point C, component by component."""
    theta_u = np.arctan2(y, x) - _inner_angle(LEG.l1, np.hypot(x, y), LEG.l2)  # knee back
    jx, jy = LEG.l1 * np.cos(theta_u), LEG.l1 * np.sin(theta_u)
    theta_c = np.arctan2(y - jy, x - jx) - LEG.alpha1
    return theta_u, jx, jy, jx + LEG.l2a * np.cos(theta_c), jy + LEG.l2a * np.sin(theta_c)


def closure_point(foot_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hip chain for a foot point: (upper-hip direction, lower-hip joint J, closure point C)."""
    foot_xy = np.asarray(foot_xy, dtype=float)
    theta_u, jx, jy, cx, cy = _closure_parts(foot_xy[..., 0], foot_xy[..., 1])
    return theta_u, np.stack([jx, jy], axis=-1), np.stack([cx, cy], axis=-1)


def _ik_parts(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    theta_u, _, _, cx, cy = _closure_parts(x, y)
    kx, ky = cx - LEG.knee_position[0], cy - LEG.knee_position[1]
    theta_k = np.arctan2(ky, kx) + _inner_angle(LEG.l4, np.hypot(kx, ky), LEG.l3)
    return _wrap(theta_u - LEG.hip_zero), _wrap(theta_k - LEG.knee_zero)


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
    lower_hip = _wrap(links["theta_lower_hip"] - _ZERO["lower_hip"] - np.asarray(hip))
    lower_knee = _wrap(links["theta_lower_knee"] - _ZERO["lower_knee"] - np.asarray(knee))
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
