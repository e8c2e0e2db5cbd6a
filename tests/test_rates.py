"""The body-rate inputs: the prior's rates by hand, the layouts, warm start, schedules."""

import math

import numpy as np
import pytest
import torch

from stoch2_policy import observation as O
from stoch2_policy.env import EnvConfig, Stoch2BoundEnv
from stoch2_policy.gait import BoundGait
from stoch2_policy.prior import Prior
from tests.test_lateral import quat

DT = 0.01


def _obs(roll=0.0, pitch=0.0, yaw=0.0) -> np.ndarray:
    obs = np.zeros(34, dtype=np.float32)
    obs[30:34] = quat(roll, pitch, yaw)
    return obs


def test_rates_are_angle_differences_over_a_period_zero_first_and_after_reset():
    prior = Prior("rhythm", 0.5, BoundGait(), rates=True)
    assert prior.rate_inputs and not Prior("rhythm", 0.5, BoundGait()).rate_inputs
    first = prior.observation(_obs(pitch=0.1))
    assert first.shape == (5,) and np.all(first[2:] == 0.0)  # phase, then zero rates
    second = prior.observation(_obs(roll=0.02, pitch=0.13, yaw=0.2))
    assert second[2:] == pytest.approx(np.array([0.02, 0.03, 0.2]) / (DT * O.RATE_SCALE),
                                       abs=1e-3)
    across = prior.observation(_obs(pitch=0.13, yaw=-math.pi + 0.05))  # yaw wraps across pi
    assert across[4] == pytest.approx(_wrapped(-math.pi + 0.05 - 0.2) / (DT * O.RATE_SCALE),
                                      abs=1e-3)
    prior.reset()
    assert np.all(prior.observation(_obs(pitch=0.5))[2:] == 0.0)
    with pytest.raises(ValueError, match="needs the observation"):
        prior.observation()
    assert Prior("scripted", 0.5, rates=True).observation(_obs()).shape == (3,)


def _wrapped(angle):
    return (angle + math.pi) % (2 * math.pi) - math.pi


def test_rates_are_recorded_and_old_files_have_none():
    meta = Prior("rhythm", 0.5, BoundGait(), rates=True).metadata()
    assert meta["rates"] is True and Prior.from_metadata(meta).rate_inputs
    assert "rates" not in Prior("rhythm", 0.5, BoundGait()).metadata()  # as every older file
    assert not Prior.from_metadata({k: v for k, v in meta.items() if k != "rates"}).rate_inputs
    with pytest.raises(ValueError, match="rates"):
        Prior.from_metadata({**meta, "rates": "yes"})


def test_the_rates_period_is_recorded_and_a_file_without_it_takes_the_rhythms():
    scripted = Prior("scripted", 0.5, rates=True, rates_dt_s=0.005)  # a 200 Hz controller
    meta = scripted.metadata()
    assert meta["rates_dt_s"] == 0.005 and Prior.from_metadata(meta).rates_dt_s == 0.005
    scripted.observation(_obs())
    assert scripted.observation(_obs(pitch=0.01))[1] == pytest.approx(
        0.01 / (0.005 * O.RATE_SCALE), abs=1e-3)
    rhythm = Prior("rhythm", 0.5, BoundGait(), rates=True).metadata()
    old = {k: v for k, v in rhythm.items() if k != "rates_dt_s"}  # the released entries
    assert Prior.from_metadata(old).rates_dt_s == rhythm["generator"]["control_dt_s"]
    assert "rates_dt_s" not in rhythm  # the generator's control_dt_s is the one copy
    with pytest.raises(ValueError, match="rates_dt_s is 0.005, but the prior steps every"):
        Prior.from_metadata({**rhythm, "rates_dt_s": 0.005})
    env = EnvConfig(prior="scripted", observe_rates=True).make_prior(0.02)
    assert env.metadata()["rates_dt_s"] == 0.02
    for bad in (0, -0.01, float("nan"), "0.01", True):
        with pytest.raises(ValueError, match="rates_dt_s"):
            Prior.from_metadata({**meta, "rates_dt_s": bad})


