"""Screen of the heading integral (LateralConfig.ki_yaw_per_s) on a released schedule.

    python docs/study/ablations/heading_integral/screen.py rigid_speeds 0.5,1.5 700 705 \
        0:0.3,0.3:0.3 docs/study/ablations/heading_integral/screen.json

Runs each (ki_yaw_per_s:max_steer) variant of the schedule's lateral stabiliser for 60 s
in-process at each speed, on start-noise seeds FIRST..LAST-1 (700-704: no pick, entry
choice or earlier table used them), with 2 worker processes. The variant replaces the
stabiliser's gains in the loaded controller; the actors are the released ones (trained with
the proportional law, ki 0 and max_steer 0.3). Prints and writes one row per run.
"""

import json
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace


def run(job):
    controller, v_des, seed, ki, max_steer = job
    from stoch2_analysis.evaluate import EvalConfig, run_trial
    from stoch2_analysis.summary import summarize
    from stoch2_policy.controllers import make_controller

    agent = make_controller(controller, v_des)
    lateral = agent.prior.lateral
    lateral.config = replace(lateral.config, ki_yaw_per_s=ki, max_steer=max_steer)
    config = EvalConfig.trained(controller, v_des=v_des, seconds=60.0, seed=seed)
    trace = run_trial(config.sim_config(0), agent, 60.0)
    m = summarize(trace)
    return {"controller": controller, "v_des": v_des, "seed": seed, "ki_yaw_per_s": ki,
            "max_steer": max_steer, "fell": bool(trace.fell),
            "seconds_run": round(float(trace.time_s[-1]), 2),
            "mean_speed_mps": m["mean_speed_mps"], "yaw_drift_deg": m["yaw_drift_deg"]}


if __name__ == "__main__":
    controller, speeds, first, last, variants, out = sys.argv[1:7]
    jobs = [(controller, float(v), s, *map(float, var.split(":")))
            for var in variants.split(",") for v in speeds.split(",")
            for s in range(int(first), int(last))]
    with ProcessPoolExecutor(2) as pool:
        rows = []
        for row in pool.map(run, jobs):
            rows.append(row)
            print(json.dumps(row), flush=True)
    with open(out, "w") as f:
        json.dump(rows, f, indent=1)
