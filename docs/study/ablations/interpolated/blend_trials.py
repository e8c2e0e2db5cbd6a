"""Screen: gain-scheduling interpolation between two schedule entries for a command between them."""
import sys, json, numpy as np, torch
from concurrent.futures import ProcessPoolExecutor
from stoch2_policy.schedule import read_schedule
from stoch2_analysis.evaluate import EvalConfig, run_trial
from stoch2_analysis.summary import summarize

P = "src/stoch2_policy/stoch2_policy/policies/"

def make(sched, lo, hi, v):
    c = read_schedule(P + sched + ".schedule.json")
    c.set_command(hi)
    w = (v - lo) / (hi - lo)
    a, b = c.policies[lo], c.policies[hi]
    def act(observation, time_s):
        extra = c.prior.observation(observation)
        with torch.no_grad():
            out = (1 - w) * c._output(a, observation, extra) + w * c._output(b, observation, extra)
        c._steps += 1
        return c.prior.action(out, time_s, observation)
    c.act = act
    return c

def one(args):
    sched, lo, hi, v, seed = args
    cfg = EvalConfig.trained(sched, v_des=v, seconds=60.0, seed=seed)
    tr = run_trial(cfg.sim_config(0), make(sched, lo, hi, v), 60.0)
    m = summarize(tr)
    return {"sched": sched, "lo": lo, "hi": hi, "v": v, "seed": seed, "fell": bool(tr.fell), "t": float(tr.time_s[-1]),
            "speed": m["mean_speed_mps"], "yaw": m["yaw_drift_deg"]}

if __name__ == "__main__":
    sched, lo, hi, v = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    seeds = range(int(sys.argv[5]), int(sys.argv[6]))
    with ProcessPoolExecutor(2) as pool:
        rows = list(pool.map(one, [(sched, lo, hi, v, s) for s in seeds]))
    for r in rows: print(json.dumps(r))
    print(f"{sched} {lo}-{hi} at {v}: falls {sum(r['fell'] for r in rows)}/{len(rows)}, speed {np.mean([r['speed'] for r in rows]):.2f} +- {np.std([r['speed'] for r in rows]):.2f}, max|yaw| {max(abs(r['yaw']) for r in rows):.1f}")
