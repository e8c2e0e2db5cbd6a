"""The env, the reward, GAE against hand-worked numbers, and a smoke training run."""

import math

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

import stoch2_policy  # noqa: F401  (registers Stoch2Bound-v0)
from stoch2_policy.env import EnvConfig, Stoch2BoundEnv, reward_terms
from stoch2_policy.ppo import PPOConfig, compute_gae
from stoch2_policy.runner import load_checkpoint, train
from stoch2_policy.train_config import TrainConfig, apply_settings


def _gae(terminated, ended):
    # rewards 1, 2, 3; V = 0.5, 1.0, 1.5; V(next) = 1.0, 1.5, 2.0; gamma 0.9, lambda 0.8
    r = np.array([[1.0], [2.0], [3.0]])
    v = np.array([[0.5], [1.0], [1.5]])
    nv = np.array([[1.0], [1.5], [2.0]])
    adv, ret = compute_gae(r, v, nv, np.array(terminated, float)[:, None],
                           np.array(ended, float)[:, None], 0.9, 0.8)
    return adv[:, 0], ret[:, 0]


def test_gae_three_steps_by_hand():
    adv, ret = _gae([0, 0, 0], [0, 0, 0])
    # delta = 1 + .9*1.0 - .5 = 1.4;  2 + .9*1.5 - 1 = 2.35;  3 + .9*2 - 1.5 = 3.3
    # A2 = 3.3;  A1 = 2.35 + .72*3.3 = 4.726;  A0 = 1.4 + .72*4.726 = 4.80272
    assert adv == pytest.approx([4.80272, 4.726, 3.3])
    assert ret == pytest.approx(adv + [0.5, 1.0, 1.5])


def test_gae_terminal_step_cuts_the_bootstrap():
    adv, _ = _gae([0, 1, 0], [0, 1, 0])
    # delta1 = 2 - 1.0 = 1.0 (no V(next)); A1 = 1.0; A0 = 1.4 + .72*1.0 = 2.12
    assert adv == pytest.approx([2.12, 1.0, 3.3])


def test_gae_truncation_bootstraps_but_does_not_flow_across_episodes():
    adv, _ = _gae([0, 0, 0], [0, 1, 0])
    # delta1 keeps .9*V(final state) = 2.35; A1 = 2.35; A0 = 1.4 + .72*2.35 = 3.092
    assert adv == pytest.approx([3.092, 2.35, 3.3])


def test_reward_terms_by_hand():
    terms = reward_terms(1.5, 2.0, EnvConfig(v_des=2.0, sigma=1.0))
    # N(2, 1) at 1.5 times sigma sqrt(2 pi) = exp(-0.25 / 2) = 0.8824969
    assert terms["velocity"] == pytest.approx(math.exp(-0.125))
    assert terms["energy"] == pytest.approx(-0.02 * 2.0)
    assert "pitch" not in terms  # the study's reward: no pitch term unless asked
    shaped = reward_terms(1.5, 2.0, EnvConfig(v_des=2.0, sigma=1.0, w_pitch=0.5), pitch_rad=-0.2)
    assert shaped["pitch"] == pytest.approx(-0.5 * 0.04)
    assert shaped["velocity"] == terms["velocity"] and shaped["energy"] == terms["energy"]


def test_env_passes_gymnasium_checker_and_is_registered():
    env = Stoch2BoundEnv()
    check_env(env, skip_render_check=True)
    env.close()
    made = gym.make("Stoch2Bound-v0", v_des=1.5, spine="rigid")
    assert made.unwrapped.config.v_des == 1.5 and made.unwrapped.config.spine == "rigid"
    obs, _ = made.reset(seed=0)
    assert obs.shape == (34,) and np.all(np.isfinite(obs))
    obs, reward, term, trunc, info = made.step(made.action_space.sample())
    assert set(info) >= {"reward/velocity", "reward/energy", "speed_mps"}
    assert reward == pytest.approx(info["reward/velocity"] + info["reward/energy"])
    made.close()


def _steps_to_termination(env, limit=300):
    env.reset(seed=0)
    for k in range(limit):
        _, _, term, _, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        if term:
            return k + 1, info
    return limit, info


