"""The study's claims with bootstrap intervals over seeds and trials, and their verdicts."""

import numpy as np
import pytest

from stoch2_analysis import uncertainty as U
from stoch2_analysis.uncertainty import CLAIMS, claims_of, intervals, resample, verdict

COT = CLAIMS[0]  # rigid / spine CoT: the study says 2, no difference is 1


@pytest.mark.parametrize("low, high, expected", [
    (1.2, 2.5, "agrees"), (0.4, 0.6, "disagrees"), (0.8, 1.3, "not resolved"),
    (np.nan, 1.0, "not measurable")])
def test_verdict_by_the_side_of_no_difference(low, high, expected):
    assert verdict(low, high, COT) == expected


def test_verdict_of_a_claim_below_no_difference():
    peak = CLAIMS[2]  # -30 %: agreeing intervals lie below 0
    assert verdict(-40.0, -5.0, peak) == "agrees" and verdict(2.0, 9.0, peak) == "disagrees"


def _trial(cot, stride=0.3, speed=1.5, peak=5.0, fell=False, policy="p0"):
    return {"cot": cot, "stride_length_m": stride, "mean_speed_mps": speed,
            "peak_leg_torque_nm": peak, "rms_leg_torque_nm": peak / 2, "fell": fell,
            "policy": policy}


def _results(spine_cots, rigid_cots, **spine_kw):
    return {"active": {1.5: {"trials": [_trial(c, **spine_kw) for c in spine_cots]}},
            "rigid": {1.5: {"trials": [_trial(c) for c in rigid_cots]}}}


def test_claims_by_hand():
    sample = {m: {v: e["trials"] for v, e in bs.items()}
              for m, bs in _results([1.0, 1.0], [2.0, 2.0], stride=0.6, speed=2.0,
                                    peak=3.5).items()}
    got = claims_of(sample, limit_nm=7.0)
    assert got["cot_ratio_rigid_to_spine"] == pytest.approx(2.0)  # 2.0 / 1.0
    assert got["stride_gain_at_1.5_percent"] == pytest.approx(100.0)  # 0.6 / 0.3 - 1
    assert got["peak_torque_change_percent"] == pytest.approx(-30.0)  # 3.5 / 5.0 - 1
    assert np.isnan(got["top_speed_gain_mps"])  # one target speed: no top speed
    assert got["rms_torque_change_percent"] == pytest.approx(-30.0)  # 1.75 / 2.5 - 1


def test_a_clipped_peak_is_not_measurable():
    sample = {m: {v: e["trials"] for v, e in bs.items()}
              for m, bs in _results([1.0], [2.0], peak=7.0).items()}
    assert np.isnan(claims_of(sample, limit_nm=7.0)["peak_torque_change_percent"])


def test_clear_difference_agrees_and_overlap_is_not_resolved():
    clear = intervals(_results([1.0, 1.1, 0.9, 1.0], [2.0, 2.1, 1.9, 2.0]), 300)
    assert clear["cot_ratio_rigid_to_spine"]["verdict"] == "agrees"
    assert 1.8 < clear["cot_ratio_rigid_to_spine"]["low"] < 2.0
    overlap = intervals(_results([0.6, 1.5, 0.8, 1.4], [0.9, 1.4, 0.7, 1.3]), 300)
    assert overlap["cot_ratio_rigid_to_spine"]["verdict"] == "not resolved"


def test_resampling_draws_whole_policies():
    trials = [_trial(1.0, policy="a"), _trial(1.0, policy="a"), _trial(3.0, policy="b")]
    results = {"active": {1.5: {"trials": trials}}, "rigid": {1.5: {"trials": trials}}}
    rng = np.random.default_rng(1)
    for _ in range(20):
        drawn = resample(results, rng)["active"][1.5]
        # two policies drawn with replacement: a twice (4 trials), b twice (2) or one each (3)
        assert len(drawn) in (2, 3, 4)
        assert {t["policy"].split("#")[0] for t in drawn} <= {"a", "b"}


