"""The twenty-third stop's rule for ensembled spine entries (../rules.md, "Ensembled entries
for the speeds that fall"): the screen's choice per command, and the confirmation's test.

    python docs/study/ablations/ensembles/decide.py screen
    python docs/study/ablations/ensembles/decide.py confirm COMMAND ENDURANCE.json CANDIDATE

The reference at each command is the released spine schedule's pooled 300 s record there
(the sources of ../../fall_rates_stop22/pool.py, runs at that command). Each group is summed
with long_confirm/decide.py's `group` (falls, hours, falls per hour with the exact 95 %
interval, mean |speed - command|, runs within 10 degrees). Prints Markdown tables and the
answer; exit code 0 either way.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

from stoch2_analysis.uncertainty import rate_test

here = Path(__file__).resolve().parent


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


long_confirm = _load("long_confirm_decide", here.parent / "long_confirm" / "decide.py")
spine_v05_long = _load("spine_v05_long_decide", here.parent / "spine_v05_long" / "decide.py")
pool = _load("fall_rates_pool", here.parents[1] / "fall_rates_stop22" / "pool.py")

RECORD = "spine_speeds (pooled record)"
SCREEN = {2.0: ("screen_v2.0", 2), 0.5: ("screen_v0.5", 1)}  # folder, most falls to go on
SPEED_SLACK_MPS = 0.1   # a candidate's mean |speed - command| at most the record's + this
HEADING_SLACK = 0.10    # and its share of runs within 10 degrees at most this below the record's
P_MAX = long_confirm.P_MAX  # 0.1, as test C


def record(command: float) -> list[dict]:
    """The released spine schedule's pooled 300 s runs at `command`, relabelled."""
    rows = [r for r in pool.pooled()["spine"] if r["v_des"] == command]
    return [{**r, "controller": RECORD} for r in rows]


def _table(groups: dict[str, dict]) -> None:
    spine_v05_long._table(groups, "command")


def choose(rows: list[dict], command: float, what: str = "every run") -> tuple[str, bool]:
    """A screen's choice at `command`: the candidate with the fewest falls (ties: the smaller
    mean |speed - command|), and whether it goes on (at most SCREEN's falls for the command,
    speed error at most the record's + SPEED_SLACK_MPS). Prints the table and the answer."""
    most = SCREEN[command][1]
    if any(r["v_des"] != command or r["seconds"] != 300 for r in rows):
        raise SystemExit(f"{what} must be 300 s at {command:g} m/s")
    names = sorted({r["controller"] for r in rows})
    ref = long_confirm.group(record(command), RECORD)
    groups = {RECORD: ref, **{n: long_confirm.group(rows, n) for n in names}}
    _table(groups)
    best = min(names, key=lambda n: (groups[n]["falls"], groups[n]["error"]))
    b = groups[best]
    goes_on = b["falls"] <= most and b["error"] <= ref["error"] + SPEED_SLACK_MPS
    print(f"\nfewest falls: {Path(best).name} ({b['falls']}; at most {most} to go on; "
          f"speed error {b['error']:.3f} against the record's {ref['error']:.3f} + "
          f"{SPEED_SLACK_MPS}); goes on to the confirmation: {'yes' if goes_on else 'no'}")
    return best, goes_on


def screen() -> dict:
    out = {}
    for command, (folder, _) in SCREEN.items():
        rows = json.loads((here / folder / "endurance.json").read_text())
        print(f"\n### {command:g} m/s\n")
        best, goes_on = choose(rows, command, f"{folder}: every run")
        out[command] = {"best": best, "to_confirmation": goes_on}
    return out


def confirm(command: float, rows: list[dict], candidate: str) -> dict:
    mine = [r for r in rows if r["controller"] == candidate]
    if not mine or any(r["v_des"] != command or r["seconds"] != 300 for r in mine):
        raise SystemExit(f"need 300 s runs of {candidate!r} at {command:g} m/s")
    e, c = long_confirm.group(record(command), RECORD), long_confirm.group(mine, candidate)
    _table({RECORD: e, candidate: c})
    p = rate_test(c["falls"], c["hours"], e["falls"], e["hours"])
    share = {k: g["heading"] / g["runs"] for k, g in (("e", e), ("c", c))}
    checks = {
        f"falls less often than the record (p = {p:.3f} < {P_MAX})": p < P_MAX,
        f"mean |speed - command| at most the record's + {SPEED_SLACK_MPS} m/s":
            c["error"] <= e["error"] + SPEED_SLACK_MPS,
        f"share of runs within 10° at most {HEADING_SLACK:.0%} below the record's "
        f"({share['c']:.0%} against {share['e']:.0%})":
            share["c"] >= share["e"] - HEADING_SLACK}
    adopted = spine_v05_long.verdict(checks, "ADOPT the candidate")
    return {"adopted": adopted, "p": p}


def main(argv: list[str]) -> int:
    if argv[:1] == ["screen"]:
        screen()
    elif argv[:1] == ["confirm"] and len(argv) == 4:
        confirm(float(argv[1]), json.loads(Path(argv[2]).read_text()), argv[3])
    else:
        raise SystemExit(__doc__)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
