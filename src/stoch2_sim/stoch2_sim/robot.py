"""Stoch 2 constants: the one source of joint names, order, limits, geometry and masses.

Conventions: x forward, y left, z up (REP-103); angles in radians, SI units.
Leg angles live in each leg's sagittal plane, measured counter-clockwise from +x
towards +z, so a positive hip or knee angle swings the link forward. The spine
joints turn about +y (positive pitch): a positive front angle tips the front body
nose down, and the bound's coupling beta_rear = -beta_front arches the back up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stoch2_sim.geometry import circle_intersection, rpy_of, unit

LEGS = ("fl", "fr", "bl", "br")
"""Leg order everywhere: front left, front right, back left, back right."""

FRONT_LEGS = ("fl", "fr")
BACK_LEGS = ("bl", "br")

MOTOR_JOINTS = (
    "fl_hip_joint", "fl_knee_joint",
    "fr_hip_joint", "fr_knee_joint",
    "bl_hip_joint", "bl_knee_joint",
    "br_hip_joint", "br_knee_joint",
    "front_spine_joint", "back_spine_joint",
)
"""The 10 actuated joints in the order of every array, topic and observation."""

NUM_MOTORS = len(MOTOR_JOINTS)
SPINE_JOINTS = ("front_spine_joint", "back_spine_joint")
HIP_INDEX = {leg: MOTOR_JOINTS.index(f"{leg}_hip_joint") for leg in LEGS}
KNEE_INDEX = {leg: MOTOR_JOINTS.index(f"{leg}_knee_joint") for leg in LEGS}
SPINE_INDEX = (MOTOR_JOINTS.index("front_spine_joint"), MOTOR_JOINTS.index("back_spine_joint"))

HIP_LIMIT_RAD = 0.78  # the paper's +-45 deg
KNEE_LIMIT_RAD = 1.22  # the paper's +-70 deg
SPINE_LIMIT_RAD = 0.26  # the paper's +-15 deg

_LIMITS = {"hip": HIP_LIMIT_RAD, "knee": KNEE_LIMIT_RAD, "spine": SPINE_LIMIT_RAD}
MOTOR_LOWER_RAD = np.array([-_LIMITS[name.split("_")[1]] for name in MOTOR_JOINTS])
MOTOR_UPPER_RAD = -MOTOR_LOWER_RAD

TORQUE_LIMIT_NM = 7.0


@dataclass(frozen=True)
class FiveBar:
    """Five-bar leg dimensions [m, rad]; origin at the hip motor H, knee motor K ahead."""

    hip_to_knee: float = 0.035  # H -> K, horizontal, K forward
    l1: float = 0.120  # upper hip link, H -> lower-hip joint J
    l2: float = 0.15015  # lower-hip joint J -> foot (straight line)
    l2a: float = 0.040  # J -> closure point C
    alpha1: float = 0.2532  # angle between J->foot and J->C (C turned towards the knee)
    l4: float = 0.040  # upper knee link, K -> lower-knee joint Kj
    l3: float = 0.15501  # lower knee link, Kj -> C
    hip_zero: float = -3.0 * math.pi / 4.0  # upper-hip direction at hip motor zero
    knee_zero: float = -7.0 * math.pi / 18.0  # upper-knee direction at knee motor zero
    foot_radius: float = 0.010  # [m] (same as FOOT_RADIUS_M)

    @property
    def reach_max(self) -> float:
        """Largest hip-to-foot distance."""
        return self.l1 + self.l2

    @property
    def reach_min(self) -> float:
        """Smallest hip-to-foot distance."""
        return abs(self.l1 - self.l2)

    @property
    def knee_position(self) -> np.ndarray:
        """K in the sagittal frame at H."""
        return np.array([self.hip_to_knee, 0.0])


LEG = FiveBar()

# Workspace box for polar foot targets (r from H, alpha from straight down, + forward),
# inside the closable region of the five-bar (see docs/robot.md).
FOOT_R_RANGE_M = (0.150, 0.235)
FOOT_ALPHA_RANGE_RAD = (-0.40, 0.40)


def zero_pose() -> dict[str, float]:
    """Absolute link directions of the closed leg at motor zero (the URDF's zero pose)."""
    j = LEG.l1 * unit(LEG.hip_zero)
    kj = LEG.knee_position + LEG.l4 * unit(LEG.knee_zero)
    c = circle_intersection(j, LEG.l2a, kj, LEG.l3)
    lower_knee = math.atan2(*(c - kj)[::-1])
    lower_hip = math.atan2(*(c - j)[::-1]) + LEG.alpha1
    return {"lower_hip": lower_hip, "lower_knee": lower_knee}


# Mounts in the spine-link frame at zero spine angle (left side; right mirrors y).
FRONT_SPINE_X_M = 0.0510
BACK_SPINE_X_M = -0.0510
SPINE_LENGTH_M = FRONT_SPINE_X_M - BACK_SPINE_X_M
ABDUCTION_MOUNT_M = {"f": (0.1341, 0.1151, 0.0074), "b": (-0.1368, 0.1151, 0.0074)}
HIP_BELOW_ABDUCTION_M = 0.0385
HIP_BEHIND_ABDUCTION_M = 0.0175
HIP_INBOARD_ABDUCTION_M = 0.0015


def hip_mount(leg: str) -> np.ndarray:
    """Hip motor axis H of a leg in the spine-link frame at zero spine."""
    ax, ay, az = ABDUCTION_MOUNT_M[leg[0]]
    side = 1.0 if leg[1] == "l" else -1.0
    return np.array([ax - HIP_BEHIND_ABDUCTION_M,
                     side * (ay - HIP_INBOARD_ABDUCTION_M),
                     az - HIP_BELOW_ABDUCTION_M])


# Masses [kg] and inertias [kg m^2].
BODY_MASS_KG = 1.1
BODY_INERTIA = (2.3e-3, 5.8e-4, 2.6e-3)
BODY_COM_OUTBOARD_M = 0.089
BODY_COM_UP_M = 0.02
SPINE_MASS_KG = 0.1
ABDUCTION_MASS_KG = 0.277
LEG_LINK_MASS_KG = 0.1
FOOT_RADIUS_M = 0.010
FOOT_MASS_KG = 0.01  # taken out of the lower-hip link's 0.1 kg
LEG_LINK_INERTIA = 1.4e-5
ROTOR_INERTIA_KGM2 = 2.0e-3
"""Reflected rotor inertia added about each motor axis (geared motors carry one)."""

TOTAL_MASS_KG = 2 * BODY_MASS_KG + SPINE_MASS_KG + 4 * (ABDUCTION_MASS_KG + 4 * LEG_LINK_MASS_KG)
LEG_LENGTH_L0_M = 0.245  # the paper's leg length for the Froude number
BODY_LENGTH_M = 0.38  # nose to tail, 2.1 m/s at 5.5 body lengths/s
GRAVITY_MPS2 = 9.8

# Passive joint limits [rad]: the range the IK workspace box uses plus 0.4 rad of margin
# (tests/test_kinematics.py checks the margin), so the leg cannot fold into its other
# closed-loop configuration.
LOWER_HIP_LIMITS_RAD = (-0.55, 1.20)
LOWER_KNEE_LIMITS_RAD = (-1.20, 0.65)

# A fall, as the group's env defined it: roll > 30 deg, pitch > 35 deg, or the base too low.
FALL_ROLL_DEG = 30.0  # [deg] |roll| past this is a fall
FALL_PITCH_DEG = 35.0  # [deg] |pitch| past this is a fall
FALL_ROLL_RAD = math.radians(FALL_ROLL_DEG)
FALL_PITCH_RAD = math.radians(FALL_PITCH_DEG)
FALL_HEIGHT_M = 0.12


def is_fallen(orientation_xyzw, base_height_m: float) -> bool:
    """True when the body has tipped over or collapsed."""
    roll, pitch, _ = rpy_of(orientation_xyzw)
    return bool(abs(roll) > FALL_ROLL_RAD or abs(pitch) > FALL_PITCH_RAD
                or base_height_m < FALL_HEIGHT_M)
