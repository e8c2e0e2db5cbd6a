"""Pushes on the body (SimConfig.push_interval_s, push_speed_mps): when they come, what they
do, that they leave the starts and the runs without them as they were, and bad values."""

import math

import numpy as np
import pytest

from stoch2_analysis.endurance import main as endurance
from stoch2_policy.env import Stoch2BoundEnv
from stoch2_sim import robot as R
from stoch2_sim.geometry import quat_to_matrix
from stoch2_sim.simulator import SimConfig, Simulator

HOME = np.zeros(R.NUM_MOTORS)


def _run(config: SimConfig, steps: int) -> tuple[Simulator, list]:
    sim = Simulator(config)
    states = [sim.state] + [sim.step(HOME) for _ in range(steps)]
    return sim, states


def test_pushes_change_the_body_velocity_by_the_set_speed_at_random_times():
    config = SimConfig(seed=3, start_height_m=2.0, push_interval_s=0.1, push_speed_mps=0.5)
    sim, states = _run(config, 50)  # 0.5 s of a 2 m drop: no contact blurs the jumps
    assert 3 <= len(sim.pushes) <= 10
    times = [t for t, _, _ in sim.pushes]
    gaps = np.diff([0.0, *times])
    assert np.all(gaps >= 0.05 - 1e-9) and np.all(gaps <= 0.15 + 0.01 + 1e-9)  # 0.5-1.5 x 0.1
    for t, dvx, dvy in sim.pushes:
        assert math.hypot(dvx, dvy) == pytest.approx(0.5)
        k = round(t / config.control_dt_s)  # the push comes at the start of step k -> k+1
        rot = _world(states[k]), _world(states[k + 1])
        jump = rot[1][:2] - rot[0][:2]
        assert jump == pytest.approx([dvx, dvy], abs=0.02)  # plus 10 ms of free flight
    sim.close()


def _world(state) -> np.ndarray:
    """Base velocity in the world frame from the state's body-frame one."""
    return quat_to_matrix(state.imu_orientation) @ state.base_linear_velocity


def test_pushes_repeat_with_the_seed_and_leave_the_start_as_it_was():
    pushed = SimConfig(seed=5, start_noise_rad=0.05, push_interval_s=0.1, push_speed_mps=0.3)
    a, sa = _run(pushed, 30)
    b, sb = _run(pushed, 30)
    assert a.pushes == b.pushes and np.array_equal(sa[-1].base_position, sb[-1].base_position)
    c, sc = _run(SimConfig(seed=5, start_noise_rad=0.05), 30)
    assert np.array_equal(sa[0].imu_orientation, sc[0].imu_orientation)  # same start
    assert c.pushes == [] and not np.array_equal(sa[-1].base_position, sc[-1].base_position)
    a.reset(seed=5)  # a reset with the seed draws the same pushes again
    for _ in range(30):
        a.step(HOME)
    assert a.pushes == b.pushes
    for sim in (a, b, c):
        sim.close()


def test_no_pushes_unless_both_settings_are_set():
    for config in (SimConfig(push_interval_s=0.1), SimConfig(push_speed_mps=0.3)):
        sim, _ = _run(config, 30)
        assert not config.pushes and sim.pushes == []
        sim.close()


def test_bad_push_settings_are_refused_naming_them(tmp_path, capsys):
    for name in ("push_interval_s", "push_speed_mps"):
        for bad in (-1.0, float("nan"), "1", True):
            with pytest.raises(ValueError, match=name):
                SimConfig(**{name: bad})
    assert endurance(["--controllers", "scripted", "--speeds", "1.0", "--seconds", "1",
                      "--trials", "1", "--workers", "1", "--push-interval", "2",
                      "--push-speed", "-0.3", "--out", str(tmp_path)]) == 2
    assert "push_speed_mps must be a finite number >= 0" in capsys.readouterr().err
    assert not (tmp_path / "endurance.json").exists()


def test_the_env_and_the_endurance_runs_push_and_say_so(tmp_path, capsys):
    env = Stoch2BoundEnv(push_interval_s=0.1, push_speed_mps=0.3)
    env.reset(seed=0)
    for _ in range(30):
        env.step(np.zeros(env.action_space.shape, np.float32))
    assert len(env._sim.pushes) >= 2
    assert endurance(["--controllers", "scripted", "--speeds", "1.0", "--seconds", "1",
                      "--trials", "1", "--workers", "1", "--push-interval", "0.5",
                      "--push-speed", "0.2", "--out", str(tmp_path)]) == 0
    assert "pushes 0.2 m/s every 0.5 s" in capsys.readouterr().out
