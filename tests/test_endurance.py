"""The long-run check: its trial record and its table."""

import json

import pytest

from stoch2_analysis.endurance import fall_rate, fall_rate_table, main, table


def test_endurance_runs_and_tabulates(tmp_path, capsys):
    assert main(["--controllers", "scripted", "--speeds", "1.0", "--seconds", "1.0",
                 "--trials", "2", "--workers", "1", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "| scripted | 1 | 0/2 |" in printed and (tmp_path / "endurance.json").is_file()
    assert (tmp_path / "survival.png").is_file()
    assert main(["--controllers", "scripted", "--speeds", "1.0", "--seconds", "0.2",
                 "--trials", "2", "--first-seed", "200", "--workers", "1",
                 "--out", str(tmp_path / "held_out")]) == 0
    rows = json.loads((tmp_path / "held_out" / "endurance.json").read_text())
    assert [r["seed"] for r in rows] == [200, 201]  # held-out seeds, apart from 0-4


def test_a_bad_profile_or_a_command_a_controller_refuses_is_a_clear_error(tmp_path, capsys):
    base = ["--seconds", "1", "--trials", "1", "--workers", "1", "--out", str(tmp_path)]
    assert main(["--controllers", "scripted", "--profile", "1:0.5", *base]) == 2
    assert "times start at 0" in capsys.readouterr().err
    assert main(["--controllers", "spine_speeds", "--profile", "0:0.5,0.5:3.0", *base]) == 2
    assert "outside the range" in capsys.readouterr().err
    assert not (tmp_path / "profile.json").exists()  # nothing half-written


def test_table_counts_falls_and_the_first_fall():
    results = [{"controller": "c", "v_des": 1.0, "seed": s, "fell": fell, "seconds_run": t,
                "mean_speed_mps": 1.0, "yaw_drift_deg": y}
               for s, (fell, t, y) in enumerate([(True, 12.5, 10.0), (False, 60.0, -20.0),
                                                 (True, 7.0, 0.0)])]
    row = table(results, 60.0)[2]
    # 2 of 3 fell, the first at 7 s; yaw mean -3.3, std 12.5, largest |drift| 20
    assert row == "| c | 1 | 2/3 | 7.0 | 1.00 ± 0.00 | -3.3 ± 12.5 (20.0) | in-process |"


def _with_lateral_stabiliser(released: str, path):
    """A copy of a released policy file with the lateral stabiliser switched on."""
    import json

    import torch

    from stoch2_policy.controllers import policy_path

    blob = torch.load(policy_path(released), weights_only=True)
    meta = json.loads(blob["metadata"])
    meta["lateral"] = {"kp_roll_m_per_rad": 0.06, "kd_roll_m_s_per_rad": 0.005, "kp_yaw": 0.6,
                       "kd_yaw_s": 0.05, "max_dr_m": 0.02, "max_steer": 0.3,
                       "control_dt_s": 0.01}
    torch.save({**blob, "metadata": json.dumps(meta)}, path)
    return str(path)


def test_through_the_graph_a_learned_policy_gives_the_in_process_figures(tmp_path):
    """A learned rhythm with the lateral stabiliser: the graph run is the in-process run."""
    import json

    policy = _with_lateral_stabiliser("spine_rhythm", tmp_path / "lateral.pt")
    common = ["--controllers", policy, "--speeds", "2.0", "--seconds", "1.0",
              "--trials", "1", "--workers", "1"]
    assert main([*common, "--out", str(tmp_path / "ip")]) == 0
    assert main([*common, "--graph", "--out", str(tmp_path / "g")]) == 0
    ip, = json.loads((tmp_path / "ip" / "endurance.json").read_text())
    graph, = json.loads((tmp_path / "g" / "endurance.json").read_text())
    assert graph["graph"] and not ip["graph"]
    assert (tmp_path / "g" / "graph" / "lateral" / "v2" / "trial0" / "bag").is_dir()
    assert graph["fell"] == ip["fell"] and graph["seconds_run"] == ip["seconds_run"]
    for key in ("mean_speed_mps", "yaw_drift_deg"):
        assert abs(graph[key] - ip[key]) < 1e-6, key


def test_until_fall_cuts_at_the_first_fallen_state():
    import math
    from dataclasses import replace

    import numpy as np

    from stoch2_analysis.endurance import until_fall
    from stoch2_analysis.trace import Trace

    n = 5
    tipped = [math.sin(math.radians(20)), 0.0, 0.0, math.cos(math.radians(20))]  # roll 40 deg
    orientation = np.array([[0, 0, 0, 1.0]] * 2 + [tipped] * 3)
    trace = Trace(time_s=np.arange(n) * 0.01, position=np.zeros((n, 10)),
                  velocity=np.zeros((n, 10)), effort=np.zeros((n, 10)), orientation=orientation,
                  base_position=np.tile([0.0, 0.0, 0.3], (n, 1)), base_velocity=np.zeros((n, 3)))
    cut = until_fall(trace)
    assert cut.fell and len(cut.time_s) == 3 and cut.time_s[-1] == 0.02
    head = replace(trace, **{k: getattr(trace, k)[:2] for k in (
        "time_s", "position", "velocity", "effort", "orientation", "base_position",
        "base_velocity")})
    assert not until_fall(head).fell and len(until_fall(head).time_s) == 2


def test_lateral_overrides_reach_the_controller_and_the_rows(tmp_path, monkeypatch):
    import stoch2_analysis.endurance as E

    seen = []
    real = E.run_trial

    def spy(config, agent, seconds):
        seen.append(agent.prior.lateral.config)
        return real(config, agent, 0.2)

    monkeypatch.setattr(E, "run_trial", spy)
    row = E.trial("spine_speeds", 1.0, 0.2, 0, lateral={"ki_yaw_per_s": 0.3, "max_steer": 0.25})
    assert seen[0].ki_yaw_per_s == 0.3 and seen[0].max_steer == 0.25
    assert seen[0].kp_yaw > 0  # the released gains it did not name stay
    assert row["lateral"] == {"ki_yaw_per_s": 0.3, "max_steer": 0.25}
    assert "lateral" not in E.trial("spine_speeds", 1.0, 0.2, 0)  # no override: rows as before


def test_a_bad_lateral_override_is_a_clear_error_before_any_run(tmp_path, capsys):
    base = ["--speeds", "1.0", "--seconds", "1", "--trials", "1", "--workers", "1",
            "--out", str(tmp_path)]
    cases = [(["spine_speeds"], ["kp_pitch=1"], "unknown setting 'kp_pitch'"),
             (["spine_speeds"], ["max_steer"], "NAME=VALUE"),
             (["spine_speeds"], ["max_steer=wide"], "max_steer must be a number"),
             (["spine_speeds"], ["max_steer=-1"], "max_steer must be > 0"),
             (["spine_speeds"], ["steer_residual=0.3"], "unknown setting 'steer_residual'"),
             (["scripted"], ["kp_yaw=0.5"], "'scripted' has no lateral stabiliser")]
    for controllers, lateral, message in cases:
        assert main(["--controllers", *controllers, "--lateral", *lateral, *base]) == 2
        assert message in capsys.readouterr().err
    assert main(["--controllers", "spine_speeds", "--lateral", "kp_yaw=0.5", "--graph",
                 *base]) == 2
    assert "in-process only" in capsys.readouterr().err
    assert main(["--controllers", "spine_speeds", "--lateral", "kp_yaw=0.5",
                 "--profile", "0:1.0", *base]) == 2
    assert "not with --profile" in capsys.readouterr().err
    assert not (tmp_path / "endurance.json").exists()  # nothing half-written


def test_falls_per_hour_count_the_time_each_run_ran():
    runs = [{"controller": "a", "fell": True, "seconds_run": 600.0},
            {"controller": "a", "fell": False, "seconds_run": 3000.0},  # 1 h in all, 1 fall
            {"controller": "b", "fell": False, "seconds_run": 1800.0}]
    a = fall_rate(runs[:2])
    assert (a["falls"], a["hours"], a["per_hour"]) == (1, 1.0, 1.0)
    assert a["per_hour_95"] == pytest.approx((0.0253, 5.5716), abs=1e-4)
    rows = fall_rate_table(runs)
    assert rows[2] == "| a | 2 | 1.00 | 1 | 1.00 [0.03, 5.57] | 60 |"
    assert rows[3] == "| b | 1 | 0.50 | 0 | 0.00 [0.00, 7.38] | none in 30 |"


def test_survival_steps_down_at_each_fall_and_keeps_runs_that_ended_standing():
    from stoch2_analysis.endurance import survival

    runs = [{"fell": True, "seconds_run": 10.0}, {"fell": False, "seconds_run": 60.0},
            {"fell": True, "seconds_run": 100.0}, {"fell": False, "seconds_run": 300.0}]
    t, share = survival(runs)
    # 4 at risk at 10 s (3/4 left); the 60 s run leaves standing; 2 at risk at 100 s
    assert list(t) == [0.0, 10.0, 100.0, 300.0]
    assert list(share) == pytest.approx([1.0, 0.75, 0.375, 0.375])


def test_from_files_pools_earlier_runs_and_refuses_what_is_not_one(tmp_path, capsys):
    run = {"controller": "a", "v_des": 1.0, "fell": False, "seconds_run": 300.0,
           "mean_speed_mps": 1.0, "yaw_drift_deg": 1.0, "seconds": 300.0}
    first, second = tmp_path / "first.json", tmp_path / "second.json"
    first.write_text(json.dumps([run]))
    second.write_text(json.dumps([{**run, "fell": True, "seconds_run": 30.0, "seconds": 60.0}]))
    assert main(["--from", str(first), str(second), "--out", str(tmp_path / "pooled")]) == 0
    md = (tmp_path / "pooled" / "endurance.md").read_text()
    assert "| falls | first fall at [s] |" in md  # runs of 300 and 60 s: no single length
    assert "| a | 1 | 1/2 | 30.0 |" in md and "| a | 2 | 0.09 | 1 |" in md
    assert (tmp_path / "pooled" / "survival.png").is_file()
    (tmp_path / "bad.json").write_text(json.dumps([{"controller": "a"}]))
    assert main(["--from", str(tmp_path / "bad.json"), "--out", str(tmp_path / "x")]) == 2
    assert "not a list of endurance runs" in capsys.readouterr().err
    (tmp_path / "cut.json").write_text('[{"controller"')
    assert main(["--from", str(tmp_path / "cut.json"), "--out", str(tmp_path / "y")]) == 2
    assert "cannot be read" in capsys.readouterr().err and not (tmp_path / "y").exists()
