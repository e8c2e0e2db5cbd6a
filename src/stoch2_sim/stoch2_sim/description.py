"""The robot description: generates urdf/stoch2.urdf from stoch2_sim.robot and finds it.

URDF cannot express the five-bar loops; the simulator closes them with one
point-to-point constraint per leg between the lower-hip and lower-knee links at C.
Run `python -m stoch2_sim.description` to regenerate the file after changing robot.py.
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from stoch2_sim import robot as R
from stoch2_sim.geometry import unit

URDF_ENV_VAR = "STOCH2_URDF"


def _fmt(values) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _inertial(mass: float, com, inertia) -> str:
    ixx, iyy, izz = inertia
    return (f'<inertial><origin xyz="{_fmt(com)}"/><mass value="{mass:.6g}"/>'
            f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>'
            "</inertial>")


def _box(size, xyz, collide: bool = True) -> str:
    geom = f'<geometry><box size="{_fmt(size)}"/></geometry>'
    origin = f'<origin xyz="{_fmt(xyz)}"/>'
    vis = f'<visual>{origin}{geom}<material name="body"/></visual>'
    return vis + (f"<collision>{origin}{geom}</collision>" if collide else "")


def _rod(start, direction_rad: float, length: float, radius: float = 0.006) -> str:
    """Visual cylinder in the x-z plane from `start` along `direction_rad`."""
    mid = np.asarray(start) + 0.5 * length * _xz(direction_rad)
    rpy = (0.0, math.pi / 2.0 - direction_rad, 0.0)
    return (f'<visual><origin xyz="{_fmt(mid)}" rpy="{_fmt(rpy)}"/>'
            f'<geometry><cylinder radius="{radius}" length="{length:.6g}"/></geometry>'
            '<material name="leg"/></visual>')


def _xz(direction_rad: float, length: float = 1.0) -> np.ndarray:
    """Sagittal direction as a 3-D vector (x forward, z up)."""
    u = unit(direction_rad) * length
    return np.array([u[0], 0.0, u[1]])


def _link(name: str, body: str) -> str:
    return f'<link name="{name}">{body}</link>'


def _joint(name: str, kind: str, parent: str, child: str, xyz, axis=None, limits=None,
           effort: float = R.TORQUE_LIMIT_NM) -> str:
    text = (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{_fmt(xyz)}"/>')
    if axis is not None:
        text += f'<axis xyz="{_fmt(axis)}"/>'
    if limits is not None:
        text += (f'<limit lower="{limits[0]:.6g}" upper="{limits[1]:.6g}" '
                 f'effort="{effort:.6g}" velocity="30"/>')
    return text + "</joint>"


def _leg(leg: str, body_link: str, body_origin_x: float) -> list[str]:
    """Links and joints of one five-bar leg hung from its body module."""
    zero = R.zero_pose()
    hip = R.hip_mount(leg)
    ax, ay, az = R.ABDUCTION_MOUNT_M[leg[0]]
    abduction = np.array([ax, ay if leg[1] == "l" else -ay, az])
    hip_in_abd = hip - abduction
    knee_in_abd = hip_in_abd + np.array([R.LEG.hip_to_knee, 0.0, 0.0])
    leg_axis = (0.0, -1.0, 0.0)  # positive angle = counter-clockwise in (x, z)
    small = (R.LEG_LINK_INERTIA,) * 3
    rotor = R.ROTOR_INERTIA_KGM2  # a disc about the motor axis: iyy = 2 ixx = 2 izz
    motor = (R.LEG_LINK_INERTIA + rotor / 2, R.LEG_LINK_INERTIA + rotor,
             R.LEG_LINK_INERTIA + rotor / 2)
    l1_end = _xz(R.LEG.hip_zero, R.LEG.l1)
    l4_end = _xz(R.LEG.knee_zero, R.LEG.l4)
    foot = _xz(zero["lower_hip"], R.LEG.l2)
    lower_hip_mass = R.LEG_LINK_MASS_KG - R.FOOT_MASS_KG
    parts = [
        _link(f"{leg}_abduction_link",
              _inertial(R.ABDUCTION_MASS_KG, (0, 0, 0), (1e-4, 1e-4, 1e-4))
              + _box((0.05, 0.03, 0.05), (0, 0, -0.01), collide=False)),
        _joint(f"{leg}_abduction_joint", "fixed", body_link, f"{leg}_abduction_link",
               abduction - np.array([body_origin_x, 0.0, 0.0])),
        _link(f"{leg}_upper_hip_link",
              _inertial(R.LEG_LINK_MASS_KG, 0.5 * l1_end, motor)
              + _rod((0, 0, 0), R.LEG.hip_zero, R.LEG.l1)),
        _joint(f"{leg}_hip_joint", "revolute", f"{leg}_abduction_link", f"{leg}_upper_hip_link",
               hip_in_abd, leg_axis, (-R.HIP_LIMIT_RAD, R.HIP_LIMIT_RAD)),
        _link(f"{leg}_lower_hip_link",
              _inertial(lower_hip_mass, 0.5 * foot, small)
              + _rod((0, 0, 0), zero["lower_hip"], R.LEG.l2)),
        _joint(f"{leg}_lower_hip_joint", "revolute", f"{leg}_upper_hip_link",
               f"{leg}_lower_hip_link", l1_end, leg_axis, R.LOWER_HIP_LIMITS_RAD, effort=0.0),
        _link(f"{leg}_foot_link",
              _inertial(R.FOOT_MASS_KG, (0, 0, 0), (1e-6, 1e-6, 1e-6))
              + f'<visual><geometry><sphere radius="{R.LEG.foot_radius}"/></geometry>'
              '<material name="foot"/></visual>'
              f'<collision><geometry><sphere radius="{R.LEG.foot_radius}"/></geometry>'
              "</collision>"),
        _joint(f"{leg}_foot_joint", "fixed", f"{leg}_lower_hip_link", f"{leg}_foot_link", foot),
        _link(f"{leg}_upper_knee_link",
              _inertial(R.LEG_LINK_MASS_KG, 0.5 * l4_end, motor)
              + _rod((0, 0, 0), R.LEG.knee_zero, R.LEG.l4)),
        _joint(f"{leg}_knee_joint", "revolute", f"{leg}_abduction_link",
               f"{leg}_upper_knee_link", knee_in_abd, leg_axis,
               (-R.KNEE_LIMIT_RAD, R.KNEE_LIMIT_RAD)),
        _link(f"{leg}_lower_knee_link",
              _inertial(R.LEG_LINK_MASS_KG, 0.5 * _xz(zero["lower_knee"], R.LEG.l3), small)
              + _rod((0, 0, 0), zero["lower_knee"], R.LEG.l3, radius=0.004)),
        _joint(f"{leg}_lower_knee_joint", "revolute", f"{leg}_upper_knee_link",
               f"{leg}_lower_knee_link", l4_end, leg_axis, R.LOWER_KNEE_LIMITS_RAD, effort=0.0),
    ]
    return parts


def closure_pivots() -> dict[str, np.ndarray]:
    """Closure point C in the lower-hip and lower-knee link frames (joint origins)."""
    zero = R.zero_pose()
    return {
        "lower_hip": _xz(zero["lower_hip"] - R.LEG.alpha1, R.LEG.l2a),
        "lower_knee": _xz(zero["lower_knee"], R.LEG.l3),
    }


def urdf_text() -> str:
    """The whole URDF as a string."""
    body_size = (0.134, 0.20, 0.05)
    front_x, back_x = R.FRONT_SPINE_X_M, R.BACK_SPINE_X_M
    spine = (-R.SPINE_LIMIT_RAD, R.SPINE_LIMIT_RAD)
    rotor = 2 * R.ROTOR_INERTIA_KGM2  # both spine motors' rotors turn about y on this link
    spine_inertia = (1e-4 + rotor / 2, 1e-4 + rotor, 1e-4 + rotor / 2)
    parts = [
        '<?xml version="1.0"?>',
        "<!-- Generated by `python -m stoch2_sim.description` from stoch2_sim/robot.py. "
        "Do not edit by hand. -->",
        '<robot name="stoch2">',
        '<material name="body"><color rgba="0.2 0.3 0.6 1"/></material>',
        '<material name="leg"><color rgba="0.8 0.8 0.8 1"/></material>',
        '<material name="foot"><color rgba="0.1 0.1 0.1 1"/></material>',
        _link("spine_link", _inertial(R.SPINE_MASS_KG, (0, 0, 0), spine_inertia)
              + _box((R.SPINE_LENGTH_M, 0.06, 0.03), (0, 0, 0))),
        _link("front_body_link",
              _inertial(R.BODY_MASS_KG, (R.BODY_COM_OUTBOARD_M, 0, R.BODY_COM_UP_M), R.BODY_INERTIA)
              + _box(body_size, (body_size[0] / 2, 0, 0.01))),
        _joint("front_spine_joint", "revolute", "spine_link", "front_body_link",
               (front_x, 0, 0), (0, 1, 0), spine),
        _link("back_body_link",
              _inertial(R.BODY_MASS_KG, (-R.BODY_COM_OUTBOARD_M, 0, R.BODY_COM_UP_M),
                        R.BODY_INERTIA)
              + _box(body_size, (-body_size[0] / 2, 0, 0.01))),
        _joint("back_spine_joint", "revolute", "spine_link", "back_body_link",
               (back_x, 0, 0), (0, 1, 0), spine),
    ]
    for leg in R.LEGS:
        front = leg[0] == "f"
        parts += _leg(leg, "front_body_link" if front else "back_body_link",
                      front_x if front else back_x)
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


def repo_urdf_path() -> Path:
    """urdf/stoch2.urdf of the source tree this module sits in."""
    return Path(__file__).resolve().parents[3] / "urdf" / "stoch2.urdf"


def urdf_path() -> Path:
    """Where the URDF is: $STOCH2_URDF, the installed share folder, or the source tree."""
    if os.environ.get(URDF_ENV_VAR):
        return Path(os.environ[URDF_ENV_VAR])
    try:
        from ament_index_python.packages import get_package_share_directory

        installed = Path(get_package_share_directory("stoch2_sim")) / "urdf" / "stoch2.urdf"
        if installed.is_file():
            return installed
    except (ImportError, LookupError, ValueError, OSError):
        pass
    return repo_urdf_path()


def main() -> None:
    """Write the URDF to the source tree (or the path given)."""
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else repo_urdf_path()
    out.write_text(urdf_text())
    print(f"wrote {quoteattr(str(out))}")


if __name__ == "__main__":
    main()
