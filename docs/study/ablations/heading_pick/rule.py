"""Apply the fifteenth stop's rule (docs/study/ablations/rules.md, "Heading-aware picks from the
steering runs"; the fourteenth stop's, unchanged: steer/rule.py) to the screens of the
heading-aware picks:

    python docs/study/ablations/heading_pick/rule.py docs/study/ablations/heading_pick
    python docs/study/ablations/heading_pick/rule.py docs/study/ablations/heading_pick/sigma

Each speed's entry rows are the fourteenth stop's screen of it (the same seeds 1600-1609 and
code): docs/study/ablations/steer/v1.0 and v2.0 (rigid_speeds/v1.pt, v2.pt) and seeds34_v0.5
(its seed-4 pick, the entry since). Writes rule.json beside the screens.
"""
import json
import sys
from pathlib import Path

steer = Path(__file__).resolve().parent.parent / "steer"
sys.path.insert(0, str(steer))
from rule import decide, stats_of  # noqa: E402  (the fourteenth stop's rule)

root = Path(sys.argv[1])
ENTRIES = {"0.5": (steer / "seeds34_v0.5", "rigid_v0.5_steer_seed4/policy_best.pt"),
           "1.0": (steer / "v1.0", "rigid_speeds/v1.pt"),
           "2.0": (steer / "v2.0", "rigid_speeds/v2.pt")}
out = {}
for v, (folder, entry_name) in ENTRIES.items():
    if not (root / f"v{v}").is_dir():  # sigma/ holds the 2.0 m/s screen only
        continue
    by = {"entry": [r for r in json.loads((folder / "endurance.json").read_text())
                    if r["controller"].endswith(entry_name)]}
    for r in json.loads((root / f"v{v}" / "endurance.json").read_text()):
        by.setdefault(r["controller"], []).append(r)
    seeds = {c: sorted(r["seed"] for r in rs) for c, rs in by.items()}
    assert len(by["entry"]) == 10 and all(s == seeds["entry"] for s in seeds.values())
    stats = stats_of(by, float(v))
    for c in stats:
        stats[c]["seeds"] = seeds[c]
    out[v] = {"entry": entry_name, "stats": stats,
              "replaces_entry": decide(stats, "entry", v)}
(root / "rule.json").write_text(json.dumps(out, indent=1) + "\n")
