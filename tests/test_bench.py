"""The bench's arithmetic (not its timings): medians over rounds and per-round ratios."""

import itertools

from stoch2_analysis import bench


def test_train_fractions_are_medians_of_each_rounds_own_ratio(monkeypatch):
    sims = iter([1000.0, 2000.0, 1500.0])  # the machine's speed drifts between rounds
    monkeypatch.setattr(bench, "control_rate", lambda config, targets: next(sims))
    pairs = iter([1800.0, 3800.0, 2700.0])  # two side by side: 0.9, 0.95, 0.9 of 2 x alone
    monkeypatch.setattr(bench, "side_by_side_control_rate",
                        lambda config, targets, count: next(pairs))
    monkeypatch.setattr(bench, "_bound_targets", lambda seconds, config: [])
    monkeypatch.setattr(bench.os, "cpu_count", lambda: 2)
    rates = itertools.count(1)

    def fake_rate(workers, updates, eval_every=0, overlap=None):
        # round k (1-based) runs every case at 0.9 * k-th simulator rate * workers, with a
        # marker of its call number in the update fraction
        sim = [1000.0, 2000.0, 1500.0][(next(rates) - 1) // 4]
        share = 0.9 if overlap is None else 0.95
        return {"env_steps_per_s": share * workers * sim, "update_fraction": 0.1,
                "inference_us_per_step": 0.0, "update_s_per_iteration": 0.0,
                "steps_per_env": 100}

    monkeypatch.setattr(bench, "train_rate", fake_rate)
    out = bench.bench_train(updates=1, rounds=3)
    assert out["train.sim_control_steps_per_s"] == 1500.0
    assert out["train.single_fraction_of_sim"] == 0.9
    assert out["train.fraction_of_sim"] == 0.9  # 2 workers against 2 x the simulator
    assert out["train.other_single_fraction_of_sim"] == 0.95
    assert out["train.single_env_steps_per_s"] == 1350.0  # median of 900, 1800, 1350
    assert out["train.scaling_efficiency"] == 1.0
    assert out["train.side_by_side_over_sim"] == 0.9  # median of 0.9, 0.95, 0.9
    assert out["train.single_fraction_ceiling"] == 1.0  # nothing but the simulator
    assert out["train.fraction_ceiling"] == 0.9  # two simulators side by side


def test_the_ceiling_adds_the_actor_and_the_update_to_the_bare_simulators():
    run = {"steps_per_env": 500, "inference_us_per_step": 100.0, "update_s_per_iteration": 0.05}
    # one worker: 500 x (1 ms + 0.1 ms) + 50 ms = 0.6 s for 500 steps, against 0.5 s
    assert abs(bench.fraction_ceiling(run, 1000.0, 1000.0, 1) - 500 / 0.6 / 1000.0) < 1e-12
    # two workers side by side at 1600 steps/s together: each step 1.25 ms + 0.1 ms
    both = bench.fraction_ceiling(run, 1000.0, 1600.0, 2)
    assert abs(both - 1000 / (500 * 1.35e-3 + 0.05) / 2000.0) < 1e-12


def test_bare_simulators_side_by_side_report_their_summed_rate():
    config = bench.SimConfig()
    targets = bench._bound_targets(0.2, config)
    assert bench.side_by_side_control_rate(config, targets, 2) > 0.0


def test_the_contract_pingpong_runs_every_round_and_the_recorder_keeps_them(tmp_path):
    from stoch2_analysis.bag_reader import read_bag
    from stoch2_sim import interfaces as I

    assert bench._contract_pingpong(tmp_path, count=40) > 0.0
    bag = read_bag(tmp_path / "contract_bag")
    counts = {topic: len(messages) for topic, messages in bag.items()}
    assert counts == {f"/bench{t.name}": 40 for t in I.TOPICS}
