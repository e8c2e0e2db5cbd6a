"""The policy's steering output: added to the heading law by hand, its layout in the prior,
the env, policy files, warm starts and schedules, and the heading term of the reward."""

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from stoch2_policy import action as A
from stoch2_policy import observation as O
from stoch2_policy.env import EnvConfig, Stoch2BoundEnv, reward_terms
from stoch2_policy.gait import BoundGait
from stoch2_policy.lateral import STEER_NAMES, LateralConfig, LateralStabilizer
from stoch2_policy.prior import RHYTHM_NAMES, Prior

LAW = LateralConfig(kp_yaw=0.5, kd_yaw_s=0.0, max_steer=0.3, control_dt_s=0.01)
STEER = replace(LAW, steer_residual=0.2)
DT = 0.01


def quat(yaw: float) -> np.ndarray:
    """(x, y, z, w) of a pure yaw."""
    return np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])


def test_the_steering_output_adds_to_the_law_and_clips_at_the_wider_limit():
    lat = LateralStabilizer(STEER)
    assert lat.offsets(quat(0.0), 0.5)[1] == pytest.approx(0.2 * 0.5)  # law 0 + 0.1
    assert lat.offsets(quat(0.1), -1.0)[1] == pytest.approx(0.5 * 0.1 - 0.2)
    assert lat.offsets(quat(0.1), 3.0)[1] == pytest.approx(0.05 + 0.2)  # u clipped to 1
    # the law saturates at 0.3 (error 1 rad), the output takes it on to 0.3 + 0.2
    assert lat.offsets(quat(1.0), 1.0)[1] == pytest.approx(0.5)
    assert lat.offsets(quat(-1.0), -1.0)[1] == pytest.approx(-0.5)
    with pytest.raises(ValueError, match="steering output must be finite"):
        lat.offsets(quat(0.0), float("nan"))


def test_without_a_steering_output_the_law_is_unchanged_to_the_bit():
    rng = np.random.default_rng(3)
    yaws = np.cumsum(rng.normal(0, 0.05, 50))
    plain, ignores, steer = (LateralStabilizer(LAW), LateralStabilizer(LAW),
                             LateralStabilizer(STEER))
    for yaw in yaws:
        q = quat(yaw)
        law = plain.offsets(q)
        assert ignores.offsets(q, 0.9) == law  # a config without the output ignores it
        assert steer.offsets(q, 0.0) == law  # u = 0: the law's output, to the bit


def test_a_steering_output_needs_a_heading_law_and_a_size_of_zero_or_more():
    with pytest.raises(ValueError, match="steer_residual is 0.2 without a heading law"):
        LateralConfig(kp_roll_m_per_rad=0.05, steer_residual=0.2)
    with pytest.raises(ValueError, match="steer_residual must be > 0"):
        replace(LAW, steer_residual=-0.1)
    with pytest.raises(ValueError, match="lateral_steer_residual|steer_residual"):
        Stoch2BoundEnv(prior="rhythm", lateral_steer_residual=0.2)  # no heading law


def test_the_prior_puts_the_steering_output_last_and_the_ik_takes_its_steer():
    prior = Prior("rhythm", 0.5, BoundGait(), lateral=STEER)
    assert prior.output_names == A.ACTION_NAMES + RHYTHM_NAMES + STEER_NAMES
    assert prior.output_dim == 8
    low, high = prior.output_range()
    assert (low[-1], high[-1]) == (-0.2, 0.2)
    plain = Prior("rhythm", 0.5, BoundGait(), lateral=LAW)
    obs = np.zeros(34)
    obs[30:34] = quat(0.0)
    out = np.array([0.1, -0.2, 0.0, 0.3, 0.1, 0.2, -0.1])
    steered = prior.action(np.append(out, 0.75), 0.0, obs)
    unsteered = plain.action(out, 0.0, obs)
    assert steered[:6].tolist() == unsteered[:6].tolist()  # the law's steer is 0 here
    assert steered[6] == pytest.approx(0.2 * 0.75) and unsteered[6] == 0.0
    scripted = Prior("scripted", 0.5, BoundGait(), lateral=STEER)
    assert scripted.output_dim == 6
    assert scripted.action(np.append(out[:5], 0.0), 0.0, obs).tolist() == Prior(
        "scripted", 0.5, BoundGait(), lateral=LAW).action(out[:5], 0.0, obs).tolist()
    with pytest.raises(ValueError, match="expected 8 values"):
        prior.action(out, 0.0, obs)


