"""Schedules on 600-619 at 0.5-2.0 m/s: the twelfth stop's (before) against this stop's (after), paired by (speed, seed)."""
import json, sys
import numpy as np
from math import comb
def cp(k, n):
    def cdf(k, p): return sum(comb(n, i) * p**i * (1-p)**(n-i) for i in range(k+1))
    def bis(f):
        lo, hi = 0.0, 1.0
        for _ in range(60):
            mid = (lo+hi)/2
            if f(mid): hi = mid
            else: lo = mid
        return (lo+hi)/2
    lo = 0.0 if k == 0 else bis(lambda p: 1 - cdf(k-1, p) >= 0.025)
    hi = 1.0 if k == n else bis(lambda p: cdf(k, p) <= 0.025)
    return lo, hi
M = ''  # run from the repository root
load = lambda f: json.load(open(M + f))
old = load('docs/study/standing_start/fall_rates_study_start/endurance.json')
s12 = {'spine_speeds': {0.5: load('docs/study/fall_rates_stop12/spine_v1.0_seed2/endurance.json'),
                        1.0: load('docs/study/fall_rates_stop12/spine_v1.0_seed2/endurance.json'),
                        1.5: load('docs/study/fall_rates_stop12/spine/endurance.json'), 2.0: old},
       'rigid_speeds': {0.5: load('docs/study/fall_rates_stop12/rigid/endurance.json'), 1.0: old, 1.5: old, 2.0: old}}
new = {'spine_speeds': load('docs/study/fall_rates_stop13/spine/endurance.json'),
       'rigid_speeds': load('docs/study/fall_rates_stop13/rigid/endurance.json')}
rng = np.random.default_rng(0)
out = {}
for c in ('spine_speeds', 'rigid_speeds'):
    before, after = {}, {}
    n = {(r['v_des'], r['seed']): r for r in new[c] if r['controller'] == c}
    for v in (0.5, 1.0, 1.5, 2.0):
        o = {(r['v_des'], r['seed']): r for r in s12[c][v] if r['controller'] == c}
        for s in range(600, 620):
            before[(v, s)] = o[(v, s)]['fell']; after[(v, s)] = n[(v, s)]['fell']
    keys = sorted(before)
    b = np.array([before[k] for k in keys], float); a = np.array([after[k] for k in keys], float)
    d = a - b
    boots = [d[rng.integers(0, len(d), len(d))].mean() for _ in range(4000)]
    lo, hi = np.percentile(boots, [2.5, 97.5])
    per = lambda x: [int(sum(x[(v, s)] for s in range(600, 620))) for v in (0.5, 1.0, 1.5, 2.0)]
    kb, ka = int(b.sum()), int(a.sum())
    out[c] = {"before_per_speed": per(before), "after_per_speed": per(after), "before": kb, "after": ka, "n": 80,
              "before_cp95": [round(100*x, 1) for x in cp(kb, 80)], "after_cp95": [round(100*x, 1) for x in cp(ka, 80)],
              "paired_diff_pp": round(100*d.mean(), 2), "paired_diff_ci95_pp": [round(100*lo, 1), round(100*hi, 1)]}
    print(f"{c}: before {per(before)} = {kb}/80 [{100*cp(kb,80)[0]:.0f}, {100*cp(kb,80)[1]:.0f}]; after {per(after)} = {ka}/80 "
          f"[{100*cp(ka,80)[0]:.0f}, {100*cp(ka,80)[1]:.0f}]; after - before {100*d.mean():+.1f} pp [{100*lo:+.1f}, {100*hi:+.1f}]")
json.dump(out, open(M + 'docs/study/fall_rates_stop13/before_after.json', 'w'), indent=1)
