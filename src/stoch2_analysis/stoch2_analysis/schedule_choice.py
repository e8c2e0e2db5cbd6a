"""Re-choose a speed schedule's entries from a screen of long runs.

The rule of docs/study/ablations/rules.md (eleventh stop): each candidate, a fixed-speed
policy file, ran the same seeds (`endurance --controllers FILE ... --speeds 1.0`; a
fixed-speed policy's run does not depend on the command). For each speed V, among the
candidates whose mean |speed - V| over their runs is at most the entry's + `margin`, the
one with the fewest falls; a tie goes to the entry if it is among the tied, else to the
lowest mean |speed - V|. The entry at V is the schedule's policy for a command V, found
among the candidates by its bytes (the released entries are copies of files in the pool).

    python -m stoch2_analysis.schedule_choice runs/screen/endurance.json \\
        --schedule spine_speeds --speeds 0.5 1 1.5 2 --out runs/screen/choice.json

A choice other than the entry is then validated on other seeds (the rule's second half).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from collections import defaultdict
from pathlib import Path

MARGIN_MPS = 0.10  # [m/s] how much larger a candidate's speed error may be than the entry's


def tally(rows: list[dict], speed: float) -> dict[str, tuple[int, float]]:
    """(falls, mean |speed - `speed`|) of each controller's runs in endurance rows."""
    runs = defaultdict(list)
    for row in rows:
        runs[row["controller"]].append(row)
    return {name: (sum(bool(r["fell"]) for r in rs),
                   sum(abs(r["mean_speed_mps"] - speed) for r in rs) / len(rs))
            for name, rs in runs.items()}


def choose(rows: list[dict], entries: dict[float, str],
           margin: float = MARGIN_MPS) -> dict[float, dict]:
    """The rule's choice at each speed of `entries` (speed -> the entry's controller name in
    `rows`); ValueError naming an entry the screen did not run."""
    out = {}
    for speed, entry in sorted(entries.items()):
        stats = tally(rows, speed)
        if entry not in stats:
            raise ValueError(f"the entry for {speed:g} m/s, {entry}, is not in the screen")
        limit = stats[entry][1] + margin + 1e-12
        eligible = {name: s for name, s in stats.items() if s[1] <= limit}
        fewest = min(falls for falls, _ in eligible.values())
        tied = [name for name, (falls, _) in eligible.items() if falls == fewest]
        pick = entry if entry in tied else min(tied, key=lambda name: eligible[name][1])
        out[speed] = {"entry": entry, "entry_falls": stats[entry][0],
                      "entry_err": round(stats[entry][1], 3), "choice": pick,
                      "choice_falls": eligible[pick][0],
                      "choice_err": round(eligible[pick][1], 3), "eligible": len(eligible),
                      "runs": sum(r["controller"] == pick for r in rows)}
    return out


def _digest(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def schedule_entries(schedule: str, speeds: list[float], candidates: list[str]
                     ) -> dict[float, str]:
    """For each speed, the candidate whose bytes are the schedule's policy at that command;
    ValueError when none is."""
    from stoch2_policy.controllers import make_controller
    from stoch2_policy.schedule import Ensemble, Interpolated

    controller = make_controller(schedule)
    by_digest = {_digest(Path(c)): c for c in candidates}
    entries = {}
    for speed in speeds:
        controller.set_command(speed)
        entry = controller.entries[controller.v_des]
        if isinstance(entry, Interpolated):
            raise ValueError(f"{schedule} at {speed:g} m/s runs an interpolated entry "
                             f"({entry.describe(controller.policies)}), not one policy file")
        if isinstance(entry, Ensemble):
            raise ValueError(f"{schedule} at {speed:g} m/s runs an ensemble ({entry.name}), "
                             "not one policy file")
        file = entry.name
        entry = by_digest.get(_digest(file))
        if entry is None:
            raise ValueError(f"{schedule} at {speed:g} m/s runs {file}, which is not among "
                             "the screen's candidates")
        entries[speed] = entry
    return entries


def table(choices: dict[float, dict]) -> list[str]:
    """The choices as a Markdown table."""
    rows = ["| speed [m/s] | entry: falls, error [m/s] | choice | choice: falls, error | "
            "eligible |", "|---|---|---|---|---|"]
    for speed, c in choices.items():
        same = c["choice"] == c["entry"]
        rows.append(f"| {speed:g} | {c['entry_falls']}, {c['entry_err']:.2f} | "
                    f"{'the entry' if same else c['choice']} | {c['choice_falls']}, "
                    f"{c['choice_err']:.2f} | {c['eligible']} |")
    return rows


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("screen", type=Path, help="endurance.json of the candidates' runs")
    ap.add_argument("--schedule", required=True, help="released schedule name or file")
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.5, 1.0, 1.5, 2.0])
    ap.add_argument("--margin", type=float, default=MARGIN_MPS,
                    help="m/s a choice's speed error may exceed the entry's")
    ap.add_argument("--out", type=Path, help="write the choices as JSON here")
    a = ap.parse_args(argv)
    try:
        rows = json.loads(a.screen.read_text())
        candidates = sorted({r["controller"] for r in rows})
        choices = choose(rows, schedule_entries(a.schedule, a.speeds, candidates), a.margin)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        print(f"error: {a.screen}: {exc}", file=sys.stderr)
        return 2
    print("\n".join(table(choices)))
    if a.out:
        a.out.write_text(json.dumps({f"{v:g}": c for v, c in choices.items()}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
