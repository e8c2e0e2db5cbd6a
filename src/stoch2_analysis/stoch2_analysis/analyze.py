"""Analyse bags: the study's metrics and figures regenerated from logs.

    python -m stoch2_analysis.analyze BAG [BAG ...] --json --out DIR

With --json, one JSON object per bag per line (the evaluation CLI's keys plus stride
length and frequency, peak torque per joint and the settings the run recorded). Writes
PNG plots and report.md into DIR, bags side by side. A truncated bag is analysed as far
as it is readable, with a warning; metrics whose topics are missing are reported as
missing, never as zero.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

import yaml

from stoch2_analysis.bag_reader import BagError, TruncatedBagWarning
from stoch2_analysis.report import write_report
from stoch2_analysis.summary import summarize
from stoch2_analysis.trace import read_trace

SETTINGS_FILE = "stoch2_params.yaml"
"""ros__parameters of the run, saved next to its MCAP file by the bring-up."""


def recorded_settings(bag: Path) -> dict:
    """The run's settings saved with the bag (empty if none)."""
    folder = bag if bag.is_dir() else bag.parent
    path = folder / SETTINGS_FILE
    if not path.is_file():
        return {}
    params = yaml.safe_load(path.read_text()) or {}
    sim = params.get("sim_node", {}).get("ros__parameters", {})
    policy = params.get("policy_node", {}).get("ros__parameters", {})
    return {"controller": policy.get("controller"), "v_des": policy.get("v_des"),
            "spine": sim.get("spine_mode"),
            "seed": sim.get("seed"), "seconds": sim.get("duration_s"),
            "control_dt_s": sim.get("control_dt_s"), "mode": sim.get("mode")}


def analyse(bag: Path) -> tuple[dict, object, list[str]]:
    """Metrics, trace and warnings of one bag."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TruncatedBagWarning)
        trace = read_trace(bag)
    notes = [str(w.message) for w in caught if issubclass(w.category, TruncatedBagWarning)]
    metrics = summarize(trace)
    metrics["falls"] = int(trace.fell)
    metrics.update(bag=str(bag), samples=len(trace.time_s), warnings=notes,
                   settings=recorded_settings(bag))
    return metrics, trace, notes


def _num(value, digits: int) -> str:
    return "missing" if value is None else f"{value:.{digits}f}"


def _label(path: Path, taken: set[str]) -> str:
    label = path.name if path.name != "bag" else path.parent.name
    while label in taken:
        label += "'"
    taken.add(label)
    return label


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bags", nargs="+", type=Path)
    ap.add_argument("--json", action="store_true", help="one JSON object per bag per line")
    ap.add_argument("--out", type=Path, default=Path("runs/analysis"))
    a = ap.parse_args(argv)
    traces, metrics, taken = {}, {}, set()
    for bag in a.bags:
        try:
            m, trace, notes = analyse(bag)
        except (BagError, OSError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        for note in notes:
            print(f"warning: {note}", file=sys.stderr)
        label = _label(bag, taken)
        traces[label], metrics[label] = trace, m
        if a.json:
            print(json.dumps(m))
        else:
            print(f"{label}: speed {_num(m['mean_speed_mps'], 3)} m/s, CoT {_num(m['cot'], 2)}, "
                  f"stride {_num(m['stride_length_m'], 3)} m, falls {m['falls']}")
    report = write_report(traces, metrics, a.out)
    print(f"wrote {report}", file=sys.stderr if a.json else sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
