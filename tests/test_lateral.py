"""The lateral stabiliser: its PD law by hand, the 7-D action's IK, the prior and files."""

import math

import numpy as np
import pytest

from stoch2_policy import action as A
from stoch2_policy.env import EnvConfig, Stoch2BoundEnv
from stoch2_policy.gait import BoundGait
from stoch2_policy.kinematics import ik_polar_one
from stoch2_policy.lateral import LateralConfig, LateralStabilizer
from stoch2_policy.prior import Prior
from stoch2_sim import robot as R

GAINS = LateralConfig(kp_roll_m_per_rad=0.05, kd_roll_m_s_per_rad=0.004, kp_yaw=0.5,
                      kd_yaw_s=0.04, max_dr_m=0.02, max_steer=0.3, control_dt_s=0.01)


def quat(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """(x, y, z, w) of intrinsic Z-Y-X (yaw, pitch, roll) angles."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


def test_pd_law_by_hand_first_step_has_no_rate_and_sets_the_heading():
    lat = LateralStabilizer(GAINS)
    dr, steer = lat.offsets(quat(0.1, 0.0, 0.3))
    assert dr == pytest.approx(-0.05 * 0.1) and steer == pytest.approx(0.0)  # heading 0.3 kept
    # 10 ms later: roll 0.12 (rate 2 rad/s), yaw 0.31 (error 0.01, rate 1 rad/s)
    dr, steer = lat.offsets(quat(0.12, 0.0, 0.31))
    assert dr == pytest.approx(-(0.05 * 0.12 + 0.004 * 2.0))
    assert steer == pytest.approx(0.5 * 0.01 + 0.04 * 1.0)
    lat.reset()  # a new episode: the heading reference is taken again
    assert lat.offsets(quat(0.0, 0.0, -2.0)) == pytest.approx((0.0, 0.0))


def test_limits_clip_and_yaw_wraps_across_pi():
    lat = LateralStabilizer(GAINS)
    lat.offsets(quat(0.0, 0.0, math.pi - 0.01))
    dr, steer = lat.offsets(quat(-1.0, 0.0, -math.pi + 0.01))  # +0.02 rad of yaw, not -6.26
    assert dr == pytest.approx(0.02)  # clipped at max_dr_m
    assert steer == pytest.approx(0.5 * 0.02 + 0.04 * 2.0, abs=1e-9)
    _, steer = lat.offsets(quat(0.0, 0.0, -math.pi + 1.5))
    assert steer == pytest.approx(0.3)  # clipped at max_steer


def test_heading_integral_by_hand_and_no_wind_up_while_saturated():
    from dataclasses import replace

    lat = LateralStabilizer(replace(GAINS, kd_yaw_s=0.0, ki_yaw_per_s=2.0))
    lat.offsets(quat(0.0, 0.0, 0.0))  # heading 0; the integral starts at 0
    _, steer = lat.offsets(quat(0.0, 0.0, 0.1))  # error 0.1: the integral is still 0
    assert steer == pytest.approx(0.5 * 0.1)
    assert lat.heading_integral == pytest.approx(0.1 * 0.01)
    _, steer = lat.offsets(quat(0.0, 0.0, 0.1))
    assert steer == pytest.approx(0.5 * 0.1 + 2.0 * 0.001)
    for _ in range(5):  # a large error saturates the output: the integral stops growing
        _, steer = lat.offsets(quat(0.0, 0.0, 1.0))
    held = lat.heading_integral
    _, steer = lat.offsets(quat(0.0, 0.0, 1.0))
    assert steer == pytest.approx(0.3) and lat.heading_integral == held
    _, steer = lat.offsets(quat(0.0, 0.0, -0.2))  # the error turns: it integrates again
    assert lat.heading_integral == pytest.approx(held - 0.2 * 0.01)
    lat.reset()
    assert lat.heading_integral == 0.0


def test_files_from_before_the_heading_integral_load_without_it():
    prior = Prior("rhythm", 0.5, BoundGait(), lateral=GAINS)
    meta = prior.metadata()
    assert meta["lateral"]["ki_yaw_per_s"] == 0.0  # written by this stack
    old = {**meta, "lateral": {k: v for k, v in meta["lateral"].items()
                               if k != "ki_yaw_per_s"}}
    assert Prior.from_metadata(old).lateral.config == GAINS
    with pytest.raises(ValueError, match="lateral.kp_yaw is missing"):
        Prior.from_metadata({**meta, "lateral": {k: v for k, v in meta["lateral"].items()
                                                 if k != "kp_yaw"}})
    with pytest.raises(ValueError, match="lateral ki_yaw_per_s must be a finite number"):
        LateralConfig(ki_yaw_per_s=math.nan)


def test_seven_d_action_with_zero_differentials_is_the_five_d_one():
    physical = BoundGait().at_phase(0.3)
    five = A.joint_targets(physical)
    seven = A.joint_targets(np.append(physical, [0.0, 0.0]))
    assert np.array_equal(five.position, seven.position)


def test_seven_d_action_lengthens_the_left_legs_and_scales_their_swing():
    r_f, a_f, r_b, a_b, beta = BoundGait().at_phase(0.3)
    dr, steer = 0.01, 0.2
    q = A.joint_targets(np.array([r_f, a_f, r_b, a_b, beta, dr, steer])).position
    c = A.SWING_CENTRE_RAD
    for leg, r, a in (("fl", r_f, a_f), ("fr", r_f, a_f), ("bl", r_b, a_b), ("br", r_b, a_b)):
        side = 1.0 if leg[1] == "l" else -1.0
        hip, knee, _ = ik_polar_one(r + side * dr, c + (a - c) * (1 + side * steer))
        assert (q[R.HIP_INDEX[leg]], q[R.KNEE_INDEX[leg]]) == pytest.approx((hip, knee), abs=1e-12)
    with pytest.raises(ValueError, match="expected 5 .or 7"):
        A.joint_targets(np.zeros(6))


def test_prior_with_the_stabiliser_appends_its_offsets_and_records_them():
    prior = Prior("rhythm", 0.5, BoundGait(), lateral=GAINS)
    obs = np.zeros(34, dtype=np.float32)
    obs[30:34] = quat(0.1, 0.0, 0.0)
    out = prior.action(np.zeros(7), 0.0, obs)
    assert out.shape == (7,) and out[5] == pytest.approx(-0.005, abs=1e-7)
    with pytest.raises(ValueError, match="needs the observation"):
        prior.action(np.zeros(7), 0.0)
    meta = prior.metadata()
    assert meta["lateral"]["kp_yaw"] == 0.5
    assert Prior.from_metadata(meta).lateral.config == GAINS
    without = {k: v for k, v in meta.items() if k != "lateral"}  # files from before
    assert Prior.from_metadata(without).lateral is None
    with pytest.raises(ValueError, match="lateral.kp_pitch"):
        Prior.from_metadata({**meta, "lateral": {**meta["lateral"], "kp_pitch": 1.0}})
    with pytest.raises(ValueError, match="lateral max_dr_m"):
        Prior.from_metadata({**meta, "lateral": {**meta["lateral"], "max_dr_m": -1.0}})
    assert Prior("rhythm", 0.5, BoundGait(), lateral=LateralConfig()).lateral is None  # off


def test_env_runs_the_stabiliser_from_its_settings():
    env = Stoch2BoundEnv(prior="rhythm", lateral_kp_roll=0.05, lateral_kp_yaw=0.5)
    assert env._prior.lateral is not None
    assert EnvConfig().make_prior().lateral is None
    env.reset(seed=3)
    for _ in range(20):
        _, reward, terminated, _, _ = env.step(np.zeros(7, dtype=np.float32))
        assert np.isfinite(reward) and not terminated
    env.close()