def test_the_env_takes_the_output_and_the_heading_term_is_capped():
    config = EnvConfig(prior="rhythm", lateral_kp_yaw=0.6, lateral_steer_residual=0.3,
                       w_heading=2.0, heading_cap_rad=0.5)
    assert config.action_names[-1] == STEER_NAMES[0] and config.action_dim == 8
    assert config.action_names == config.make_prior().output_names
    terms = reward_terms(1.0, 0.0, config, 1.0, heading_rad=0.2)
    assert terms["heading"] == pytest.approx(-2.0 * 0.04)
    assert reward_terms(1.0, 0.0, config, 1.0, heading_rad=-2.0)["heading"] == pytest.approx(
        -2.0 * 0.25)  # capped at 0.5 rad
    assert "heading" not in reward_terms(1.0, 0.0, EnvConfig(), 1.0, heading_rad=0.2)
    with pytest.raises(ValueError, match="w_heading must be a finite number >= 0"):
        EnvConfig(w_heading=-1.0)
    env = Stoch2BoundEnv(**{**config.__dict__})
    assert env.action_space.shape == (8,)
    env.reset(seed=2)
    headings = []
    for _ in range(40):
        _, _, term, _, info = env.step(np.zeros(8, dtype=np.float32))
        headings.append(info["reward/heading"])
        assert not term
    assert all(h <= 0.0 for h in headings) and min(headings) < 0.0  # the body turns a little
    env.close()


def _steer_file(tmp_path):
    """A released rhythm policy exported again as a steering one (zero steering weights)."""
    from stoch2_policy.controllers import policy_path
    from stoch2_policy.policy_file import export_policy, load_policy, warm_start
    from stoch2_policy.ppo import ActorCritic

    source = policy_path("rigid_lateral_v1.5")  # a released rhythm policy without the output
    meta = dict(load_policy(source).metadata)
    env = EnvConfig(**{**meta["env_config"], "lateral_steer_residual": 0.3, "w_heading": 2.0})
    model = ActorCritic(env.obs_dim, env.action_dim)
    warm_start(model, source, None, env.obs_names, env.action_names)
    provenance = {k: v for k, v in meta.items() if k not in (
        "obs_dim", "obs_names", "obs_scales", "commands", "action_dim", "action_names",
        "action_low", "action_high", "joint_order", "hidden", "generator", "lateral",
        "prior", "residual_scale", "gait", "rates", "format")}
    path = tmp_path / "steer_v1.5.pt"
    export_policy(model, path, {**provenance, "env_config": env.__dict__})
    return source, path


def test_a_warm_start_adds_the_steering_output_through_zero_weights(tmp_path):
    from stoch2_policy.policy_file import PolicyFileError, load_policy, warm_start
    from stoch2_policy.ppo import ActorCritic

    source, path = _steer_file(tmp_path)
    old, new = load_policy(source), load_policy(path)
    assert new.metadata["action_names"][-1] == STEER_NAMES[0]
    assert new.metadata["lateral"]["steer_residual"] == 0.3 and new.prior.steers
    x = torch.as_tensor(np.random.default_rng(0).normal(size=old.metadata["obs_dim"]),
                        dtype=torch.float32)
    with torch.no_grad():
        a, b = old.actor(x).numpy(), new.actor(x).numpy()
    # (a last layer of 8 rows may round a float32 output one ulp apart from one of 7)
    assert b[:-1] == pytest.approx(a, abs=1e-6) and b[-1] == 0.0
    obs = np.zeros(34)
    obs[30:34] = quat(0.05)
    old.reset(), new.reset()
    for k in range(5):  # the same joint targets: the policy steers by the law alone
        obs[30:34] = quat(0.05 + 0.01 * k)
        assert new.act(obs, k * DT) == pytest.approx(old.act(obs, k * DT), abs=1e-6)
    n_in, n_out = old.metadata["obs_dim"], old.metadata["action_dim"]
    with pytest.raises(PolicyFileError, match="only add the steering output"):
        warm_start(ActorCritic(n_in, n_out + 1), source, None, None,
                   tuple(old.metadata["action_names"]) + ("lateral.something",))
    with pytest.raises(PolicyFileError, match="hidden layers .* differ"):
        warm_start(ActorCritic(n_in, n_out, hidden=(256, 64)), source, None)


