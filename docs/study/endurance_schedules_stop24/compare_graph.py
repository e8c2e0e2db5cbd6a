"""Compare graph rows with in-process rows (same controller, v_des, seed), to the last digit:

    python compare_graph.py IN_PROCESS/endurance.json GRAPH/endurance.json
"""
import json, sys
def rows(f):
    return {(r["controller"], r["v_des"], r["seed"]): r for r in json.load(open(f))}
a, b = rows(sys.argv[1]), rows(sys.argv[2])
n = same = 0
for k, g in b.items():
    if k not in a: print("no in-process row for", k); continue
    i = a[k]; n += 1
    keys = ("fell", "seconds_run", "mean_speed_mps", "yaw_drift_deg")
    d = {x: (i.get(x), g.get(x)) for x in keys if i.get(x) != g.get(x)}
    if d: print(k, d)
    else: same += 1
print(f"{same} of {n} graph rows equal their in-process rows in fell, seconds_run, mean_speed_mps, yaw_drift_deg")
