"""The twenty-second stop's rule for a spine entry at 0.5 m/s (../rules.md, "A spine entry at
0.5 m/s trained on 60 s episodes"): the screen's choice, and test N of the confirmation.

    python docs/study/ablations/spine_v05_long/decide.py screen ENDURANCE.json
    python docs/study/ablations/spine_v05_long/decide.py confirm ENDURANCE.json CANDIDATE

ENDURANCE.json holds 300 s runs at 0.5 m/s of the released schedule (`spine_speeds`) and of
candidate schedules (the released one with a pick as its 0.5 m/s entry). Each controller's
runs are pooled with long_confirm/decide.py's `group` (falls, hours, falls per hour with the
exact 95 % interval, mean |speed - command|, runs within 10 degrees). Prints a Markdown table
and the answer; exit code 0 either way.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("long_confirm_decide",
                                               here.parent / "long_confirm" / "decide.py")
long_confirm = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(long_confirm)

RELEASED = "spine_speeds"
SPEED_GAIN_MPS = 0.15   # the candidate's |speed - 0.5| must be this much below the released one's
SCREEN_SLACK_FALLS = 1  # the screen lets through a pick that fell at most this many times more
HEADING_SLACK_RUNS = long_confirm.HEADING_SLACK_RUNS  # the same 2 runs as test C


def _table(groups: dict[str, dict], command: str = "0.5") -> None:
    print("| controller | runs | falls (at [s]) | hours | falls per hour [95 %] | "
          f"mean \\|speed - {command}\\| [m/s] | runs within 10° |")
    print("|---|---|---|---|---|---|---|")
    for name, g in groups.items():
        at = ", ".join(f"{t:.1f}" for t in g["fell_at"])
        print(f"| `{Path(name).name}` | {g['runs']} | {g['falls']} ({at}) | {g['hours']:.2f} | "
              f"{g['per_hour']:.2f} [{g['low']:.2f}, {g['high']:.2f}] | {g['error']:.3f} | "
              f"{g['heading']} |")


def screen(rows: list[dict]) -> dict:
    names = [RELEASED] + sorted({r["controller"] for r in rows} - {RELEASED})
    groups = {n: long_confirm.group(rows, n) for n in names}
    _table(groups)
    e = groups[RELEASED]
    fast = {n: g for n, g in groups.items()
            if n != RELEASED and g["error"] <= e["error"] - SPEED_GAIN_MPS}
    best = min(fast, key=lambda n: (fast[n]["falls"], fast[n]["error"])) if fast else None
    goes_on = best is not None and fast[best]["falls"] <= e["falls"] + SCREEN_SLACK_FALLS
    print(f"\npicks at least {SPEED_GAIN_MPS} m/s nearer 0.5 m/s than the released schedule: "
          f"{[Path(n).name for n in fast] or 'none'}")
    print(f"fewest falls among them: {Path(best).name if best else 'none'}; "
          f"goes on to the confirmation: {'yes' if goes_on else 'no'}")
    return {"best": best, "to_confirmation": goes_on}


def confirm(rows: list[dict], candidate: str) -> dict:
    e, c = long_confirm.group(rows, RELEASED), long_confirm.group(rows, candidate)
    _table({RELEASED: e, candidate: c})
    checks = {
        "falls no more often (count against count)": c["falls"] <= e["falls"],
        f"|speed - 0.5| at least {SPEED_GAIN_MPS} m/s below the released schedule's":
            c["error"] <= e["error"] - SPEED_GAIN_MPS,
        f"at most {HEADING_SLACK_RUNS} fewer runs within 10°":
            c["heading"] >= e["heading"] - HEADING_SLACK_RUNS}
    added = verdict(checks, "ADD the candidate as the 0.5 m/s entry")
    return {"added": added, **checks}


def verdict(checks: dict[str, bool], yes: str) -> bool:
    """Print each check and the verdict (`yes` when every check holds); whether they do."""
    print()
    for what, ok in checks.items():
        print(f"- {what}: {'yes' if ok else 'no'}")
    passed = all(checks.values())
    print(f"\nverdict: {yes if passed else 'no change'}")
    return passed


def main(argv: list[str]) -> int:
    step, path, *rest = argv
    rows = json.loads(Path(path).read_text())
    if any(r["v_des"] != 0.5 for r in rows):
        raise SystemExit(f"{path}: every run must be at a 0.5 m/s command "
                         f"(found {sorted({r['v_des'] for r in rows})})")
    if step == "screen":
        screen(rows)
    elif step == "confirm":
        confirm(rows, rest[0])
    else:
        raise SystemExit(f"unknown step {step!r}: screen or confirm")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