def test_termination_margin_ends_episodes_before_a_fall_but_checks_count_real_falls():
    from stoch2_policy.workers import RolloutRunner
    from stoch2_sim import robot as R

    default = EnvConfig()
    assert default.margin_rad is None  # the defaults are the robot's own fall criterion
    assert math.radians(default.terminate_pitch_deg) == pytest.approx(R.FALL_PITCH_RAD)
    assert math.radians(default.terminate_roll_deg) == pytest.approx(R.FALL_ROLL_RAD)
    steps, info = _steps_to_termination(Stoch2BoundEnv())
    assert steps == 300 and not info["fell"]  # the scripted bound stands for 3 s
    tight = EnvConfig(terminate_pitch_deg=1.0)  # the bound pitches more than 1 deg
    steps, info = _steps_to_termination(Stoch2BoundEnv(terminate_pitch_deg=1.0))
    assert steps < 300 and info["fell"] is False  # ended by the margin, not by a fall
    runner = RolloutRunner(tight, seed=0)
    result = runner.check(_zero_actor(tight), 2.0, 2.0)
    assert result["fell"] is False and result["steps"] == 200  # checks use the robot's
    runner.close()


def test_termination_margin_outside_the_fall_criterion_names_the_setting():
    for name, value in (("terminate_pitch_deg", 40.0), ("terminate_roll_deg", 0.0),
                        ("terminate_pitch_deg", float("nan"))):
        with pytest.raises(ValueError, match=name):
            EnvConfig(**{name: value})


def _zero_actor(config):
    from stoch2_policy.ppo import ActorCritic
    from stoch2_policy.workers import actor_weights

    model = ActorCritic(config.obs_dim, config.action_dim)
    with torch.no_grad():
        model.actor[-2].weight.zero_()
    return actor_weights(model)


def test_bad_prior_name_is_a_clear_error():
    with pytest.raises(ValueError, match="prior"):
        Stoch2BoundEnv(prior="magic")


def _tiny(tmp_path, **changes):
    cfg = TrainConfig(steps=256, envs=1, eval_every=1, check_seconds=1.0, seed=7,
                      ppo=PPOConfig(steps_per_env=128, epochs=1, minibatches=2))
    return apply_settings(cfg, changes)


def test_smoke_training_writes_a_loadable_policy_and_a_curve(tmp_path):
    from stoch2_policy.policy_file import load_policy

    provenance = train(_tiny(tmp_path), tmp_path)
    assert provenance["env_steps"] == 256 and provenance["seed"] == 7
    for name in ("policy.pt", "checkpoint.pt", "curve.csv", "curve.png", "provenance.json"):
        assert (tmp_path / name).is_file(), name
    rows = (tmp_path / "curve.csv").read_text().strip().splitlines()
    assert len(rows) == 3  # header + two updates
    controller = load_policy(tmp_path / "policy.pt")
    action = controller.act(np.zeros(34, dtype=np.float32), 0.1)
    assert action.shape == (5,) and np.all(np.isfinite(action))


def test_check_seconds_sets_the_length_of_each_check_and_must_be_positive(tmp_path,
                                                                         monkeypatch):
    from stoch2_policy import workers
    from stoch2_policy.train_config import SettingError

    asked, check = [], workers.RolloutWorkers.check

    def spy(self, weights, seconds, commands):
        asked.append(seconds)
        return check(self, weights, seconds, commands)

    monkeypatch.setattr(workers.RolloutWorkers, "check", spy)
    train(_tiny(tmp_path, check_seconds=0.3, steps=128), tmp_path)
    assert asked == [0.3]
    assert TrainConfig().check_seconds == 5.0  # the checks of every run before the setting
    for bad in (0, -1, "nan"):
        with pytest.raises(SettingError, match="setting 'check_seconds'"):
            _tiny(tmp_path, check_seconds=bad)


def test_smoke_training_with_a_learned_rhythm_exports_its_layout(tmp_path):
    from stoch2_policy.policy_file import load_policy

    provenance = train(_tiny(tmp_path, prior="rhythm", envs=2), tmp_path)
    assert provenance["env_steps"] == 256 and provenance["prior"] == "rhythm"
    controller = load_policy(tmp_path / "policy.pt")
    assert controller.metadata["obs_dim"] == 36 and controller.metadata["action_dim"] == 7
    with (tmp_path / "curve.csv").open() as f:
        import csv

        rows = list(csv.DictReader(f))  # one update of 2 workers x 128 steps, checked
    assert len(rows) == 1 and all(r["eval_fell"] in ("0", "1") and r["eval_speed_mps"]
                                  for r in rows)