def test_a_schedule_mixes_a_steering_entry_with_entries_that_have_none(tmp_path):
    from stoch2_policy.policy_file import load_policy
    from stoch2_policy.schedule import ScheduleError, read_schedule, write_schedule

    _, path = _steer_file(tmp_path)
    V2 = Path(__file__).parents[1] / "docs/study/policies/rigid_speeds_v2_stop15/v2.pt"
    mixed = read_schedule(write_schedule(tmp_path / "mixed.schedule.json", {
        1.5: str(path), 2.0: str(V2)}, blend_s=0.0))
    assert mixed.prior.steers and mixed.prior.lateral.config.steer_residual == 0.3
    for v, alone in ((2.0, load_policy(V2)),
                     (1.5, load_policy(path))):
        mixed.reset(), alone.reset()
        mixed.set_command(v)
        obs = np.zeros(34)
        for k in range(5):  # each entry acts as it does alone, steering output or not
            obs[30:34] = quat(-0.03 * k)
            assert mixed.act(obs, k * DT).tolist() == alone.act(obs, k * DT).tolist()
    other = tmp_path / "other"
    other.mkdir()
    _, path2 = _steer_file(other)
    blob = torch.load(path2, weights_only=True)

    meta = json.loads(blob["metadata"])
    meta["lateral"]["steer_residual"] = 0.2
    meta["env_config"]["lateral_steer_residual"] = 0.2
    meta["action_low"][-1], meta["action_high"][-1] = -0.2, 0.2
    meta["v_des"] = meta["env_config"]["v_des"] = 1.0
    blob["metadata"] = json.dumps(meta)
    torch.save(blob, path2)
    with pytest.raises(ScheduleError, match="differ in lateral.steer_residual: 0.3 against 0.2"):
        read_schedule(write_schedule(tmp_path / "bad.schedule.json",
                                     {1.0: str(path2), 1.5: str(path)}))


def test_observation_layout_is_unchanged_by_the_steering_output():
    a = EnvConfig(prior="rhythm", lateral_kp_yaw=0.6)
    b = replace(a, lateral_steer_residual=0.3)
    assert a.obs_names == b.obs_names and len(O.OBS_NAMES) == 34


def test_a_steering_run_warm_starts_from_an_entry_trains_and_exports(tmp_path):
    from stoch2_policy.controllers import policy_path
    from stoch2_policy.policy_file import load_policy
    from stoch2_policy.ppo import PPOConfig
    from stoch2_policy.runner import train
    from stoch2_policy.train_config import TrainConfig, apply_settings

    source = policy_path("rigid_lateral_v1.5")  # a released rhythm policy without the output
    env = load_policy(source).metadata["env_config"]
    cfg = TrainConfig(steps=256, envs=1, eval_every=0, seed=7,
                      ppo=PPOConfig(steps_per_env=128, epochs=1, minibatches=2))
    settings = {k: env[k] for k in ("prior", "spine", "v_des", "lateral_kp_roll",
                                    "lateral_kd_roll", "lateral_kp_yaw", "lateral_kd_yaw")}
    train(apply_settings(cfg, {**settings, "lateral_steer_residual": 0.3, "w_heading": 2.0,
                               "init_from": str(source)}), tmp_path)
    policy = load_policy(tmp_path / "policy.pt")
    assert policy.prior.steers and policy.metadata["action_dim"] == 8
    assert policy.metadata["env_config"]["w_heading"] == 2.0
    obs = np.zeros(34)
    obs[30:34] = quat(0.1)
    assert np.all(np.isfinite(policy.act(obs, 0.0)))
