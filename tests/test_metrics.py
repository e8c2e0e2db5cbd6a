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
