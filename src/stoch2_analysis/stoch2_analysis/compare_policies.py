"""Spine against rigid at one target speed, over several training seeds of each, with
95 % bootstrap intervals (over seeds, then trials) and verdicts against the study.

    python -m stoch2_analysis.compare_policies --v-des 2.0 --trials 5 --seconds 10 \
        --spine runs/a/policy_best.pt runs/b/policy_best.pt ... --rigid ... --out DIR

Writes DIR/trials.json (every trial's metrics, with the policy it ran) and DIR/compare.md.
Beside the study's claims it gives the share of trials that fall, spine minus rigid, with
its interval ("spine lower", "spine higher" or "not resolved": the study says nothing on
falls). `--push-interval S --push-speed V` runs every trial with pushes on the body
(SimConfig's pushes), for a comparison of how each model takes a shove.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from stoch2_analysis.evaluate import EvalConfig, labels_of, run_trial
from stoch2_analysis.summary import summarize
from stoch2_analysis.uncertainty import RIGID, SPINE, Claim, bootstrap_claims
from stoch2_analysis.uncertainty import mean_standing as _mean
from stoch2_policy.controllers import make_controller
from stoch2_sim.config import check_pushes

STATS = (
    Claim("cot_ratio_rigid_to_spine", 2.0, 1.0, "", "rigid CoT / spine CoT"),
    Claim("stride_gain_percent", 200.0, 0.0, "%", "stride length, spine vs rigid"),
    Claim("frequency_change_percent", -1.0, 0.0, "%", "stride frequency, spine vs rigid "
          "(the study: lower with the spine)"),
    Claim("speed_gain_mps", 0.3, 0.0, "m/s", "speed reached, spine minus rigid"),
)

REPORTED = (
    Claim("fall_share_change", None, 0.0, "",
          "share of trials that fall, spine minus rigid (the study gives none)"),
)
"""Quantities the study makes no claim on: an interval, and whether it excludes 0."""


def trial(policy: str, spine: str, v_des: float, seconds: float, seed: int,
          push: tuple[float, float] = (0.0, 0.0)) -> dict:
    """One trial's metrics, labelled with its policy (push: interval [s], speed [m/s])."""
    config = EvalConfig.trained(policy, v_des=v_des, seconds=seconds, seed=seed,
                                push_interval_s=push[0], push_speed_mps=push[1])
    if config.spine != spine:
        raise ValueError(f"policy {policy} was trained with spine {config.spine!r}, "
                         f"compared as {spine!r}")
    metrics = summarize(run_trial(config.sim_config(0), make_controller(policy, v_des), seconds))
    return {k: v for k, v in metrics.items() if k != "peak_torque_nm"} | {"policy": policy}


def statistics(sample: dict) -> dict[str, float]:
    """The compared quantities of a {model: {v: [trials]}} sample at its one speed."""
    (v,) = sample[SPINE]
    s, r = sample[SPINE][v], sample[RIGID][v]

    def change(key: str) -> float:
        return 100.0 * (_mean(s, key) / _mean(r, key) - 1.0)

    return {"cot_ratio_rigid_to_spine": _mean(r, "cot") / _mean(s, "cot"),
            "stride_gain_percent": change("stride_length_m"),
            "frequency_change_percent": change("stride_frequency_hz"),
            "speed_gain_mps": _mean(s, "mean_speed_mps") - _mean(r, "mean_speed_mps"),
            "fall_share_change": _fall_share(s) - _fall_share(r)}


def _fall_share(trials: list[dict]) -> float:
    return float(np.mean([bool(t["fell"]) for t in trials])) if trials else np.nan


def bootstrap(results: dict, replicates: int = 2000, seed: int = 0) -> dict[str, dict]:
    """Point value, 95 % interval and verdict of each of STATS and REPORTED."""
    return bootstrap_claims(results, statistics, STATS + REPORTED, replicates, seed)


def run(policies: dict[str, list[str]], v_des: float, seconds: float, trials: int,
        workers: int, push: tuple[float, float] = (0.0, 0.0)) -> dict:
    """{model: {v_des: {"trials": [...]}}} over every policy and trial seed."""
    check_pushes(*push)  # refused before any trial
    jobs = [(p, model, v_des, seconds, k, push) for model, files in policies.items()
            for p in files for k in range(trials)]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        done = list(pool.map(trial, *zip(*jobs, strict=True)))
    out: dict = {m: {v_des: {"trials": []}} for m in policies}
    for (_, model, *_), result in zip(jobs, done, strict=True):
        out[model][v_des]["trials"].append(result)
    return out


def report(results: dict, stats: dict) -> list[str]:
    """Markdown: per policy mean speed, falls, stride, frequency, CoT; then the statistics."""
    rows = ["| model | policy | speed [m/s] | falls | stride [m] | frequency [Hz] | CoT |",
            "|---|---|---|---|---|---|---|"]
    for model, by_speed in results.items():
        (entry,) = by_speed.values()
        policies = sorted({t["policy"] for t in entry["trials"]})
        for policy, label in zip(policies, labels_of(policies), strict=True):
            ts = [t for t in entry["trials"] if t["policy"] == policy]
            rows.append(f"| {model} | {label} | "
                        f"{_mean(ts, 'mean_speed_mps'):.2f} | {sum(t['fell'] for t in ts)}/"
                        f"{len(ts)} | {_mean(ts, 'stride_length_m'):.3f} | "
                        f"{_mean(ts, 'stride_frequency_hz'):.2f} | {_mean(ts, 'cot'):.2f} |")
    rows += ["", "| quantity | ours | 95 % interval | verdict |", "|---|---|---|---|"]
    rows += [f"| {s['claim']} | {s['value']:.2f} | {s['low']:.2f} … {s['high']:.2f} | "
             f"{s['verdict']} |" for s in stats.values()]
    return rows


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spine", nargs="+", required=True, help="policies of the spine model")
    ap.add_argument("--rigid", nargs="+", required=True, help="policies of the rigid model")
    ap.add_argument("--v-des", type=float, default=2.0)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--push-interval", type=float, default=0.0, metavar="S",
                    help="push the body every S s on average in every trial (0: no pushes)")
    ap.add_argument("--push-speed", type=float, default=0.0, metavar="MPS",
                    help="each push changes the body's horizontal velocity by MPS")
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args(argv)
    try:
        results = run({SPINE: a.spine, RIGID: a.rigid}, a.v_des, a.seconds, a.trials,
                      a.workers, (a.push_interval, a.push_speed))
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    stats = bootstrap(results)
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "trials.json").write_text(json.dumps(results, indent=2, default=str) + "\n")
    (a.out / "compare.json").write_text(json.dumps(stats, indent=2) + "\n")
    rows = report(results, stats)
    (a.out / "compare.md").write_text("\n".join(rows) + "\n")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
