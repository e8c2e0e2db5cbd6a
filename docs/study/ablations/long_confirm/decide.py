"""Test C of the twenty-first stop's rule (../rules.md): does a candidate replace its entry?

    python docs/study/ablations/long_confirm/decide.py ENDURANCE.json ENTRY CANDIDATE

ENTRY and CANDIDATE are the controller names as the endurance rows give them. Pools each
one's runs (every speed in the file), then: falls, hours run, falls per hour with the exact
95 % interval, the one-sided exact test that the candidate falls less often (p), mean
|speed - command|, runs ending within 10 degrees of their start heading; and the rule's
answer. Prints a Markdown table and the verdict; exit code 0 either way.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from stoch2_analysis.endurance import fall_rate
from stoch2_analysis.schedule_choice import MARGIN_MPS
from stoch2_analysis.uncertainty import rate_test

P_MAX, HEADING_SLACK_RUNS, HEADING_DEG = 0.1, 2, 10.0


def group(rows: list[dict], name: str) -> dict:
    mine = [r for r in rows if r["controller"] == name]
    if not mine:
        raise SystemExit(f"no runs of {name!r} (controllers: "
                         f"{sorted({r['controller'] for r in rows})})")
    rate = fall_rate(mine)
    return {**rate, "low": rate["per_hour_95"][0], "high": rate["per_hour_95"][1],
            "error": float(np.mean([abs(r["mean_speed_mps"] - r["v_des"]) for r in mine])),
            "heading": sum(abs(r["yaw_drift_deg"]) <= HEADING_DEG for r in mine),
            "fell_at": [r["seconds_run"] for r in mine if r["fell"]]}


def main(argv: list[str]) -> int:
    path, entry, candidate = argv
    rows = json.loads(Path(path).read_text())
    e, c = group(rows, entry), group(rows, candidate)
    p = rate_test(c["falls"], c["hours"], e["falls"], e["hours"])
    print("| | runs | falls (at [s]) | hours | falls per hour [95 %] | mean \\|speed - command\\| "
          "[m/s] | runs within 10° |")
    print("|---|---|---|---|---|---|---|")
    for label, g in (("entry " + entry, e), ("candidate " + candidate, c)):
        at = ", ".join(f"{t:.0f}" for t in g["fell_at"])
        print(f"| {label} | {g['runs']} | {g['falls']} ({at}) | {g['hours']:.2f} | "
              f"{g['per_hour']:.2f} [{g['low']:.2f}, {g['high']:.2f}] | {g['error']:.3f} | "
              f"{g['heading']} |")
    checks = {
        "falls less often (p < 0.1)": c["falls"] < e["falls"] and p < P_MAX,
        "speed error at most the entry's + 0.1 m/s": c["error"] <= e["error"] + MARGIN_MPS,
        "at most 2 fewer runs within 10°": c["heading"] >= e["heading"] - HEADING_SLACK_RUNS}
    print(f"\none-sided exact test, candidate falls less often: p = {p:.3f}")
    for what, ok in checks.items():
        print(f"- {what}: {'yes' if ok else 'no'}")
    print(f"\nverdict: {'REPLACE' if all(checks.values()) else 'KEEP the entry'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
