"""The 5-D bound action and its mapping to the 10 joint targets: the one implementation.

Physical action: (r_front, alpha_front, r_back, alpha_back, beta) -- a polar foot
target [m, rad] shared by the two legs of each pair, and the spine angle beta [rad]
with beta_back = -beta_front. Policies work in the normalised box [-1, 1]^5.

A 7-D physical action carries the lateral stabiliser's two differentials after the five
(lateral.py): dr [m] lengthens the left legs and shortens the right ones, and steer
scales the left legs' alpha swing about SWING_CENTRE_RAD by (1 + steer), the right
legs' by (1 - steer).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from stoch2_policy.gait import BoundGait
from stoch2_policy.kinematics import ik_polar_one
from stoch2_sim import robot as R
from stoch2_sim.config import check_spine_mode

ACTION_DIM = 5
LATERAL_DIM = 2  # (dr_m, steer) of a 7-D physical action
SWING_CENTRE_RAD = BoundGait.alpha_offset_rad  # [rad] the centre steer scales about
ACTION_NAMES = ("r_front_m", "alpha_front_rad", "r_back_m", "alpha_back_rad", "beta_rad")

_LOW = np.array([R.FOOT_R_RANGE_M[0], R.FOOT_ALPHA_RANGE_RAD[0]] * 2 + [-R.SPINE_LIMIT_RAD])
_HIGH = np.array([R.FOOT_R_RANGE_M[1], R.FOOT_ALPHA_RANGE_RAD[1]] * 2 + [R.SPINE_LIMIT_RAD])
ACTION_LOW, ACTION_HIGH = _LOW, _HIGH


class JointTargets(NamedTuple):
    """Joint position targets in robot.MOTOR_JOINTS order and the legs whose IK clamped."""

    position: np.ndarray
    clamped: np.ndarray  # bool per leg in robot.LEGS


def to_physical(normalised: np.ndarray) -> np.ndarray:
    """[-1, 1]^5 -> physical action (values outside the box are clipped first)."""
    a = np.clip(np.asarray(normalised, dtype=float), -1.0, 1.0)
    return _LOW + 0.5 * (a + 1.0) * (_HIGH - _LOW)


def to_normalised(physical: np.ndarray) -> np.ndarray:
    """Physical action -> [-1, 1]^5 (the inverse of to_physical inside the box)."""
    return 2.0 * (np.asarray(physical, dtype=float) - _LOW) / (_HIGH - _LOW) - 1.0


def joint_targets(physical: np.ndarray, spine_mode: str = "active") -> JointTargets:
    """Physical 5-D (or 7-D, with the lateral differentials) action -> 10 joint position
    targets through the five-bar IK."""
    check_spine_mode(spine_mode)
    action = np.asarray(physical, dtype=float)
    if action.shape not in ((ACTION_DIM,), (ACTION_DIM + LATERAL_DIM,)):
        raise ValueError(f"action: expected {ACTION_DIM} (or {ACTION_DIM + LATERAL_DIM} with "
                         f"the lateral differentials) values, got shape {action.shape}")
    a = action.tolist()  # Python floats: the control loop's one action a step (no tiny arrays)
    if not all(map(math.isfinite, a)):
        raise ValueError(f"action: values must be finite, got {a}")
    q = [0.0] * R.NUM_MOTORS
    clamped = [False] * len(R.LEGS)
    if len(a) == ACTION_DIM:  # the two legs of a pair share the pair's target
        pairs = {"f": ik_polar_one(a[0], a[1]), "b": ik_polar_one(a[2], a[3])}
        for k, (leg, hip, knee) in enumerate(_LEG_SLOTS):
            q[hip], q[knee], clamped[k] = pairs[leg[0]]
    else:
        dr, steer = a[5], a[6]
        for k, (leg, hip, knee) in enumerate(_LEG_SLOTS):
            side = 1.0 if leg[1] == "l" else -1.0
            r, alpha = (a[0], a[1]) if leg[0] == "f" else (a[2], a[3])
            alpha = SWING_CENTRE_RAD + (alpha - SWING_CENTRE_RAD) * (1.0 + side * steer)
            q[hip], q[knee], clamped[k] = ik_polar_one(r + side * dr, alpha)
    beta = min(max(a[4], -R.SPINE_LIMIT_RAD), R.SPINE_LIMIT_RAD)
    if spine_mode == "rigid":
        beta = 0.0
    q[R.SPINE_INDEX[0]], q[R.SPINE_INDEX[1]] = beta, -beta
    return JointTargets(np.array(q), np.array(clamped))


_LEG_SLOTS = tuple((leg, R.HIP_INDEX[leg], R.KNEE_INDEX[leg]) for leg in R.LEGS)
"""Each leg of robot.LEGS with its hip and knee slots in MOTOR_JOINTS order."""


def compose(policy_output: np.ndarray, prior_physical: np.ndarray | None,
            residual_scale: float) -> np.ndarray:
    """Policy output in [-1, 1]^5 (+ an optional prior action) -> physical action.

    Without a prior the output is the normalised action itself (the study's setting);
    with one, the output is a residual of at most `residual_scale` on the prior's
    normalised action (a trajectory-generator prior, as in PMTG).
    """
    out = np.asarray(policy_output, dtype=float)
    if prior_physical is None:
        return to_physical(out)
    return to_physical(to_normalised(prior_physical) + residual_scale * out)
