"""Speed-conditioned policies: the command input, warm start, files, and the live v_des."""

import math

import numpy as np
import pytest
import torch

from stoch2_policy import observation as O
from stoch2_policy.env import Stoch2BoundEnv
from stoch2_policy.policy_file import (
    PolicyFileError,
    export_policy,
    load_policy,
    read_policy,
    warm_start,
)
from stoch2_policy.ppo import ActorCritic


def test_env_appends_the_command_and_rewards_against_it():
    env = Stoch2BoundEnv(speed_command=True, sigma=0.5, v_des_min=0.5, v_des_max=2.5)
    obs, info = env.reset(seed=3)
    assert obs.shape == (35,) and env.observation_space.shape == (35,)
    assert 0.5 <= obs[-1] <= 2.5 and obs[-1] == pytest.approx(info["v_des"])
    obs, _ = env.reset(seed=3, options={"v_des": 1.25})
    assert obs[-1] == pytest.approx(1.25)
    _, reward, _, _, info = env.step(np.zeros(5, dtype=np.float32))
    expected = math.exp(-((info["speed_mps"] - 1.25) ** 2) / (2 * 0.5**2))
    assert info["v_des"] == 1.25
    assert info["reward/velocity"] == pytest.approx(expected)
    assert reward == pytest.approx(expected + info["reward/energy"])
    env.close()


def test_command_is_redrawn_every_hold_unless_fixed():
    env = Stoch2BoundEnv(speed_command=True, command_hold_steps=2)
    zero = np.zeros(5, dtype=np.float32)
    obs, _ = env.reset(seed=0)
    seen = {float(obs[-1])}
    for _ in range(6):
        obs, *_ = env.step(zero)
        seen.add(float(obs[-1]))
    assert len(seen) == 4  # the first draw and one per 2 steps
    obs, _ = env.reset(seed=0, options={"v_des": 2.0})
    for _ in range(6):
        obs, *_ = env.step(zero)
        assert obs[-1] == pytest.approx(2.0)
    env.close()


def test_fixed_speed_env_keeps_the_34_inputs():
    env = Stoch2BoundEnv()
    obs, _ = env.reset(seed=0)
    assert obs.shape == (O.OBS_DIM,)
    env.close()


@pytest.fixture
def fixed_file(tmp_path):
    torch.manual_seed(0)
    model = ActorCritic(34, 5)
    with torch.no_grad():
        model.actor[-2].weight.normal_()  # a policy whose output varies with its input
    path = tmp_path / "fixed.pt"
    export_policy(model, path, {"spine": "active", "v_des": 2.0})
    return path


def test_warm_start_keeps_the_loaded_behaviour_for_every_command(fixed_file):
    model = ActorCritic(35, 5)
    warm_start(model, fixed_file, (0.5, 2.5))
    actor, _ = read_policy(fixed_file)
    obs = torch.randn(8, 34)
    want = actor(obs)
    for v in (0.5, 1.5, 2.5):
        got = model.actor(model.normalizer(torch.cat([obs, torch.full((8, 1), v)], 1)))
        assert torch.allclose(got, want, atol=1e-6)
    assert model.normalizer.mean[-1] == pytest.approx(1.5)
    assert model.normalizer.var[-1] == pytest.approx(4 / 12)


def test_warm_start_refuses_an_input_it_cannot_map(fixed_file):
    with pytest.raises(PolicyFileError, match="34 inputs"):
        warm_start(ActorCritic(35, 5), fixed_file, None)


@pytest.fixture
def command_file(tmp_path):
    torch.manual_seed(1)
    model = ActorCritic(35, 5)
    with torch.no_grad():
        model.actor[-2].weight.normal_()
    path = tmp_path / "cmd.pt"
    export_policy(model, path, {"spine": "active", "v_des": 2.0,
                                "env_config": {"speed_command": True, "prior": "none",
                                               "v_des_min": 0.4, "v_des_max": 2.6}})
    return path


def test_command_policy_file_round_trips_and_uses_the_command(command_file):
    controller = load_policy(command_file)
    assert controller.takes_command and controller.metadata["obs_names"][-1] == "cmd.v_des"
    obs = np.zeros(34, dtype=np.float32)
    obs[-1] = 1.0
    controller.set_command(0.5)
    slow = controller.act(obs, 0.0)
    controller.set_command(2.5)
    fast = controller.act(obs, 0.0)
    assert not np.allclose(slow, fast)


@pytest.mark.parametrize("bad", [3.0, 0.1, float("nan"), float("inf")])
def test_command_outside_the_trained_range_is_refused(command_file, bad):
    controller = load_policy(command_file)
    with pytest.raises(ValueError, match="commanded speed"):
        controller.set_command(bad)
    assert controller.v_des == 2.0  # unchanged


def test_unknown_command_inputs_are_named(command_file, tmp_path):
    import json

    blob = torch.load(command_file, weights_only=True)
    meta = json.loads(blob["metadata"])
    blob["metadata"] = json.dumps({**meta, "commands": ["cmd.yaw_rate"]})
    path = tmp_path / "yaw.pt"
    torch.save(blob, path)
    with pytest.raises(PolicyFileError, match="yaw_rate"):
        read_policy(path)


def test_policy_node_takes_a_live_v_des_and_refuses_a_bad_one(command_file):
    import rclpy
    from rclpy.parameter import Parameter

    from stoch2_policy.policy_node import PolicyNode

    rclpy.init(args=["--ros-args", "-p", f"controller:={command_file}", "-p", "v_des:=1.0"])
    try:
        node = PolicyNode()
        assert node.controller.v_des == 1.0
        assert node.set_parameters([Parameter("v_des", value=1.8)])[0].successful
        assert node.controller.v_des == 1.8
        result = node.set_parameters([Parameter("v_des", value=9.0)])[0]
        assert not result.successful and "outside the range" in result.reason
        assert node.controller.v_des == 1.8
        assert not node.set_parameters([Parameter("spine_mode", value="rigid")])[0].successful
        node.destroy_node()
    finally:
        rclpy.shutdown()
