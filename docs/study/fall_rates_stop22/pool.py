"""Falls per hour of the speed schedules as released, pooled over every 300 s run of their
released entries at 0.5-2.0 m/s (twenty-second stop):

    python docs/study/fall_rates_stop22/pool.py

Each source below names an endurance.json file and, per controller label in it, which
schedule it counts for; the runs of a replaced entry (the old rigid 0.5 m/s one) are left
out. A released entry run alone as a policy file counts as the schedule at its speed: the
two give the same run to the last digit (checked for the 0.75 m/s entry, twenty-first stop).
Prints each schedule's falls, hours and falls per hour with the exact 95 % interval, per
speed and pooled, and the one-sided exact test that the rigid schedule falls less often.

The spine's 2.0 m/s runs (and its 1.5 m/s ones, which blend the 2.0 m/s entry) are of the
entry released until the twenty-third stop, whose bytes are now
docs/study/policies/headline/spine7_v2.0_seed2.pt; the ensembles' and the domain-randomisation
rules of that stop use this pool as the old entry's record. Likewise its 0.5 m/s runs are of
the 0.75 m/s entry released until the twenty-fourth stop (now
docs/study/policies/spine_075/spine7_v0.75_vn_seed2.pt), that stop's rule's record.
"""

from __future__ import annotations

import json
from pathlib import Path

from stoch2_analysis.endurance import fall_rate
from stoch2_analysis.uncertainty import rate_test

ROOT = Path(__file__).resolve().parents[3]
S = "src/stoch2_policy/stoch2_policy/policies/"
A = "docs/study/ablations/"
# (file, controller label, schedule, speeds counted)
SOURCES = [
    ("docs/study/endurance_long_stop17", "spine_speeds", "spine", (0.5, 1.0, 1.5, 2.0)),
    ("docs/study/endurance_long_stop20", "spine_speeds", "spine", (0.5, 1.0, 1.5, 2.0)),
    (A + "long_episodes/eval_spine", "spine_speeds_v2_parent.pt", "spine", (2.0,)),
    (A + "long_confirm/spine", "spine_speeds", "spine", (1.5, 2.0)),
    (A + "long_episodes_v075/screen", S + "spine_speeds/v0.75.pt", "spine", (0.75,)),
    (A + "long_episodes_v2_fitted/screen", S + "spine_speeds/v2.pt", "spine", (2.0,)),
    (A + "spine_v05_long/screen", "spine_speeds", "spine", (0.5,)),
    (A + "spine_v05_long/confirm", "spine_speeds", "spine", (0.5,)),
    ("docs/study/fall_rates_stop22/more", "spine_speeds", "spine", (0.5, 1.0, 1.5, 2.0)),
    # rigid: its 0.5 m/s entry since the twenty-first stop is the long-episode seed-0 pick
    ("docs/study/endurance_long_stop17", "rigid_speeds", "rigid", (1.0, 1.5, 2.0)),
    ("docs/study/endurance_long_stop20", "rigid_speeds", "rigid", (1.0, 1.5, 2.0)),
    (A + "long_episodes/eval_rigid", "rigid_v0.5_long_seed0.pt", "rigid", (0.5,)),
    (A + "long_confirm/rigid", A + "long_confirm/rigid_speeds_candidate.schedule.json",
     "rigid", (0.5,)),
    ("docs/study/fall_rates_stop22/more", "rigid_speeds", "rigid", (0.5, 1.0, 1.5, 2.0)),
]


def pooled() -> dict[str, list[dict]]:
    runs: dict[str, list[dict]] = {"spine": [], "rigid": []}
    for folder, label, schedule, speeds in SOURCES:
        rows = json.loads((ROOT / folder / "endurance.json").read_text())
        mine = [r for r in rows if r["controller"] == label and r["v_des"] in speeds]
        if not mine or any(r["seconds"] != 300 for r in mine):
            raise SystemExit(f"{folder}: no 300 s runs of {label!r} at {speeds}")
        runs[schedule] += mine
    return runs


def _line(what: str, rows: list[dict]) -> str:
    r = fall_rate(rows)
    low, high = r["per_hour_95"]
    return (f"| {what} | {r['runs']} | {r['hours']:.2f} | {r['falls']} | "
            f"{r['per_hour']:.2f} [{low:.2f}, {high:.2f}] |")


def main() -> None:
    runs = pooled()
    print("| schedule, speed | runs of 300 s | hours | falls | falls per hour [95 %] |")
    print("|---|---|---|---|---|")
    for name, rows in runs.items():
        for v in sorted({r["v_des"] for r in rows}):
            print(_line(f"{name}_speeds, {v:g} m/s", [r for r in rows if r["v_des"] == v]))
        print(_line(f"**{name}_speeds, 0.5-2.0 m/s**", rows))
    s, g = fall_rate(runs["spine"]), fall_rate(runs["rigid"])
    p = rate_test(g["falls"], g["hours"], s["falls"], s["hours"])
    print(f"\none-sided exact test that rigid falls less often than spine: p = {p:.3f}")


if __name__ == "__main__":
    main()
