"""The scripted bound: fast enough, no fall, pairs alternate, closures tight; rigid runs."""

import json

import pytest

from stoch2_analysis import evaluate as E


@pytest.fixture(scope="module")
def active():
    return E.evaluate(E.EvalConfig(controller="scripted", spine="active", seconds=10.0))


def test_active_spine_bound_is_fast_enough_and_does_not_fall(active):
    assert active["falls"] == 0
    assert active["mean_speed_mps"] >= 0.5


def test_front_and_rear_pairs_alternate(active):
    # in phase would be 0 deg; a bound's pairs alternate, far from it
    assert 90.0 <= active["pair_phase_lag_deg"] <= 270.0


def test_rigid_setting_runs():
    result = E.evaluate(E.EvalConfig(controller="scripted", spine="rigid", seconds=3.0))
    assert result["spine"] == "rigid" and result["mean_speed_mps"] > 0.0


def test_closure_error_stays_under_1_mm_during_the_bound():
    from stoch2_analysis.bench import closure_error_during_bound_mm

    assert closure_error_during_bound_mm(seconds=3.0) < 1.0


def test_evaluate_cli_prints_one_json_object_with_the_settings(capsys):
    assert E.main(["--seconds", "1", "--trials", "2", "--seed", "5", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    for key in ("mean_speed_mps", "distance_m", "froude", "body_lengths_per_s", "cot", "falls",
                "controller", "spine", "v_des", "seconds", "trials", "seed"):
        assert key in result
    assert result["trials"] == 2 and result["seed"] == 5 and len(result["per_trial"]) == 2


def test_evaluate_cli_readable_summary(capsys):
    assert E.main(["--seconds", "1"]) == 0
    out = capsys.readouterr().out
    assert "mean speed" in out and "falls" in out


def test_evaluate_cli_unknown_policy_file_is_a_clear_error(capsys, tmp_path):
    assert E.main(["--controller", str(tmp_path / "missing.pt"), "--seconds", "1"]) == 2
    assert "missing.pt" in capsys.readouterr().err
