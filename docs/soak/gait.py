"""The gait in a soak's bag: fell?, when, mean speed and heading drift up to the fall, and
speed and heading per minute of the whole run:

    python docs/soak/gait.py runs/soak/bag
"""
import sys
import numpy as np
from stoch2_analysis.trace import read_trace
from stoch2_analysis.endurance import until_fall
from stoch2_analysis.summary import summarize
from stoch2_sim.geometry import quat_to_rpy

tr = read_trace(sys.argv[1])
cut = until_fall(tr)
t = np.asarray(tr.time_s)
print("steps", len(t), "sim seconds", round(float(t[-1] - t[0]), 2), "fell", bool(cut.fell),
      "ran until", round(float(np.asarray(cut.time_s)[-1]), 2))
m = summarize(cut)
print({k: m[k] for k in ("mean_speed_mps", "yaw_drift_deg") if k in m})
yaw = np.unwrap(quat_to_rpy(np.asarray(tr.orientation))[:, 2])
x = np.asarray(tr.base_position)[:, 0]
for k in range(0, int(t[-1] // 60) + 1):
    i = np.searchsorted(t, 60 * k); j = min(np.searchsorted(t, 60 * (k + 1)), len(t) - 1)
    if j <= i:
        break
    print(f"minute {k}: speed along x {(x[j]-x[i])/(t[j]-t[i]):.2f} m/s, heading {np.degrees(yaw[j]-yaw[0]):.1f} deg from the start")
