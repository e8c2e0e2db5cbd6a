"""Periodic deterministic checks of a training run, and how a check is scored.

A check runs the deterministic policy for `CHECK_SECONDS` from a fixed reset (seed
workers.CHECK_SEED): at v_des for a fixed-speed run, at each of `EVAL_COMMANDS` for a
speed-conditioned one. The curve records the speed reached (up to the fall, if any) and,
in its own column, how many of the check's episodes fell.
"""

from __future__ import annotations

import numpy as np

EVAL_COMMANDS = (0.5, 1.5, 2.5)  # [m/s] commands a speed-conditioned run is checked at
TRACK_TARGET_MPS = 0.25  # a speed-conditioned run "reaches its target" at this mean error
CHECK_SECONDS = 5.0  # [s] length of a periodic check
CHECK_FIELDS = ("eval_speed_mps", "eval_fell", "eval_track_error_mps", "eval_speeds")


def check_commands(v_des: float, speed_command: bool) -> list[float]:
    """Commands a run is checked at."""
    return list(EVAL_COMMANDS) if speed_command else [v_des]


def summarize_check(results: list[dict], v_des: float, speed_command: bool) -> dict:
    """Curve fields of a check from its episodes (workers.RolloutRunner.check results);
    "reached" says whether the target was met (and nothing fell)."""
    fell = sum(r["fell"] for r in results)
    row = {"eval_fell": fell}
    if not speed_command:
        speed = results[0]["speed_mps"]
        row["eval_speed_mps"] = round(speed, 3)
        return {**row, "reached": speed >= v_des and not fell}
    error = float(np.mean([abs(r["speed_mps"] - r["v_des"]) for r in results]))
    row["eval_track_error_mps"] = round(error, 3)
    row["eval_speeds"] = ";".join(f"{r['v_des']:g}:{r['speed_mps']:.3f}" for r in results)
    return {**row, "reached": error <= TRACK_TARGET_MPS and not fell}


def check_score(row: dict, v_des: float) -> float:
    """Score of a curve row's check, lower is better: the speed error [m/s]; infinite for
    a check that fell or a row without a check. Curves written before the eval_fell
    column marked a fall by a speed of 0.0, which is read the same way."""
    if row.get("eval_fell") not in (None, ""):
        if int(float(row["eval_fell"])) > 0:
            return np.inf
    elif _legacy_fall(row):
        return np.inf
    if row.get("eval_speeds"):
        return float(row["eval_track_error_mps"])
    if row.get("eval_speed_mps") not in (None, ""):
        return abs(float(row["eval_speed_mps"]) - v_des)
    return np.inf


def _legacy_fall(row: dict) -> bool:
    if row.get("eval_speeds"):
        return any(float(item.split(":")[1]) == 0.0 for item in row["eval_speeds"].split(";"))
    return row.get("eval_speed_mps") not in (None, "") and float(row["eval_speed_mps"]) == 0.0
