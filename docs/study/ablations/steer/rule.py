"""Apply the fourteenth stop's steer rule (docs/study/ablations/rules.md) to the screens:

    python docs/study/ablations/steer/rule.py runs/steer_screen 0.5 1.0 1.5 2.0

(rule.json). For seeds 3 and 4 (rule_seeds34.json) each speed's folder held the concatenation of
the first screen's rows (entry, seeds 0-2) and those of seeds34_v*/endurance.json.
The fifteenth stop's rule (heading_pick/rule.py) is the same and imports `stats_of` and `decide`.
"""
import json
import sys
from pathlib import Path

import numpy as np


def stats_of(by: dict, V: float) -> dict:
    """Per controller: runs, falls, mean |speed - V|, runs within 10 degrees, largest |drift|."""
    stats = {}
    for c, rs in by.items():
        drift = np.array([abs(r["yaw_drift_deg"]) for r in rs])
        stats[c] = {"runs": len(rs), "falls": sum(r["fell"] for r in rs),
                    "error_mps": float(np.mean([abs(r["mean_speed_mps"] - V) for r in rs])),
                    "within_10deg": int((drift <= 10).sum()), "max_abs_drift_deg": float(drift.max()),
                    "mean_drift_deg": float(np.mean([r["yaw_drift_deg"] for r in rs]))}
    return stats


def decide(stats: dict, entry: str, v: str) -> str | None:
    """Mark each pick eligible or not against `entry`; print and return the one that replaces it."""
    e = stats[entry]
    eligible = []
    for c, s in stats.items():
        if c == entry:
            continue
        s["eligible"] = bool(s["falls"] <= e["falls"] and s["error_mps"] <= e["error_mps"] + 0.10
                             and s["within_10deg"] > e["within_10deg"])
        if s["eligible"]:
            eligible.append(c)
    best = min(eligible, key=lambda c: (-stats[c]["within_10deg"], stats[c]["falls"],
                                         stats[c]["max_abs_drift_deg"])) if eligible else None
    print(f"== {v} m/s: replaces the entry: {best}")
    for c, s in stats.items():
        print(f"  {c}: falls {s['falls']}/{s['runs']}, error {s['error_mps']:.3f}, within 10 deg "
              f"{s['within_10deg']}, max |drift| {s['max_abs_drift_deg']:.1f}, eligible {s.get('eligible', '-')}")
    return best


if __name__ == "__main__":
    root = Path(sys.argv[1])
    out = {}
    for v in sys.argv[2:]:
        by = {}
        for r in json.loads((root / f"v{v}" / "endurance.json").read_text()):
            by.setdefault(r["controller"], []).append(r)
        stats = stats_of(by, float(v))
        entry = next(c for c in stats if "rigid_speeds" in c)
        best = decide(stats, entry, v)
        out[v] = {"entry": entry, "stats": stats, "replaces_entry": best}
    Path(root / "rule.json").write_text(json.dumps(out, indent=1) + "\n") if len(sys.argv) > 2 else None
