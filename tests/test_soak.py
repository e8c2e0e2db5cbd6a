"""The soak test's figures by hand, and a few seconds of it through the real graph."""

import json

import numpy as np
import pytest

from stoch2_analysis.soak import SoakConfig, growth_per_hour, node_figures, run_soak


def test_growth_fit_by_hand():
    t = np.array([0.0, 60.0, 120.0, 180.0])
    rss = np.array([90.0, 100.0, 101.0, 102.0])  # after the 60 s warm-up: +1 MB a minute
    assert growth_per_hour(t, rss, warmup_s=60.0) == pytest.approx(60.0)
    rows = [{"t_s": float(s), "node": "sim", "rss_mb": float(m), "cpu_percent": 10.0 * k}
            for k, (s, m) in enumerate(zip(t, rss, strict=True))]
    figures = node_figures(rows, warmup_s=60.0)["sim"]
    assert figures["rss_growth_mb_per_h"] == pytest.approx(60.0)
    assert figures["cpu_mean_percent"] == pytest.approx(20.0)  # (10 + 20 + 30) / 3


def test_bad_soak_settings_are_refused():
    with pytest.raises(ValueError, match="minutes"):
        SoakConfig(minutes=0.0)


def test_a_short_soak_accounts_for_every_message(tmp_path):
    results = run_soak(SoakConfig(minutes=0.05, sample_period_s=0.5, warmup_s=0.0), tmp_path)
    assert results["exit_codes"] == {"sim": 0, "policy": 0, "recorder": 0}
    assert results["recorded"] + results["lost"] == results["published"]
    assert results["recorded"] == sum(results["recorded_per_topic"].values()) > 0
    assert set(results["nodes"]) == {"sim", "policy", "recorder"}
    assert all(n["samples"] >= 2 and n["rss_end_mb"] > 0 for n in results["nodes"].values())
    assert 0.0 <= results["on_time_fraction"] <= 1.0 and results["bag_mb"] > 0
    assert json.loads((tmp_path / "soak.json").read_text())["published"] == results["published"]
    assert (tmp_path / "soak.png").stat().st_size > 0
    assert (tmp_path / "samples.csv").read_text().startswith("t_s,node,rss_mb")


def test_loop_stats_count_steps_in_bounded_memory_by_hand():
    from stoch2_sim.interfaces import LoopStats

    stats = LoopStats(period_s=0.01)
    for k, wall_s in enumerate((5.0, 5.01, 5.026, 5.03)):  # the third is 6 ms late: off its
        stats.stepped(wall_s, late_s=wall_s - (5.0 + 0.01 * k))  # slot (the driver's grid)
    figures = stats.summary()
    assert figures["steps"] == 4 and figures["on_time_fraction"] == pytest.approx(0.75)
    assert figures["steps_per_s"] == pytest.approx(3 / 0.03)
    assert not hasattr(stats, "step_times_s")  # counted, not kept
    stats.stepped(5.07, late_s=0.0, missed=3)  # after a stall: 3 slots missed, then on time
    assert stats.summary()["missed_slots"] == 3
    assert stats.on_time_fraction() == pytest.approx(4 / 8)  # 4 on time of 5 run + 3 missed
