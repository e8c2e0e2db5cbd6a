"""Small planar geometry helpers shared by the description and the kinematics (numpy only)."""

from __future__ import annotations

import math

import numpy as np


def wrap_angle(angle):
    """An angle [rad] (a float or a numpy array) wrapped to [-pi, pi): the step between two
    headings, one heading's offset from another, a joint angle from its zero."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def unit(angle: np.ndarray | float) -> np.ndarray:
    """Unit vector(s) at `angle` [rad], counter-clockwise from +x; shape (..., 2)."""
    angle = np.asarray(angle, dtype=float)
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def circle_intersection(c0: np.ndarray, r0: float, c1: np.ndarray, r1: float) -> np.ndarray:
    """Intersection of two circles on the clockwise side of c0 -> c1; shape (..., 2).

    Where the circles do not meet, the point closest to both is returned (the
    discriminant is clipped at zero), so callers never see NaN.
    """
    c0 = np.asarray(c0, dtype=float)
    c1 = np.asarray(c1, dtype=float)
    d_vec = c1 - c0
    d = np.maximum(np.linalg.norm(d_vec, axis=-1), 1e-12)
    along = (r0**2 - r1**2 + d**2) / (2.0 * d)
    across = np.sqrt(np.clip(r0**2 - along**2, 0.0, None))
    ex = d_vec / d[..., None]
    ey = np.stack([ex[..., 1], -ex[..., 0]], axis=-1)  # ex turned clockwise
    return c0 + along[..., None] * ex + across[..., None] * ey


def _rpy(x, y, z, w, atan2, asin, minimum, maximum) -> tuple:
    roll = atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = asin(minimum(maximum(2.0 * (w * y - z * x), -1.0), 1.0))
    yaw = atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def quat_to_rpy(quat_xyzw: np.ndarray) -> np.ndarray:
    """Quaternion(s) (x, y, z, w) -> roll, pitch, yaw [rad]; shape (..., 3)."""
    q = np.asarray(quat_xyzw, dtype=float)
    return np.stack(_rpy(q[..., 0], q[..., 1], q[..., 2], q[..., 3], np.arctan2, np.arcsin,
                         np.minimum, np.maximum), axis=-1)


def rpy_of(quat_xyzw) -> tuple[float, float, float]:
    """quat_to_rpy of one quaternion, in Python floats (the control loop's fall check)."""
    x, y, z, w = (float(v) for v in quat_xyzw)
    return _rpy(x, y, z, w, math.atan2, math.asin, min, max)


def quat_to_matrix(quat_xyzw: np.ndarray) -> np.ndarray:
    """Quaternion(s) (x, y, z, w) -> rotation matrices; shape (..., 3, 3)."""
    x, y, z, w = np.moveaxis(np.asarray(quat_xyzw, dtype=float), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)
