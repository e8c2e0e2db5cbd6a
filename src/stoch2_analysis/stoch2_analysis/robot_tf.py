"""Link poses from joint states: the URDF tree with the five-bar loops closed (numpy only).

What robot_state_publisher does for a tree, plus the passive lower-hip and lower-knee
joints that joint states do not carry: stoch2_policy.kinematics.passive_angles closes each
leg from its hip and knee motor angles. Every function works on T samples at once.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from stoch2_policy.kinematics import passive_angles
from stoch2_sim import robot as R

MOVABLE = ("revolute", "continuous")
KINDS = (*MOVABLE, "fixed")


@dataclass(frozen=True)
class UrdfJoint:
    """One joint of a URDF: the child link's frame in the parent's, and its axis."""

    name: str
    kind: str  # 'revolute', 'continuous' or 'fixed'
    parent: str
    child: str
    xyz: tuple[float, float, float]  # [m] origin of the child frame in the parent frame
    rpy: tuple[float, float, float]  # [rad] fixed rotation of the child frame
    axis: tuple[float, float, float]  # unit axis in the child frame


@dataclass(frozen=True)
class Transforms:
    """parent -> child transforms of T samples: translation (T, 3) [m], rotation (T, 4) xyzw."""

    parent: str
    child: str
    translation: np.ndarray
    rotation: np.ndarray


def _floats(element, attr: str, default: str, joint: str) -> tuple[float, ...]:
    text = element.get(attr, default) if element is not None else default
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError as exc:
        raise ValueError(f"URDF joint {joint}: {attr}={text!r} is not 3 numbers") from exc
    if len(values) != 3:
        raise ValueError(f"URDF joint {joint}: {attr}={text!r} is not 3 numbers")
    return values


def parse_urdf(text: str) -> tuple[str, list[UrdfJoint]]:
    """URDF text -> (root link, joints with every parent before its children)."""
    robot = ET.fromstring(text)
    joints = []
    for j in robot.iter("joint"):
        name, kind = j.get("name", "?"), j.get("type", "")
        if kind not in KINDS:
            raise ValueError(f"URDF joint {name}: type {kind!r} is not one of {KINDS}")
        origin, axis = j.find("origin"), j.find("axis")
        joints.append(UrdfJoint(name, kind, j.find("parent").get("link"),
                                j.find("child").get("link"),
                                _floats(origin, "xyz", "0 0 0", name),
                                _floats(origin, "rpy", "0 0 0", name),
                                _floats(axis, "xyz", "1 0 0", name)))
    children = {j.child for j in joints}
    roots = [link.get("name") for link in robot.iter("link") if link.get("name") not in children]
    if len(roots) != 1:
        raise ValueError(f"URDF has {len(roots)} root links {roots}, expected one")
    return roots[0], _tree_order(roots[0], joints)


def _tree_order(root: str, joints: list[UrdfJoint]) -> list[UrdfJoint]:
    ordered, frontier = [], [root]
    while frontier:
        link = frontier.pop(0)
        for j in joints:
            if j.parent == link:
                ordered.append(j)
                frontier.append(j.child)
    return ordered


def joint_angles(position: np.ndarray) -> dict[str, np.ndarray]:
    """Motor angles (T, 10) in robot.MOTOR_JOINTS order -> every joint's angle (T,) [rad].

    The passive joints come from the five-bar forward kinematics of each leg.
    """
    q = np.asarray(position, dtype=float)
    if q.ndim != 2 or q.shape[1] != R.NUM_MOTORS:
        raise ValueError(f"joint positions must have shape (T, {R.NUM_MOTORS}), got {q.shape}")
    out = {name: q[:, i] for i, name in enumerate(R.MOTOR_JOINTS)}
    for leg in R.LEGS:
        lower_hip, lower_knee = passive_angles(q[:, R.HIP_INDEX[leg]], q[:, R.KNEE_INDEX[leg]])
        out[f"{leg}_lower_hip_joint"] = lower_hip
        out[f"{leg}_lower_knee_joint"] = lower_knee
    return out


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b of quaternions (..., 4) in (x, y, z, w) order."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def rpy_to_quat(rpy) -> np.ndarray:
    """URDF roll, pitch, yaw (fixed axes x, y, z) -> quaternion (x, y, z, w)."""
    half = 0.5 * np.asarray(rpy, dtype=float)
    qx, qy, qz = (np.concatenate([np.eye(3)[i] * np.sin(h), [np.cos(h)]])
                  for i, h in enumerate(half))
    return quat_multiply(qz, quat_multiply(qy, qx))


def axis_angle_quat(axis, angle: np.ndarray) -> np.ndarray:
    """Rotation by `angle` (T,) [rad] about a unit axis -> quaternions (T, 4)."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    half = 0.5 * np.asarray(angle, dtype=float)
    return np.concatenate([np.sin(half)[:, None] * axis, np.cos(half)[:, None]], axis=1)


def link_transforms(joints: list[UrdfJoint], angles: dict[str, np.ndarray]) -> list[Transforms]:
    """Each joint's parent -> child transform for T samples (angles from joint_angles)."""
    n = len(next(iter(angles.values())))
    out = []
    for j in joints:
        rotation = np.tile(rpy_to_quat(j.rpy), (n, 1))
        if j.kind in MOVABLE:
            if j.name not in angles:
                raise ValueError(f"no angle for the movable joint {j.name}")
            rotation = quat_multiply(rotation, axis_angle_quat(j.axis, angles[j.name]))
        out.append(Transforms(j.parent, j.child, np.tile(np.asarray(j.xyz), (n, 1)), rotation))
    return out
