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
    ctrl = StandFirst(inner, 0.03)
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
    assert "standing 0.03 s first" in ctrl.name


def test_the_standing_pose_is_the_bounds_stance_under_the_sweeps_centre():
    gait = ScriptedBound().gait
    assert STAND_ACTION == (gait.stance_r_m, gait.alpha_offset_rad, gait.stance_r_m,
                            gait.alpha_offset_rad, 0.0)


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf, True, "1"])
def test_a_bad_stand_time_is_refused_naming_it(bad):
    with pytest.raises(ValueError, match="stand_s must be a finite number >= 0"):
        StandFirst(ScriptedBound(), bad)


def test_make_controller_wraps_only_when_asked():
    assert isinstance(make_controller("scripted"), ScriptedBound)
    assert isinstance(make_controller("scripted", stand_s=0.5), StandFirst)


def test_a_bad_stand_on_the_command_line_is_a_clear_error_and_writes_nothing(tmp_path, capsys):
    base = ["--controllers", "scripted", "--speeds", "1.0", "--seconds", "1", "--trials", "1",
            "--workers", "1", "--out", str(tmp_path)]
    assert main([*base, "--stand", "-1"]) == 2
    assert "stand_s must be a finite number >= 0" in capsys.readouterr().err
    assert main([*base, "--stand", "0.5", "--profile", "0:1.0"]) == 2
    assert "not with --profile" in capsys.readouterr().err
    assert not (tmp_path / "endurance.json").exists()


def test_a_standing_start_runs_through_the_graph_as_in_process(tmp_path):
    """A learned rhythm with the lateral stabiliser, 0.3 s standing first: the policy node's
    stand_s parameter hands over on the step the in-process run does."""
    from test_endurance import _with_lateral_stabiliser

    policy = _with_lateral_stabiliser("spine_rhythm", tmp_path / "lateral.pt")
    common = ["--controllers", policy, "--speeds", "2.0", "--seconds", "1.0",
              "--trials", "1", "--workers", "1"]
    assert main([*common, "--stand", "0.3", "--out", str(tmp_path / "ip")]) == 0
    assert main([*common, "--stand", "0.3", "--graph", "--out", str(tmp_path / "g")]) == 0
    assert main([*common, "--out", str(tmp_path / "at_once")]) == 0
    ip, = json.loads((tmp_path / "ip" / "endurance.json").read_text())
    graph, = json.loads((tmp_path / "g" / "endurance.json").read_text())
    at_once, = json.loads((tmp_path / "at_once" / "endurance.json").read_text())
    assert ip["stand_s"] == graph["stand_s"] == 0.3 and "stand_s" not in at_once
    assert graph["fell"] == ip["fell"] and graph["seconds_run"] == ip["seconds_run"]
    for key in ("mean_speed_mps", "yaw_drift_deg"):
        assert abs(graph[key] - ip[key]) < 1e-6, key
    assert abs(ip["mean_speed_mps"] - at_once["mean_speed_mps"]) > 1e-3  # it did stand
    assert "standing 0.3 s first" in (tmp_path / "g" / "endurance.md").read_text()
