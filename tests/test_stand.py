"""A standing start: StandFirst holds the standing pose, then hands over to its controller."""

import json
import math

import numpy as np
import pytest

from stoch2_analysis.endurance import main
from stoch2_policy.controllers import STAND_ACTION, ScriptedBound, StandFirst, make_controller


class _Inner:
    name = "inner"
    metadata = {"spine": "rigid"}

    def __init__(self):
        self.calls, self.resets, self.commands = [], 0, []

    def reset(self):
        self.resets += 1

    def act(self, observation, time_s):
        self.calls.append(time_s)
        return np.full(5, 7.0)

    def set_command(self, v_des):
        self.commands.append(v_des)


def test_stand_first_stands_until_its_time_then_starts_the_inner_clock_at_zero():
    inner = _Inner()
    ctrl = StandFirst(inner, 0.03, blend_s=0.0)
    ctrl.reset()
    obs = np.zeros(34)
    # steps at 0.00, 0.01, 0.02 s stand; the step at 0.03 s (float sum: 0.030000000000000002
    # or 0.029999999999999999) is the inner controller's first, at its own time 0
    for k in range(3):
        assert list(ctrl.act(obs, k * 0.01)) == list(STAND_ACTION)
    assert inner.calls == []
    assert list(ctrl.act(obs, 0.01 + 0.01 + 0.01)) == [7.0] * 5
    assert inner.calls[0] == pytest.approx(0.0, abs=1e-12)
    assert ctrl.act(obs, 0.05)[0] == 7.0 and inner.calls[1] == pytest.approx(0.02)
    ctrl.set_command(1.5)
    assert inner.commands == [1.5] and inner.resets == 1
    assert ctrl.metadata == {"spine": "rigid"}  # everything else is the inner controller's
    assert "standing 0.03 s first, 0 s crossfade" in ctrl.name


def test_the_standing_pose_is_the_bounds_stance_under_the_sweeps_centre():
    gait = ScriptedBound().gait
    assert STAND_ACTION == (gait.stance_r_m, gait.alpha_offset_rad, gait.stance_r_m,
                            gait.alpha_offset_rad, 0.0)


def test_after_the_handover_the_action_crossfades_from_the_stand_over_blend_s():
    class Wide(_Inner):
        def act(self, observation, time_s):
            super().act(observation, time_s)
            return np.array([7.0] * 5 + [1.0, 2.0])  # the 5-D action and two offsets

    stand = np.array(STAND_ACTION)
    ctrl = StandFirst(Wide(), 0.02, blend_s=0.04)
    obs = np.zeros(34)
    assert np.allclose(ctrl.act(obs, 0.01), stand)  # standing: the inner is not asked
    for t, w in ((0.02, 0.0), (0.03, 0.25), (0.05, 0.75), (0.06, 1.0), (0.2, 1.0)):
        out = ctrl.act(obs, t)
        assert np.allclose(out[:5], (1 - w) * stand + w * 7.0), t
        assert list(out[5:]) == [1.0, 2.0]  # the offsets pass unblended
    assert len(ctrl.inner.calls) == 5  # the inner ran from the handover on


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf, True, "1"])
def test_a_bad_stand_time_is_refused_naming_it(bad):
    with pytest.raises(ValueError, match="stand_s must be a finite number >= 0"):
        StandFirst(ScriptedBound(), bad)
    with pytest.raises(ValueError, match="blend_s must be a finite number >= 0"):
        StandFirst(ScriptedBound(), 0.5, bad)


def test_make_controller_wraps_only_when_asked():
    assert isinstance(make_controller("scripted"), ScriptedBound)
    assert isinstance(make_controller("scripted", stand_s=0.5), StandFirst)


def test_a_bad_stand_on_the_command_line_is_a_clear_error_and_writes_nothing(tmp_path, capsys):
    base = ["--controllers", "scripted", "--speeds", "1.0", "--seconds", "1", "--trials", "1",
            "--workers", "1", "--out", str(tmp_path)]
    assert main([*base, "--stand", "-1"]) == 2
    assert "stand_s must be a finite number >= 0" in capsys.readouterr().err
    assert main([*base, "--stand", "0.5", "--stand-blend", "nan"]) == 2
    assert "stand_blend_s must be a finite number >= 0" in capsys.readouterr().err
    assert main([*base, "--stand", "0.5", "--profile", "0:1.0"]) == 2
    assert "not with --profile" in capsys.readouterr().err
    assert not (tmp_path / "endurance.json").exists()


