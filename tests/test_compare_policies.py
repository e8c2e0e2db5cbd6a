"""Spine against rigid over several policies: the statistics by hand and a short run."""

import pytest

from stoch2_analysis.compare_policies import bootstrap, main, statistics


def _t(cot, stride, hz, speed, policy="p"):
    return {"cot": cot, "stride_length_m": stride, "stride_frequency_hz": hz,
            "mean_speed_mps": speed, "fell": False, "policy": policy}


def test_statistics_by_hand():
    sample = {"active": {2.0: [_t(1.0, 0.4, 5.0, 2.1)]}, "rigid": {2.0: [_t(1.5, 0.3, 7.0, 2.0)]}}
    got = statistics(sample)
    assert got["cot_ratio_rigid_to_spine"] == pytest.approx(1.5)  # 1.5 / 1.0
    assert got["stride_gain_percent"] == pytest.approx(100 * (0.4 / 0.3 - 1))  # +33.3 %
    assert got["frequency_change_percent"] == pytest.approx(100 * (5 / 7 - 1))  # -28.6 %
    assert got["speed_gain_mps"] == pytest.approx(0.1)


def test_bootstrap_verdicts_on_clear_and_mixed_seeds():
    spine = [_t(1.0, 0.4, 5.0, 2.0, f"s{k}") for k in range(3)]
    rigid = [_t(2.0, 0.3, 7.0, 2.0 + 0.1 * (k - 1), f"r{k}") for k in range(3)]
    stats = bootstrap({"active": {2.0: {"trials": spine}}, "rigid": {2.0: {"trials": rigid}}},
                      300)
    assert stats["cot_ratio_rigid_to_spine"]["verdict"] == "agrees"
    assert stats["frequency_change_percent"]["verdict"] == "agrees"
    assert stats["speed_gain_mps"]["verdict"] == "not resolved"  # -0.1 … +0.1


def test_a_short_comparison_of_the_released_rhythm_policies(tmp_path, capsys):
    assert main(["--spine", "spine_rhythm", "--rigid", "rigid_rhythm", "--seconds", "1.5",
                 "--trials", "1", "--workers", "1", "--out", str(tmp_path)]) == 0
    assert "| active | spine_rhythm |" in capsys.readouterr().out
    assert (tmp_path / "compare.json").is_file() and (tmp_path / "trials.json").is_file()


def test_the_fall_share_difference_and_its_verdict():
    def fell(policy, falls, n=4):
        return [{**_t(1.0, 0.4, 5.0, 2.0, policy), "fell": k < falls} for k in range(n)]

    spine = fell("s0", 0) + fell("s1", 0) + fell("s2", 1)
    rigid = fell("r0", 4) + fell("r1", 3) + fell("r2", 4)
    results = {"active": {2.0: {"trials": spine}}, "rigid": {2.0: {"trials": rigid}}}
    assert statistics({m: {2.0: e[2.0]["trials"]} for m, e in results.items()})[
        "fall_share_change"] == pytest.approx(1 / 12 - 11 / 12)
    stats = bootstrap(results, 300)
    assert stats["fall_share_change"]["verdict"] == "spine lower"
    assert stats["fall_share_change"]["study"] is None  # the study makes no claim on falls
    even = {"active": {2.0: {"trials": fell("s0", 1) + fell("s1", 3)}},
            "rigid": {2.0: {"trials": fell("r0", 3) + fell("r1", 1)}}}
    assert bootstrap(even, 300)["fall_share_change"]["verdict"] == "not resolved"


def test_pushes_reach_the_trials_and_bad_ones_are_refused(tmp_path, capsys, monkeypatch):
    import stoch2_analysis.compare_policies as C

    seen = []
    real = C.EvalConfig.trained

    def spy(policy, **settings):
        seen.append((settings["push_interval_s"], settings["push_speed_mps"]))
        return real(policy, **settings)

    monkeypatch.setattr(C.EvalConfig, "trained", spy)
    C.trial("spine_rhythm", "active", 2.0, 0.3, 0, (2.0, 0.3))
    assert seen == [(2.0, 0.3)]
    assert main(["--spine", "spine_rhythm", "--rigid", "rigid_rhythm", "--seconds", "1",
                 "--trials", "1", "--workers", "1", "--push-interval", "nan",
                 "--push-speed", "0.3", "--out", str(tmp_path)]) == 2
    assert "push_interval_s must be a finite number >= 0" in capsys.readouterr().err
    assert not (tmp_path / "trials.json").exists()
