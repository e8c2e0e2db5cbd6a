"""Apply the sixteenth stop's rule (docs/study/ablations/rules.md, "An interpolated rigid 2.0 m/s
entry") to its calibration and screen:

    python docs/study/ablations/interp_rigid/rule.py docs/study/ablations/interp_rigid

Calibration (calib/): w* = the fewest falls, then the most runs within 10 degrees, then the mean
speed nearest 2.0. Screen (screen/): the blend at w* against the entry's rows of the fourteenth
stop's screen (steer/v2.0, rigid_speeds/v2.pt; the same seeds 1600-1609 and code), by the heading
picks' rule (steer/rule.py's stats_of and decide, unchanged). Writes rule.json.
"""
import json
import re
import sys
from pathlib import Path

steer = Path(__file__).resolve().parent.parent / "steer"
sys.path.insert(0, str(steer))
from rule import decide, stats_of  # noqa: E402  (the fourteenth stop's rule)

V = 2.0
root = Path(sys.argv[1])


def by_controller(path: Path) -> dict:
    by = {}
    for r in json.loads(path.read_text()):
        by.setdefault(r["controller"], []).append(r)
    return by


calib = stats_of(by_controller(root / "calib" / "endurance.json"), V)
for c, rs in by_controller(root / "calib" / "endurance.json").items():
    calib[c]["weight"] = float(re.search(r"/w([0-9.]+)/", c).group(1))
    calib[c]["mean_speed_mps"] = sum(r["mean_speed_mps"] for r in rs) / len(rs)
best = min(calib, key=lambda c: (calib[c]["falls"], -calib[c]["within_10deg"],
                                 abs(calib[c]["mean_speed_mps"] - V)))
w_star = calib[best]["weight"]
print(f"== calibration: w* = {w_star:g}")
for _, s in sorted(calib.items(), key=lambda kv: kv[1]["weight"]):
    print(f"  w {s['weight']:g}: falls {s['falls']}/{s['runs']}, speed {s['mean_speed_mps']:.3f}, "
          f"within 10 deg {s['within_10deg']}, max |drift| {s['max_abs_drift_deg']:.1f}")

screen = by_controller(root / "screen" / "endurance.json")
assert list(screen) == [best], list(screen)  # the screen ran w*
entry = [r for r in json.loads((steer / "v2.0" / "endurance.json").read_text())
         if r["controller"].endswith("rigid_speeds/v2.pt")]
by = {"entry": entry, **screen}
seeds = {c: sorted(r["seed"] for r in rs) for c, rs in by.items()}
assert len(entry) == 10 and all(s == seeds["entry"] for s in seeds.values())
stats = stats_of(by, V)
replaces = decide(stats, "entry", f"{V:g}")
(root / "rule.json").write_text(json.dumps(
    {"calibration": calib, "w_star": w_star, "entry": "rigid_speeds/v2.pt", "screen": stats,
     "replaces_entry": replaces}, indent=1) + "\n")
