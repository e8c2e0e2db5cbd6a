"""Metrics against signals with known answers."""

import math

import numpy as np
import pytest

from stoch2_analysis import metrics as M
from stoch2_sim import robot as R


def test_known_power_profile_gives_known_cost_of_transport():
    # one joint: tau = 2 N m, omega = +3 rad/s for 1 s then -3 rad/s for 1 s at 100 Hz
    t = np.arange(200) * 0.01
    effort = np.zeros((200, 10))
    velocity = np.zeros((200, 10))
    effort[:, 0] = 2.0
    velocity[:100, 0] = 3.0
    velocity[100:, 0] = -3.0
    work = M.positive_work_j(effort, velocity, t)
    assert work == pytest.approx(6.0)  # 6 W for 1 s; the braking second counts nothing
    # 6 J over 2 m with M = 5.008 kg: 6 / (5.008 * 9.8 * 2)
    assert M.cost_of_transport(work, 2.0) == pytest.approx(6.0 / (R.TOTAL_MASS_KG * 9.8 * 2.0))


def test_cost_of_transport_without_progress_is_nan_not_zero():
    assert math.isnan(M.cost_of_transport(3.0, 0.0))


def test_speed_froude_and_body_lengths():
    t = np.linspace(0.0, 10.0, 1001)
    x = 2.1 * t
    v = M.mean_speed_mps(x, t)
    assert v == pytest.approx(2.1)
    assert M.froude(v) == pytest.approx(2.1**2 / (9.8 * 0.245))
    assert M.body_lengths_per_s(v) == pytest.approx(2.1 / 0.38)


def test_pair_phase_lag_of_antiphase_and_in_phase_signals():
    t = np.arange(1000) * 0.01
    front = np.sin(2 * np.pi * 3 * t)
    assert M.pair_phase_lag_deg(front, np.sin(2 * np.pi * 3 * t - np.pi), t) == pytest.approx(
        180.0, abs=2.0)
    assert M.pair_phase_lag_deg(front, np.sin(2 * np.pi * 3 * t - np.pi / 2), t) == pytest.approx(
        90.0, abs=2.0)
    assert M.dominant_frequency_hz(front, t) == pytest.approx(3.0, abs=0.1)


def test_synthetic_foot_trajectory_gives_known_stride_length_and_frequency():
    # a foot that touches down every 0.5 s while the body moves at 0.8 m/s: strides of 0.4 m
    t = np.arange(0, 5.0, 0.01)
    phase = (t % 0.5) / 0.5
    z = np.where(phase < 0.4, R.FOOT_RADIUS_M, R.FOOT_RADIUS_M + 0.05 * np.sin(
        np.pi * (phase - 0.4) / 0.6))
    x = 0.8 * t
    stance = M.stance_mask(np.repeat(z[:, None], 4, axis=1))
    touchdowns = M.touchdown_indices(stance)
    assert all(len(idx) == 9 for idx in touchdowns)
    strides = M.stride_lengths_m(np.repeat(x[:, None], 4, axis=1), touchdowns)
    assert strides == pytest.approx(np.full(len(strides), 0.4), abs=0.011)
    assert M.stride_frequency_hz(t, touchdowns) == pytest.approx(2.0, abs=0.05)


def test_known_torque_trace_gives_known_peak_and_cycle_profile():
    t = np.arange(0, 4.0, 0.01)
    torque = np.stack([3.0 * np.sin(2 * np.pi * t), -5.0 * np.ones_like(t)], axis=1)
    assert M.peak_abs(torque) == pytest.approx([3.0, 5.0], abs=1e-3)
    starts = np.arange(0, 400, 100)  # cycles of 1 s
    mean, std = M.cycle_profiles(torque, starts, points=4)
    assert mean[:, 0] == pytest.approx([0.0, 3.0, 0.0, -3.0], abs=1e-9)
    assert mean[:, 1] == pytest.approx([-5.0] * 4) and std.max() == pytest.approx(0.0, abs=1e-9)


def test_torque_percentile_and_time_at_limit_by_hand():
    torque = np.array([[1.0, -7.0], [2.0, 6.9], [-3.0, 0.0], [4.0, 7.0]])
    assert M.fraction_at_limit(torque, 7.0) == pytest.approx(3 / 8)  # 7.0, 6.9 (>= 6.86), 7.0
    assert M.percentile_abs(torque, 50.0) == pytest.approx(3.5)  # |.| sorted: 0 1 2 3 4 6.9 7 7
    assert M.percentile_abs(torque, 100.0) == pytest.approx(7.0)


def test_feet_from_kinematics_match_the_simulator():
    from stoch2_policy.action import joint_targets
    from stoch2_policy.gait import BoundGait
    from stoch2_sim.simulator import Simulator

    sim, gait = Simulator(), BoundGait()
    worst = 0.0
    for k in range(150):
        s = sim.step(joint_targets(gait.action(k * 0.01)).position)
        feet = M.feet_world(s.position[None], s.base_position[None], s.imu_orientation[None])[0]
        worst = max(worst, np.abs(feet - sim.foot_positions_world()).max())
    sim.close()
    assert worst < 0.002


def test_yaw_drift_by_hand_unwraps_past_180():
    # yaw 0 -> 170 -> 190 degrees (a quaternion about z: (0, 0, sin(y/2), cos(y/2)))
    yaw = np.radians([0.0, 170.0, 190.0])
    quats = np.stack([np.zeros(3), np.zeros(3), np.sin(yaw / 2), np.cos(yaw / 2)], axis=1)
    assert M.yaw_drift_deg(quats) == pytest.approx(190.0)
    assert M.yaw_drift_deg(quats[::-1]) == pytest.approx(-190.0)
