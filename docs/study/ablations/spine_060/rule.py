"""Apply the seventeenth stop's 0.6 m/s rule (docs/study/ablations/rules.md, "A spine entry at
0.6 m/s from the 0.75 m/s one") to its screen or its validation:

    python docs/study/ablations/spine_060/rule.py screen FOLDER      # 20 runs, writes rule_screen.json
    python docs/study/ablations/spine_060/rule.py validation FOLDER  # 60 runs, writes rule_validation.json

FOLDER/picks/endurance.json holds the picks' rows (run at 0.6 m/s), FOLDER/schedule/
endurance.json the schedule's (`spine_speeds` at a 0.5 m/s command). Speed errors are taken
against 0.5 m/s for both. Statistics as the fourteenth stop's (steer/rule.py's stats_of).
"""
import json
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
sys.path.insert(0, str(here.parent / "steer"))
from rule import stats_of  # noqa: E402  (the fourteenth stop's statistics)

TARGET, ENTRY, GAIN = 0.5, "spine_speeds", 0.10
RUNS = {"screen": 20, "validation": 60}


def main(step: str, folder: Path) -> dict:
    by: dict[str, list] = {}
    for part in ("picks", "schedule"):
        for r in json.loads((folder / part / "endurance.json").read_text()):
            by.setdefault(r["controller"], []).append(r)
    seeds = {c: sorted(r["seed"] for r in rs) for c, rs in by.items()}
    assert all(len(s) == RUNS[step] and s == seeds[ENTRY] for s in seeds.values()), seeds
    stats = stats_of(by, TARGET)
    e = stats[ENTRY]
    for c, s in stats.items():
        if c != ENTRY:
            s["eligible"] = bool(s["falls"] <= e["falls"] and s["error_mps"] <= e["error_mps"] - GAIN
                                 and s["within_10deg"] >= e["within_10deg"])
    eligible = [c for c, s in stats.items() if s.get("eligible")]
    best = min(eligible, key=lambda c: (stats[c]["falls"], stats[c]["error_mps"])) if eligible else None
    key = "to_validation" if step == "screen" else "becomes_entry"
    print(f"== {step}: {key}: {best}")
    for c, s in stats.items():
        print(f"  {c}: falls {s['falls']}/{s['runs']}, |speed - 0.5| {s['error_mps']:.3f}, within 10 deg "
              f"{s['within_10deg']}, max |drift| {s['max_abs_drift_deg']:.1f}, "
              f"eligible {s.get('eligible', '-')}")
    out = {"stats": stats, key: best}
    (here / f"rule_{step}.json").write_text(json.dumps(out, indent=1) + "\n")
    return out


if __name__ == "__main__":
    main(sys.argv[1], Path(sys.argv[2]))
