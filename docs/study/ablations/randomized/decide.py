"""The rules for domain randomisation of a spine schedule entry (../rules.md, "Domain
randomisation for the spine's 2.0 m/s entry", twenty-third stop, and "... 0.75 m/s entry",
twenty-fourth stop): the screen's choice and the confirmation's test, both against the
released schedule's pooled 300 s record at the command, as ../ensembles/decide.py does them.

    python decide.py screen screen/endurance.json [COMMAND]
    python decide.py confirm confirm/endurance.json CANDIDATE [COMMAND]

COMMAND is 2.0 m/s (the default, the twenty-third stop's rule) or 0.5 m/s (the 0.75 m/s
entry's commands); a candidate goes on from the screen's 10 runs with at most 2 or 1 falls.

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


def screen(rows: list[dict], command: float = 2.0) -> str | None:
    """The screen's choice (../ensembles/decide.py `choose`, with its falls allowed per
    command); prints `next: NAME` or `next: none` last."""
    if command not in ensembles.SCREEN:
        raise SystemExit(f"no rule for a {command:g} m/s command "
                         f"(rules: {sorted(ensembles.SCREEN)})")
    best, goes_on = ensembles.choose(rows, command)
    print(f"next: {best if goes_on else 'none'}")
    return best if goes_on else None


def main(argv: list[str]) -> int:
    if argv[:1] == ["screen"] and len(argv) in (2, 3):
        screen(json.loads(Path(argv[1]).read_text()), float(argv[2]) if len(argv) == 3 else 2.0)
    elif argv[:1] == ["confirm"] and len(argv) in (3, 4):
        command = float(argv[3]) if len(argv) == 4 else 2.0
        ensembles.confirm(command, json.loads(Path(argv[1]).read_text()), argv[2])
    else:
        raise SystemExit(__doc__)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
