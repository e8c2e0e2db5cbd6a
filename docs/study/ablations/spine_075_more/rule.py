"""Apply the seventeenth stop's rule (docs/study/ablations/rules.md, "Four more seeds of the
0.75 m/s spine entry") to its screen or its validation:

    python docs/study/ablations/spine_075_more/rule.py screen FOLDER      # 20 runs, writes rule_screen.json
    python docs/study/ablations/spine_075_more/rule.py validation FOLDER  # 60 runs, writes rule_validation.json

FOLDER holds the endurance.json of the step; the schedule's rows are those of `spine_speeds`.
Statistics as the fourteenth stop's (steer/rule.py's stats_of, unchanged). `load` and
`conclude` serve the stop's other rule too (spine_060/rule.py).
"""
import json
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
sys.path.insert(0, str(here.parent / "steer"))
from rule import stats_of  # noqa: E402  (the fourteenth stop's statistics)

V, ENTRY, MARGIN = 0.75, "spine_speeds", 0.05
RUNS = {"screen": 20, "validation": 60}


def load(files: list[Path], runs: int, target: float) -> dict:
    """Per controller the stats of its rows in `files`, each on the schedule's `runs` seeds."""
    by: dict[str, list] = {}
    for f in files:
        for r in json.loads(f.read_text()):
            by.setdefault(r["controller"], []).append(r)
    seeds = {c: sorted(r["seed"] for r in rs) for c, rs in by.items()}
    assert all(len(s) == runs and s == seeds[ENTRY] for s in seeds.values()), seeds
    return stats_of(by, target)


def conclude(stats: dict, eligible, key: str, out: Path, error_label: str) -> dict:
    """Mark each pick eligible(pick stats, schedule stats) or not, choose the fewest falls then
    the smallest speed error among the eligible, print it all and write it to `out`."""
    e = stats[ENTRY]
    for c, s in stats.items():
        if c != ENTRY:
            s["eligible"] = bool(eligible(s, e))
    chosen = [c for c, s in stats.items() if s.get("eligible")]
    best = min(chosen, key=lambda c: (stats[c]["falls"], stats[c]["error_mps"])) if chosen else None
    print(f"== {out.stem}: {key}: {best}")
    for c, s in stats.items():
        print(f"  {c}: falls {s['falls']}/{s['runs']}, {error_label} {s['error_mps']:.3f}, within "
              f"10 deg {s['within_10deg']}, max |drift| {s['max_abs_drift_deg']:.1f}, "
              f"eligible {s.get('eligible', '-')}")
    result = {"stats": stats, key: best}
    out.write_text(json.dumps(result, indent=1) + "\n")
    return result


def main(step: str, folder: Path) -> dict:
    stats = load([folder / "endurance.json"], RUNS[step], V)

    def eligible(s: dict, e: dict) -> bool:
        fewer = s["falls"] < e["falls"] if step == "validation" else s["falls"] <= e["falls"]
        return (fewer and s["error_mps"] <= e["error_mps"] + MARGIN
                and s["within_10deg"] >= e["within_10deg"])

    key = "to_validation" if step == "screen" else "replaces_entry"
    return conclude(stats, eligible, key, here / f"rule_{step}.json", "error")


if __name__ == "__main__":
    main(sys.argv[1], Path(sys.argv[2]))
