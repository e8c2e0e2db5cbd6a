"""The bench's arithmetic (not its timings): medians over rounds and per-round ratios."""

import itertools

from stoch2_analysis import bench


def test_train_fractions_are_medians_of_each_rounds_own_ratio(monkeypatch):
    sims = iter([1000.0, 2000.0, 1500.0])  # the machine's speed drifts between rounds
    monkeypatch.setattr(bench, "control_rate", lambda config, targets: next(sims))
    monkeypatch.setattr(bench, "_bound_targets", lambda seconds, config: [])
    monkeypatch.setattr(bench.os, "cpu_count", lambda: 2)
    rates = itertools.count(1)

    def fake_rate(workers, updates, eval_every=0, overlap=None):
        # round k (1-based) runs every case at 0.9 * k-th simulator rate * workers, with a
        # marker of its call number in the update fraction
        sim = [1000.0, 2000.0, 1500.0][(next(rates) - 1) // 4]
        share = 0.9 if overlap is None else 0.95
        return {"env_steps_per_s": share * workers * sim, "update_fraction": 0.1,
                "inference_us_per_step": 20.0}

    monkeypatch.setattr(bench, "train_rate", fake_rate)
    out = bench.bench_train(updates=1, rounds=3)
    assert out["train.sim_control_steps_per_s"] == 1500.0
    assert out["train.single_fraction_of_sim"] == 0.9
    assert out["train.fraction_of_sim"] == 0.9  # 2 workers against 2 x the simulator
    assert out["train.other_single_fraction_of_sim"] == 0.95
    assert out["train.single_env_steps_per_s"] == 1350.0  # median of 900, 1800, 1350
    assert out["train.scaling_efficiency"] == 1.0
