"""Apply the fifteenth stop's rule (docs/study/ablations/rules.md, "Heading-aware picks from the
steering runs") to the screens of the heading-aware picks:

    python docs/study/ablations/heading_pick/rule.py docs/study/ablations/heading_pick

Each speed's entry rows are the fourteenth stop's screen of it (the same seeds 1600-1609 and
code): docs/study/ablations/steer/v1.0 and v2.0 (rigid_speeds/v1.pt, v2.pt) and seeds34_v0.5
(its seed-4 pick, the entry since). Writes rule.json beside the screens.
"""
import json
import sys
from pathlib import Path

import numpy as np

root = Path(sys.argv[1])
steer = Path(__file__).resolve().parent.parent / "steer"
ENTRIES = {"0.5": (steer / "seeds34_v0.5", "rigid_v0.5_steer_seed4/policy_best.pt"),
           "1.0": (steer / "v1.0", "rigid_speeds/v1.pt"),
           "2.0": (steer / "v2.0", "rigid_speeds/v2.pt")}
out = {}
for v, (folder, entry_name) in ENTRIES.items():
    entry_rows = [r for r in json.loads((folder / "endurance.json").read_text())
                  if r["controller"].endswith(entry_name)]
    rows = json.loads((root / f"v{v}" / "endurance.json").read_text())
    by = {"entry": entry_rows}
    for r in rows:
        by.setdefault(r["controller"], []).append(r)
    V = float(v)
    stats = {}
    for c, rs in by.items():
        drift = np.array([abs(r["yaw_drift_deg"]) for r in rs])
        stats[c] = {"runs": len(rs), "seeds": sorted(r["seed"] for r in rs),
                    "falls": sum(r["fell"] for r in rs),
                    "error_mps": float(np.mean([abs(r["mean_speed_mps"] - V) for r in rs])),
                    "within_10deg": int((drift <= 10).sum()),
                    "max_abs_drift_deg": float(drift.max())}
    e = stats["entry"]
    assert e["runs"] == 10 and all(s["seeds"] == e["seeds"] for s in stats.values())
    eligible = []
    for c, s in stats.items():
        if c == "entry":
            continue
        s["eligible"] = bool(s["falls"] <= e["falls"] and s["error_mps"] <= e["error_mps"] + 0.10
                             and s["within_10deg"] > e["within_10deg"])
        if s["eligible"]:
            eligible.append(c)
    best = min(eligible, key=lambda c: (-stats[c]["within_10deg"], stats[c]["falls"],
                                         stats[c]["max_abs_drift_deg"])) if eligible else None
    out[v] = {"entry": entry_name, "stats": stats, "replaces_entry": best}
    print(f"== {v} m/s: replaces the entry: {best}")
    for c, s in stats.items():
        print(f"  {c}: falls {s['falls']}/{s['runs']}, error {s['error_mps']:.3f}, within 10 deg "
              f"{s['within_10deg']}, max |drift| {s['max_abs_drift_deg']:.1f}, "
              f"eligible {s.get('eligible', '-')}")
(root / "rule.json").write_text(json.dumps(out, indent=1) + "\n")
