"""The simulator core behaves like a motor driver: bad input, clamps, determinism, IMU."""

import numpy as np
import pytest

from stoch2_policy.action import joint_targets
from stoch2_policy.gait import BoundGait
from stoch2_sim import robot as R
from stoch2_sim.simulator import SimConfig, Simulator


@pytest.fixture
def sim():
    s = Simulator()
    yield s
    s.close()


def test_nan_or_inf_targets_raise_naming_the_field(sim):
    with pytest.raises(ValueError, match="position_targets"):
        sim.step([np.nan] + [0.0] * 9)
    with pytest.raises(ValueError, match="velocity_targets"):
        sim.step(np.zeros(10), [np.inf] + [0.0] * 9)


def test_wrong_length_raises_naming_the_field(sim):
    with pytest.raises(ValueError, match="position_targets: expected 10"):
        sim.step(np.zeros(9))


def test_out_of_limit_targets_are_clamped_and_counted(sim):
    target = np.zeros(10)
    target[R.HIP_INDEX["fl"]] = 2.0
    target[R.SPINE_INDEX[0]] = -1.0
    state = sim.step(target)
    assert state.clamped == 2 and sim.clamp_count == 2
    for _ in range(60):
        state = sim.step(target)
    assert state.position[R.HIP_INDEX["fl"]] <= R.HIP_LIMIT_RAD + 0.02
    assert state.position[R.SPINE_INDEX[0]] >= -R.SPINE_LIMIT_RAD - 0.02


def test_torques_are_reported_and_limited(sim):
    target = np.zeros(10)
    target[R.KNEE_INDEX["fr"]] = 1.0
    state = sim.step(target)
    assert np.abs(state.effort).max() == pytest.approx(SimConfig().torque_limit_nm)


def _run(config, steps=150):
    s = Simulator(config)
    gait = BoundGait()
    trace = [s.step(joint_targets(gait.action(k * 0.01)).position) for k in range(steps)]
    s.close()
    return np.array([t.position for t in trace]), np.array([t.base_position for t in trace])


def test_same_seed_and_commands_give_identical_runs():
    cfg = SimConfig(seed=3, start_noise_rad=0.02)
    q1, x1 = _run(cfg)
    q2, x2 = _run(cfg)
    assert np.array_equal(q1, q2) and np.array_equal(x1, x2)
    q3, _ = _run(SimConfig(seed=4, start_noise_rad=0.02))
    assert not np.array_equal(q1, q3)


def test_imu_reads_gravity_up_at_rest(sim):
    for _ in range(100):
        state = sim.step(np.zeros(10))
    assert state.imu_linear_acceleration[2] == pytest.approx(R.GRAVITY_MPS2, abs=0.5)
    assert np.all(state.foot_contacts)
    assert sim.closure_gaps_m().max() < 1e-3


def test_rigid_mode_holds_the_spine_at_zero():
    s = Simulator(SimConfig(spine_mode="rigid"))
    target = np.zeros(10)
    target[list(R.SPINE_INDEX)] = [0.2, -0.2]
    for _ in range(50):
        state = s.step(target)
    s.close()
    assert np.abs(state.position[list(R.SPINE_INDEX)]).max() < 0.01


def test_callers_config_is_never_mutated():
    cfg = SimConfig()
    s = Simulator(cfg)
    s.close()
    assert cfg == SimConfig()