def test_study_compare_only_writes_intervals_from_results(tmp_path):
    import json

    from stoch2_analysis.study import main

    results = _results([1.0, 1.1, 0.9], [2.0, 2.1, 1.9])
    (tmp_path / "results.json").write_text(json.dumps(
        {m: {str(v): e for v, e in bs.items()} for m, bs in results.items()}))
    assert main(["--compare-only", "--out", str(tmp_path)]) == 0
    claims = json.loads((tmp_path / "comparison.json").read_text())["intervals"]
    assert claims["cot_ratio_rigid_to_spine"]["verdict"] == "agrees"
    assert "| rigid CoT / spine CoT | 2  |" in (tmp_path / "claims.md").read_text()
    assert main(["--compare-only", "--out", str(tmp_path / "none")]) == 2


def test_top_speed_is_each_seeds_own_then_the_mean():
    from stoch2_analysis.uncertainty import top_speed, top_speed_pooled

    by_speed = {2.0: [_trial(1.0, speed=2.1, policy="a"), _trial(1.0, speed=1.9, policy="b")],
                2.5: [_trial(1.0, speed=2.3, policy="a", fell=True),
                      _trial(1.0, speed=2.4, policy="b"), _trial(1.0, speed=2.4, policy="b")]}
    # a: clean only at 2.0 (2.1 m/s); b: clean at both, fastest 2.4 m/s
    assert top_speed(by_speed) == pytest.approx((2.1 + 2.4) / 2)
    # pooled, a's fall at 2.5 removes that speed for both: the mean at 2.0
    assert top_speed_pooled(by_speed) == pytest.approx(2.0)
    assert np.isnan(top_speed({2.0: [_trial(1.0, policy="a", fell=True)]}))
    rigid = {2.0: [_trial(1.0, speed=1.8)], 2.5: [_trial(1.0, speed=2.2, fell=True)]}
    gain = claims_of({"active": by_speed, "rigid": rigid})["top_speed_gain_mps"]
    assert gain == pytest.approx((2.1 + 2.4) / 2 - 1.8)


def test_a_policy_drawn_twice_counts_twice():
    results = {"active": {2.0: {"trials": [_trial(1.0, speed=2.0, policy="a"),
                                           _trial(1.0, speed=1.0, policy="b")]}}}
    rng = np.random.default_rng(3)
    for _ in range(20):
        sample = resample(results, rng)["active"][2.0]
        names = [t["policy"] for t in sample]
        assert len(names) == 2 and len(set(names)) == 2  # "a#0", "a#1" when a is drawn twice
        assert all(t["policy"].split("#")[0] in ("a", "b") for t in sample)


@pytest.mark.parametrize("count, lower, upper", [
    (0, 0.0, 3.6889), (1, 0.0253, 5.5716), (2, 0.2422, 7.2247), (10, 4.7954, 18.3904)])
def test_poisson_interval_matches_the_tables(count, lower, upper):
    lo, hi = U.poisson_interval(count)
    assert lo == pytest.approx(lower, abs=1e-4)
    assert hi == pytest.approx(upper, abs=1e-4)


def test_poisson_interval_refuses_a_negative_count():
    with pytest.raises(ValueError, match="count"):
        U.poisson_interval(-1)


@pytest.mark.parametrize("count, hours, other, other_hours, p", [
    (0, 1.0, 5, 1.0, 1 / 32),  # equal exposure: 0.5 ** 5
    (1, 1.0, 5, 1.0, 7 / 64),  # (1 + 6) / 2 ** 6
    (5, 1.0, 1, 1.0, 63 / 64),  # the other way round: all but P(X = 6)
    (1, 1.0, 1, 3.0, 1.0 - 0.25 ** 2),  # share 1/4: P(X <= 1) of Binomial(2, 1/4)
    (0, 2.0, 0, 1.0, 1.0)])  # no events: nothing to tell
def test_rate_test_worked_by_hand(count, hours, other, other_hours, p):
    assert U.rate_test(count, hours, other, other_hours) == pytest.approx(p, abs=1e-12)


@pytest.mark.parametrize("args, name", [((-1, 1.0, 0, 1.0), "count"), ((0, 0.0, 0, 1.0), "hours"),
                                        ((0, 1.0, 1.5, 1.0), "other_count"),
                                        ((0, 1.0, 0, float("nan")), "other_hours")])
def test_rate_test_refuses_bad_input_naming_it(args, name):
    with pytest.raises(ValueError, match=name):
        U.rate_test(*args)