def test_resume_from_another_configuration_names_file_and_setting(tmp_path):
    train(_tiny(tmp_path), tmp_path)
    from stoch2_policy.ppo import PPO, ActorCritic

    other = _tiny(tmp_path, spine="rigid")
    ppo = PPO(ActorCritic(34, 5), other.ppo)
    with pytest.raises(ValueError, match=r"checkpoint.pt.*env.spine='active'"):
        load_checkpoint(tmp_path / "checkpoint.pt", other, ppo)


def test_corrupt_checkpoint_names_the_file(tmp_path):
    from stoch2_policy.ppo import PPO, ActorCritic

    bad = tmp_path / "checkpoint.pt"
    bad.write_bytes(b"\x00not a checkpoint" * 64)
    config = _tiny(tmp_path)
    with pytest.raises(ValueError, match=r"checkpoint.pt: cannot be read"):
        load_checkpoint(bad, config, PPO(ActorCritic(34, 5), config.ppo))


def test_speed_conditioned_warm_start_trains_exports_and_resumes(tmp_path, monkeypatch):
    import json

    from stoch2_policy.policy_file import load_policy

    # the rigid policy does not fall in its checks (the spine one may, and then has no best)
    config = _tiny(tmp_path, spine="rigid", speed_command=True, sigma=0.5, init_from="rigid",
                   critic_warmup=1, eval_every=2)
    start = load_policy(_released("rigid"))
    provenance = train(config, tmp_path)
    assert provenance["init_from"]["policy"] == "rigid"
    assert provenance["init_from"]["env_steps"] == start.metadata["env_steps"]
    controller = load_policy(tmp_path / "policy.pt")
    assert controller.takes_command and controller.metadata["obs_dim"] == 35
    controller.set_command(1.0)
    assert np.all(np.isfinite(controller.act(np.zeros(34, dtype=np.float32), 0.1)))
    rows = (tmp_path / "curve.csv").read_text().strip().splitlines()
    assert "0.5:" in rows[2] and "1.5:" in rows[2]  # the tracking check at three commands
    best = load_policy(tmp_path / "policy_best.pt").metadata["selected"]
    import csv

    with (tmp_path / "curve.csv").open() as f:
        second = list(csv.DictReader(f))[1]
    assert best["update"] == 2 and best["eval_speeds"] == second["eval_speeds"]
    assert second["eval_fell"] == "0"
    resumed = train(apply_settings(config, {"steps": 512}), tmp_path, resume=True)
    assert resumed["env_steps"] == 512
    assert json.loads((tmp_path / "provenance.json").read_text())["init_from"]["policy"] == "rigid"
    with (tmp_path / "curve.csv").open() as f:
        checked = [r for r in csv.DictReader(f) if r["eval_speeds"]]
    assert [r["update"] for r in checked] == ["2", "4"]
    best_update = int(min(checked, key=lambda r: float(r["eval_track_error_mps"]))["update"])

    from stoch2_policy import release

    monkeypatch.setattr(release, "policy_path", lambda name: tmp_path / "released" / f"{name}.pt")
    written = release.release(tmp_path, "spine_cmd", best=True)
    provenance = json.loads(written[-1].read_text())
    assert provenance["selected"]["update"] == best_update
    assert provenance["run"]["env_steps"] == 512
    assert load_policy(written[0]).takes_command


def _released(name):
    from stoch2_policy.controllers import policy_path

    return policy_path(name)


def test_pick_policy_validates_the_checks_and_writes_policy_best(tmp_path):
    from stoch2_policy.pick import PickConfig, pick
    from stoch2_policy.policy_file import load_policy

    config = _tiny(tmp_path, speed_command=True, init_from="spine", critic_warmup=1,
                   steps=512, eval_every=2)
    train(config, tmp_path)
    assert sorted(p.name for p in (tmp_path / "checks").iterdir()) == ["u2.pt", "u4.pt"]
    logged = []
    selected = pick(tmp_path, PickConfig(candidates=2, speeds=(1.0,), seeds=(100,),
                                         seconds=0.3, workers=1), log=logged.append)
    assert set(selected["validation"]) <= {2, 4} and len(logged) == len(selected["validation"])
    assert selected["update"] == min(selected["validation"],
                                     key=lambda u: selected["validation"][u]["score"])
    meta = load_policy(tmp_path / "policy_best.pt").metadata
    assert meta["selected"]["update"] == selected["update"]
    assert meta["env_steps"] == 256 * selected["update"] // 2


