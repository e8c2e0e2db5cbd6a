"""Compare runs through the graph with the same runs in-process, to the last digit.

    python compare_graph.py --in-process A/endurance.json [B/endurance.json ...] \
        --graph G/endurance.json [H/endurance.json ...]

Rows are matched on (controller, command, start seed); for each graph row it prints the
fields that differ from its in-process row (fell, seconds run, mean speed, yaw drift, all as
written, without rounding), and a count of the rows that are equal in all of them. Exit code
1 if any graph row differs or has no in-process row.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

FIELDS = ("fell", "seconds_run", "mean_speed_mps", "yaw_drift_deg")


def _rows(files: list[Path], graph: bool) -> dict[tuple, dict]:
    out = {}
    for f in files:
        for r in json.loads(f.read_text()):
            if bool(r.get("graph")) == graph:
                out[(r["controller"], r["v_des"], r["seed"])] = r
    return out


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--in-process", type=Path, nargs="+", required=True)
    ap.add_argument("--graph", type=Path, nargs="+", required=True)
    a = ap.parse_args(argv)
    inproc, graph = _rows(a.in_process, False), _rows(a.graph, True)
    equal = 0
    for key, g in sorted(graph.items()):
        i = inproc.get(key)
        if i is None:
            print(f"{key}: no in-process row")
            continue
        diff = {f: (i.get(f), g.get(f)) for f in FIELDS if i.get(f) != g.get(f)}
        if diff:
            print(f"{key}: differs (in-process, graph): {diff}")
        else:
            equal += 1
    print(f"{equal} of {len(graph)} graph rows equal their in-process rows in "
          f"{', '.join(FIELDS)}")
    return 0 if equal == len(graph) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
