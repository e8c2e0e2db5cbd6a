"""The table and the side-by-side learning curves of a sweep's runs."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from stoch2_policy.checks import check_score
from stoch2_policy.curves import draw_speed, read_curve

COLUMNS = ("run", "status", "seed", "env_steps", "wall_h", "env_steps_per_s",
           "final_check", "final_fell", "best_check", "best_update", "settings")


def _check_text(row: dict | None) -> str:
    if row is None:
        return ""
    if row.get("eval_speeds"):
        return f"error {row['eval_track_error_mps']} m/s ({row['eval_speeds']})"
    return f"{row['eval_speed_mps']} m/s"


def summarize_run(run, folder: Path) -> dict:
    """One table row: settings, budget, wall time, the last check and the best one."""
    from stoch2_policy.sweep import run_status

    rows = read_curve(folder / "curve.csv")
    checks = [r for r in rows if r.get("eval_speed_mps") or r.get("eval_speeds")]
    v_des = float(run.settings.get("v_des", 2.0))
    best = min(checks, key=lambda r: check_score(r, v_des), default=None)
    if best is not None and not math.isfinite(check_score(best, v_des)):
        best = None
    provenance = folder / "provenance.json"
    wall_s = (json.loads(provenance.read_text())["wall_s"] if provenance.is_file()
              else float(rows[-1]["wall_s"]) if rows else 0.0)
    steps = int(rows[-1]["env_steps"]) if rows else 0
    return {"run": run.name, "status": run_status(folder, run.steps),
            "seed": run.settings.get("seed", 0), "env_steps": steps,
            "wall_h": round(wall_s / 3600, 3),
            "env_steps_per_s": round(steps / wall_s, 1) if wall_s else "",
            "final_check": _check_text(checks[-1] if checks else None),
            "final_fell": checks[-1].get("eval_fell", "") if checks else "",
            "best_check": _check_text(best), "best_update": best["update"] if best else "",
            "settings": json.dumps(run.settings, sort_keys=True)}


def write_report(runs: list, out: Path) -> list[Path]:
    """OUT/sweep.csv, sweep.md and curves.png; returns the paths."""
    out.mkdir(parents=True, exist_ok=True)
    rows = [summarize_run(run, out / run.name) for run in runs]
    with (out / "sweep.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    lines = ["| " + " | ".join(COLUMNS[:-1]) + " |", "|" + "---|" * (len(COLUMNS) - 1)]
    lines += ["| " + " | ".join(str(r[c]) for c in COLUMNS[:-1]) + " |" for r in rows]
    (out / "sweep.md").write_text(f"# Sweep: {len(runs)} runs\n\n" + "\n".join(lines) + "\n")
    plot_curves(runs, out, out / "curves.png")
    return [out / "sweep.md", out / "sweep.csv", out / "curves.png"]


def plot_curves(runs: list, out: Path, png: Path) -> None:
    """Every run's learning curve in its own panel, side by side, on shared axes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = min(4, max(1, len(runs)))
    nrows = math.ceil(len(runs) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(3.6 * cols, 2.8 * nrows), sharex=True,
                             sharey=True, squeeze=False)
    for ax, run in zip(axes.flat, runs, strict=False):
        rows = read_curve(out / run.name / "curve.csv")
        if rows:
            draw_speed(ax, rows)
        ax.set_title(run.name, fontsize=8)
    for ax in list(axes.flat)[len(runs):]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=7,
                   title="x: the check fell", title_fontsize=7)
    fig.tight_layout(rect=(0, 0.08 if handles else 0, 1, 1))
    fig.savefig(png, dpi=90)
    plt.close(fig)