class _FakeChecks:
    """workers.check's results, made up: (speed, fell, yaw drift [deg]) per run."""

    def __init__(self, runs):
        self.runs = runs

    def check(self, weights, seconds, speeds, seeds):
        return [{"v_des": 1.0, "speed_mps": v, "fell": f, "yaw_drift_deg": d}
                for v, f, d in self.runs]


def test_pick_scores_runs_off_their_heading_when_asked(monkeypatch):
    from stoch2_policy import pick as P

    monkeypatch.setattr(P, "actor_weights", lambda model: None)
    runs = _FakeChecks([(0.9, False, 3.0), (1.2, True, -25.0), (1.0, False, 10.5)])
    plain = P.validate(None, runs, P.PickConfig())
    # mean |speed - 1| = (0.1 + 0.2 + 0) / 3; one fall at 1 m/s; the heading not scored
    assert plain["score"] == pytest.approx(0.1 + 1.0)
    assert plain["runs_off_heading"] == 2 and plain["max_abs_yaw_drift_deg"] == 25.0
    scored = P.validate(None, runs, P.PickConfig(heading_penalty=0.5))
    assert scored["score"] == pytest.approx(0.1 + 1.0 + 2 * 0.5)  # 25 and 10.5 deg are off
    loose = P.validate(None, runs, P.PickConfig(heading_penalty=0.5, heading_limit_deg=30.0))
    assert loose["score"] == pytest.approx(0.1 + 1.0) and loose["runs_off_heading"] == 0


def test_pick_settings_out_of_range_name_the_setting():
    from stoch2_policy.pick import PickConfig

    for name, value in (("heading_penalty", -1.0), ("heading_limit_deg", float("nan")),
                        ("fall_penalty", -0.1)):
        with pytest.raises(ValueError, match=name):
            PickConfig(**{name: value})


def test_a_check_reports_its_heading_drift_unwrapped(monkeypatch):
    from stoch2_policy import env as E
    from stoch2_policy.workers import RolloutRunner

    headings = iter(np.radians([170.0, -170.0, -150.0] + [-150.0] * 100))  # across +-180
    monkeypatch.setattr(E.Stoch2BoundEnv, "heading_rad", lambda self: next(headings))
    config = EnvConfig()
    runner = RolloutRunner(config, seed=0)
    result = runner.check(_zero_actor(config), 0.03, 1.0)
    assert result["steps"] == 3
    assert result["yaw_drift_deg"] == pytest.approx(210.0)  # 170, +20, +20: not -150
    runner.close()


def test_pick_policy_without_a_clean_check_is_a_clear_error(tmp_path):
    from stoch2_policy.pick import PickConfig, pick

    (tmp_path / "checks").mkdir()
    (tmp_path / "provenance.json").write_text("{}")
    (tmp_path / "curve.csv").write_text("update,eval_speeds,eval_track_error_mps\n"
                                        "2,0.5:0.000;1.5:1.2,0.5\n")
    (tmp_path / "checks" / "u2.pt").write_bytes(b"")
    with pytest.raises(ValueError, match="no periodic check without a fall"):
        pick(tmp_path, PickConfig())


def test_provenance_names_a_parent_file_inside_the_clone_by_its_relative_path(tmp_path,
                                                                             monkeypatch):
    from stoch2_policy.runner import portable_path

    monkeypatch.chdir(tmp_path)
    inside = tmp_path / "docs" / "a.pt"
    assert portable_path(str(inside)) == "docs/a.pt"
    assert portable_path("/elsewhere/b.pt") == "/elsewhere/b.pt"  # outside: as given
    assert portable_path("spine") == "spine" and portable_path("") == ""
    parent = tmp_path / "parent.pt"
    parent.write_bytes(_released("rigid").read_bytes())
    provenance = train(_tiny(tmp_path / "run", spine="rigid", init_from=str(parent),
                             critic_warmup=1, eval_every=0), tmp_path / "run")
    assert provenance["init_from"]["policy"] == "parent.pt"
    assert provenance["train_config"]["init_from"] == "parent.pt"