def test_env_layout_puts_rates_after_the_phase_and_before_the_command():
    config = EnvConfig(prior="rhythm", observe_rates=True, speed_command=True)
    names = config.obs_names
    assert names[34:] == O.PHASE_NAMES + O.RATE_NAMES + O.COMMAND_NAMES
    assert O.input_layout(True, True, True)[1][36:39] == (O.RATE_SCALE,) * 3
    env = Stoch2BoundEnv(prior="rhythm", observe_rates=True)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (39,) and np.all(obs[36:] == 0.0)
    rates = []
    for _ in range(30):
        obs, *_ = env.step(np.zeros(7, dtype=np.float32))
        rates.append(obs[36:])
    assert np.abs(np.array(rates)).max() > 0.01  # the bound pitches
    env.close()


def _train_tiny(tmp_path, **changes):
    from stoch2_policy.ppo import PPOConfig
    from stoch2_policy.runner import train
    from stoch2_policy.train_config import TrainConfig, apply_settings

    cfg = TrainConfig(steps=256, envs=1, eval_every=0, seed=7,
                      ppo=PPOConfig(steps_per_env=128, epochs=1, minibatches=2))
    return train(apply_settings(cfg, changes), tmp_path)


def test_warm_start_adds_the_rates_through_zero_weights(tmp_path):
    from stoch2_policy.controllers import policy_path
    from stoch2_policy.policy_file import PolicyFileError, load_policy, warm_start
    from stoch2_policy.ppo import ActorCritic

    source = policy_path("spine_lateral")  # a released rhythm policy without rates
    old = load_policy(source)
    config = EnvConfig(**{**old.metadata["env_config"], "observe_rates": True})
    model = ActorCritic(config.obs_dim, config.action_dim)
    warm_start(model, source, None, config.obs_names)
    x = np.random.default_rng(0).normal(size=config.obs_dim).astype(np.float32)
    with torch.no_grad():
        new_out = model.actor(model.normalizer(torch.as_tensor(x))).numpy()
        old_out = old.actor(torch.as_tensor(x[:36])).numpy()
    assert new_out == pytest.approx(old_out, abs=1e-6)  # the rates change nothing at first
    assert model.normalizer.mean[36:].tolist() == [0.0] * 3
    bad = ("x",) * config.obs_dim
    with pytest.raises(PolicyFileError, match="only add inputs after the file's own"):
        warm_start(ActorCritic(config.obs_dim, config.action_dim), source, None, bad)


def test_a_rates_policy_trains_exports_and_runs_alone_and_in_a_mixed_schedule(tmp_path):
    from stoch2_policy.controllers import policy_path
    from stoch2_policy.policy_file import load_policy
    from stoch2_policy.schedule import read_schedule, write_schedule

    source = load_policy(policy_path("spine_lateral"))
    env = source.metadata["env_config"]
    _train_tiny(tmp_path / "run", **{k: env[k] for k in ("prior", "lateral_kp_roll",
                                                       "lateral_kd_roll", "lateral_kp_yaw",
                                                       "lateral_kd_yaw", "v_des")},
                observe_rates=True, init_from="spine_lateral")
    rates = load_policy(tmp_path / "run" / "policy.pt")
    assert rates.metadata["obs_dim"] == 39 and rates.metadata["obs_names"][36:] == list(
        O.RATE_NAMES)
    path = write_schedule(tmp_path / "mixed.schedule.json",
                          {1.5: str(policy_path("spine_lateral_v1.5")),
                           2.0: str(tmp_path / "run" / "policy.pt")}, blend_s=0.0)
    schedule = read_schedule(path)
    assert schedule.prior.rate_inputs
    for v, alone in ((2.0, load_policy(tmp_path / "run" / "policy.pt")),
                     (1.5, load_policy(policy_path("spine_lateral_v1.5")))):
        schedule.reset(), alone.reset()
        schedule.set_command(v)
        for k in range(5):  # the same actions as the entry alone, rates or not
            obs = _obs(pitch=0.02 * k, roll=0.01 * k)
            assert schedule.act(obs, k * DT) == pytest.approx(alone.act(obs, k * DT))


def test_a_rhythm_and_a_stabiliser_on_two_control_periods_are_refused():
    from stoch2_policy.lateral import LateralConfig

    meta = Prior("rhythm", 0.5, BoundGait(), lateral=LateralConfig(kp_yaw=0.6)).metadata()
    assert meta["lateral"]["control_dt_s"] == meta["generator"]["control_dt_s"]
    assert Prior.from_metadata(meta).lateral is not None  # one period: loads
    bad = {**meta, "lateral": {**meta["lateral"], "control_dt_s": 0.005}}
    with pytest.raises(ValueError, match="lateral.control_dt_s is 0.005, but generator"):
        Prior.from_metadata(bad)
