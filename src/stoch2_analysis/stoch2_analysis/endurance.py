"""Bounds that last: each policy for `seconds` (60 by default) at each target speed, several
start-noise seeds, in-process: falls, time to the fall, speed and heading drift.

    python -m stoch2_analysis.endurance --controllers spine rigid spine_cmd rigid_cmd \
        --speeds 0.5 1.0 1.5 2.0 --seconds 60 --trials 5 --out docs/study/endurance

Writes OUT/endurance.json and OUT/endurance.md (one row per controller and speed). A
fixed-speed policy runs its own speed whatever the target; the row says which it ran.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from stoch2_analysis.evaluate import EvalConfig, run_trial
from stoch2_analysis.summary import summarize
from stoch2_policy.controllers import RELEASED_POLICIES, make_controller


def trial(controller: str, v_des: float, seconds: float, seed: int) -> dict:
    """One long trial on the robot the controller was trained for: fell?, when, speed,
    yaw drift."""
    config = EvalConfig.trained(controller, v_des=v_des, seconds=seconds, seed=seed)
    trace = run_trial(config.sim_config(0), make_controller(controller, v_des), seconds)
    metrics = summarize(trace)
    return {"controller": controller, "v_des": v_des, "seed": seed, "fell": bool(trace.fell),
            "seconds_run": round(float(trace.time_s[-1]), 2),
            "mean_speed_mps": metrics["mean_speed_mps"], "yaw_drift_deg": metrics["yaw_drift_deg"]}


def run(controllers: list[str], speeds: list[float], seconds: float, trials: int,
        workers: int) -> list[dict]:
    """Every (controller, speed, seed) trial, spread over `workers` processes."""
    from tqdm import tqdm

    jobs = [(c, v, seconds, s)
            for c in controllers for v in speeds for s in range(trials)]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(trial, *job) for job in jobs]
        return [f.result() for f in tqdm(futures, desc="endurance", unit="trial")]


def table(results: list[dict], seconds: float) -> list[str]:
    """Markdown: falls, time to fall, speed and yaw drift per controller and speed."""
    rows = [f"| controller | v_des [m/s] | falls in {seconds:g} s | first fall at [s] | "
            "speed [m/s] | yaw drift [deg], mean ± std (max abs) |", "|---|---|---|---|---|---|"]
    keys = sorted({(r["controller"], r["v_des"]) for r in results},
                  key=lambda k: (k[0], k[1]))
    for controller, v in keys:
        group = [r for r in results if r["controller"] == controller and r["v_des"] == v]
        falls = [r["seconds_run"] for r in group if r["fell"]]
        yaw = np.array([r["yaw_drift_deg"] for r in group], dtype=float)
        speed = np.array([r["mean_speed_mps"] for r in group], dtype=float)
        rows.append(f"| {controller} | {v:g} | {len(falls)}/{len(group)} | "
                    f"{min(falls) if falls else '–'} | {speed.mean():.2f} ± {speed.std():.2f} | "
                    f"{yaw.mean():.1f} ± {yaw.std():.1f} ({np.abs(yaw).max():.1f}) |")
    return rows


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controllers", nargs="+", default=sorted(RELEASED_POLICIES))
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.5, 1.0, 1.5, 2.0])
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", type=Path, default=Path("runs/endurance"))
    a = ap.parse_args(argv)
    try:
        results = run(a.controllers, a.speeds, a.seconds, a.trials, a.workers)
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "endurance.json").write_text(json.dumps(results, indent=2) + "\n")
    rows = table(results, a.seconds)
    (a.out / "endurance.md").write_text("\n".join(rows) + "\n")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
