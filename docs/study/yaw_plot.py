"""The rigid schedule's |yaw drift| after each 60 s run (seeds 0-4 and 600-619), per speed, one
series per stop's released schedule:

    python docs/study/yaw_plot.py docs/study/endurance_schedules_stop15/yaw_by_stop.png 13 14 15
    python docs/study/yaw_plot.py docs/study/endurance_schedules_stop14/yaw_before_after.png 13 14

Each stop N's runs are docs/study/fall_rates_stopN/rigid and endurance_schedules_stopN/rigid.
"""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

D = Path(__file__).resolve().parent
out, stops = Path(sys.argv[1]), sys.argv[2:]
fig, ax = plt.subplots(figsize=(7, 3.6))
width = 0.24 / max(len(stops) - 1, 1)
for k, stop in enumerate(stops):
    files = [D / f"fall_rates_stop{stop}/rigid/endurance.json",
             D / f"endurance_schedules_stop{stop}/rigid/endurance.json"]
    rows = [r for f in files for r in json.loads(f.read_text()) if r["v_des"] <= 2.0]
    within = sum(abs(r["yaw_drift_deg"]) <= 10.0 for r in rows)
    xs = [r["v_des"] + (k - (len(stops) - 1) / 2) * width for r in rows]
    ax.scatter(xs, [abs(r["yaw_drift_deg"]) for r in rows], s=14, alpha=0.7,
               marker="xo^"[k % 3], label=f"stop {stop}: {within} of {len(rows)} within 10°")
ax.axhline(10.0, color="grey", lw=0.8, ls="--")
ax.set_xticks([0.5, 1.0, 1.5, 2.0])
ax.set_xlabel("commanded speed [m/s]")
ax.set_ylabel("|yaw drift| after 60 s [°]")
ax.set_title("rigid_speeds: 25 runs a speed (seeds 0-4, 600-619), dashed: 10°")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(out, dpi=110)
print(f"wrote {out}")
