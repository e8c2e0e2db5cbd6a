"""Rigid schedule, |yaw drift| of every 60 s run (600-619 and seeds 0-4) before (thirteenth stop)
and after the steering entries, per speed: python docs/study/endurance_schedules_stop14/yaw_plot.py"""
import json
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

D = Path("docs/study")
runs = {"before": [D / "fall_rates_stop13/rigid/endurance.json",
                   D / "endurance_schedules_stop13/rigid/endurance.json"],
        "after": [D / "fall_rates_stop14/rigid/endurance.json",
                  D / "endurance_schedules_stop14/rigid/endurance.json"]}
fig, ax = plt.subplots(figsize=(7, 3.6))
for k, (name, files) in enumerate(runs.items()):
    rows = [r for f in files for r in json.loads(f.read_text()) if r["v_des"] <= 2.0]
    xs = [r["v_des"] + (k - 0.5) * 0.12 for r in rows]
    ax.scatter(xs, [abs(r["yaw_drift_deg"]) for r in rows], s=14, alpha=0.7, label=name,
               marker="o" if name == "after" else "x")
ax.axhline(10.0, color="grey", lw=0.8, ls="--")
ax.text(2.12, 10.5, "10°", color="grey")
ax.set_xticks([0.5, 1.0, 1.5, 2.0])
ax.set_xlabel("commanded speed [m/s]")
ax.set_ylabel("|yaw drift| after 60 s [°]")
ax.set_title("rigid_speeds: 25 runs a speed (seeds 0-4, 600-619)")
ax.legend()
fig.tight_layout()
fig.savefig(D / "endurance_schedules_stop14/yaw_before_after.png", dpi=110)