def test_a_standing_start_runs_through_the_graph_as_in_process(tmp_path):
    """A learned rhythm with the lateral stabiliser, 0.3 s standing first and a 0.5 s
    crossfade: the policy node's stand_s and stand_blend_s hand over and blend on the steps
    the in-process run does."""
    from test_endurance import _with_lateral_stabiliser

    policy = _with_lateral_stabiliser("spine_rhythm", tmp_path / "lateral.pt")
    common = ["--controllers", policy, "--speeds", "2.0", "--seconds", "1.0",
              "--trials", "1", "--workers", "1"]
    stand = ["--stand", "0.3", "--stand-blend", "0.5"]
    assert main([*common, *stand, "--out", str(tmp_path / "ip")]) == 0
    assert main([*common, *stand, "--graph", "--out", str(tmp_path / "g")]) == 0
    assert main([*common, "--out", str(tmp_path / "at_once")]) == 0
    ip, = json.loads((tmp_path / "ip" / "endurance.json").read_text())
    graph, = json.loads((tmp_path / "g" / "endurance.json").read_text())
    at_once, = json.loads((tmp_path / "at_once" / "endurance.json").read_text())
    assert ip["stand_s"] == graph["stand_s"] == 0.3 and "stand_s" not in at_once
    assert ip["stand_blend_s"] == graph["stand_blend_s"] == 0.5
    assert graph["fell"] == ip["fell"] and graph["seconds_run"] == ip["seconds_run"]
    for key in ("mean_speed_mps", "yaw_drift_deg"):
        assert abs(graph[key] - ip[key]) < 1e-6, key
    assert abs(ip["mean_speed_mps"] - at_once["mean_speed_mps"]) > 1e-3  # it did stand
    assert "standing 0.3 s first, 0.5 s crossfade" in (tmp_path / "g" / "endurance.md").read_text()


def test_an_env_episode_that_starts_standing_is_the_evaluation_with_stand_first():
    """stand_start_prob 1 with a fixed 0.3 s: the env stands 30 steps before its first
    observation, then its scripted prior (zero residual) starts its clock at 0, as
    StandFirst(ScriptedBound(), 0.3) does in run_trial; the joint paths agree."""
    from stoch2_analysis.evaluate import run_trial
    from stoch2_policy.env import Stoch2BoundEnv
    from stoch2_sim.simulator import SimConfig

    env = Stoch2BoundEnv(prior="scripted", start_noise_rad=0.0, stand_start_prob=1.0,
                         stand_start_min_s=0.3, stand_start_max_s=0.3)
    env.reset(seed=0)
    assert env._sim.state.time_s == pytest.approx(0.3) and env._steps == 0
    positions = [env._sim.state.position.copy()]
    for _ in range(50):
        env.step(np.zeros(5))
        positions.append(env._sim.state.position.copy())
    env.close()
    ref = run_trial(SimConfig(start_noise_rad=0.0), StandFirst(ScriptedBound(), 0.3, 0.0), 0.8)
    assert np.abs(np.array(positions) - ref.position[30:81]).max() < 1e-9


def test_without_standing_starts_the_env_draws_and_starts_as_before():
    from stoch2_policy.env import Stoch2BoundEnv

    runs = []
    for extra in ({}, {"stand_start_prob": 0.0, "stand_start_min_s": 0.5}):
        env = Stoch2BoundEnv(prior="scripted", **extra)
        obs, _ = env.reset(seed=3)
        runs.append((obs, env._sim.state.time_s, env.np_random.uniform()))
        env.close()
    assert np.array_equal(runs[0][0], runs[1][0]) and runs[0][1:] == runs[1][1:] \
        and runs[0][1] == 0.0


@pytest.mark.parametrize("bad, name", [({"stand_start_prob": 1.5}, "stand_start_prob"),
                                       ({"stand_start_prob": math.nan}, "stand_start_prob"),
                                       ({"stand_start_min_s": 2.0}, "stand_start_min_s"),
                                       ({"stand_start_max_s": -1.0}, "stand_start_min_s")])
def test_bad_standing_start_settings_are_refused_naming_them(bad, name):
    from stoch2_policy.env import EnvConfig

    with pytest.raises(ValueError, match=name):
        EnvConfig(**bad)
