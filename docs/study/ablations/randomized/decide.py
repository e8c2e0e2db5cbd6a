"""The twenty-third stop's rule for domain randomisation of the spine's 2.0 m/s entry
(../rules.md, "Domain randomisation for the spine's 2.0 m/s entry"): the screen's choice and
the confirmation's test, both against the released schedule's pooled 300 s record at 2.0 m/s,
as ../ensembles/decide.py does them.

    python docs/study/ablations/randomized/decide.py screen screen/endurance.json
    python docs/study/ablations/randomized/decide.py confirm confirm/endurance.json CANDIDATE

`screen` prints the table, the choice, and the chosen controller's name on its last line
(`next: NAME` or `next: none`). Exit code 0 either way.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("ensembles_decide",
                                               here.parent / "ensembles" / "decide.py")
ensembles = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ensembles)

COMMAND = 2.0
MOST_FALLS = 2  # in the screen's 10 runs, to go on


def screen(rows: list[dict]) -> str | None:
    if any(r["v_des"] != COMMAND or r["seconds"] != 300 for r in rows):
        raise SystemExit(f"every run must be 300 s at {COMMAND:g} m/s")
    group = ensembles.long_confirm.group
    names = sorted({r["controller"] for r in rows})
    ref = group(ensembles.record(COMMAND), ensembles.RECORD)
    groups = {ensembles.RECORD: ref, **{n: group(rows, n) for n in names}}
    ensembles._table(groups)
    best = min(names, key=lambda n: (groups[n]["falls"], groups[n]["error"]))
    b = groups[best]
    goes_on = (b["falls"] <= MOST_FALLS
               and b["error"] <= ref["error"] + ensembles.SPEED_SLACK_MPS)
    print(f"\nfewest falls: {Path(best).name} ({b['falls']}; at most {MOST_FALLS} to go on; "
          f"speed error {b['error']:.3f} against the record's {ref['error']:.3f} + "
          f"{ensembles.SPEED_SLACK_MPS}); goes on to the confirmation: "
          f"{'yes' if goes_on else 'no'}")
    print(f"next: {best if goes_on else 'none'}")
    return best if goes_on else None


def main(argv: list[str]) -> int:
    if argv[:1] == ["screen"] and len(argv) == 2:
        screen(json.loads(Path(argv[1]).read_text()))
    elif argv[:1] == ["confirm"] and len(argv) == 3:
        ensembles.confirm(COMMAND, json.loads(Path(argv[1]).read_text()), argv[2])
    else:
        raise SystemExit(__doc__)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
