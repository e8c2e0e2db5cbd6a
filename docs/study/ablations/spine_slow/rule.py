"""Apply the sixteenth stop's rules (docs/study/ablations/rules.md, "A spine entry at 0.5 m/s with
a fitted critic" and "A spine entry at 0.75 m/s") to their screens:

    python docs/study/ablations/spine_slow/rule.py docs/study/ablations/spine_slow 0.5 0.2
    python docs/study/ablations/spine_slow/rule.py docs/study/ablations/spine_075 0.75 0.1

A pick is eligible iff, on 10 x 60 s at V m/s (seeds 1600-1609), it falls in no more runs than
the schedule as it is (spine_speeds at a V m/s command), its mean |speed - V| is at least MARGIN
m/s smaller and no fewer of its runs end within 10 degrees. Writes rule.json.
"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "steer"))
from rule import stats_of  # noqa: E402  (the fourteenth stop's statistics)

root, V, MARGIN = Path(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
by = {}
for r in json.loads((root / "screen" / "endurance.json").read_text()):
    by.setdefault(r["controller"], []).append(r)
stats = stats_of(by, V)
e = stats["spine_speeds"]
for c, s in stats.items():
    if c != "spine_speeds":
        s["eligible"] = bool(s["falls"] <= e["falls"] and s["error_mps"] <= e["error_mps"] - MARGIN
                             and s["within_10deg"] >= e["within_10deg"])
eligible = [c for c, s in stats.items() if s.get("eligible")]
best = min(eligible, key=lambda c: (stats[c]["falls"], stats[c]["error_mps"])) if eligible else None
for c, s in stats.items():
    print(f"{c}: falls {s['falls']}/{s['runs']}, error {s['error_mps']:.3f}, within 10 deg "
          f"{s['within_10deg']}, eligible {s.get('eligible', '-')}")
print(f"goes on to validation: {best}")
out = {"stats": stats, "to_validation": best}
(root / "rule.json").write_text(json.dumps(out, indent=1) + "\n")
