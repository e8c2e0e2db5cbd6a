"""Learning-curve plots of training runs: one run, or several side by side (sweeps)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np


def read_curve(csv_path: Path) -> list[dict]:
    """Rows of a curve.csv (empty if the file does not exist)."""
    if not csv_path.is_file():
        return []
    with csv_path.open() as f:
        return list(csv.DictReader(f))


def check_points(rows: list[dict]) -> dict[float | None, list[tuple[float, float, bool]]]:
    """{command (None for a fixed-speed run): [(M env steps, speed, fell?), ...]}."""
    out: dict[float | None, list] = {}
    for r in rows:
        steps, fell = float(r["env_steps"]) / 1e6, r.get("eval_fell") not in (None, "", "0")
        if r.get("eval_speed_mps"):
            out.setdefault(None, []).append((steps, float(r["eval_speed_mps"]), fell))
        for item in filter(None, (r.get("eval_speeds") or "").split(";")):
            v, speed = item.split(":")
            out.setdefault(float(v), []).append((steps, float(speed), fell))
    return out


def draw_speed(ax, rows: list[dict], label: str = "") -> None:
    """Training speed and the checks' speeds against env steps on `ax` (falls as x)."""
    steps = np.array([float(r["env_steps"]) for r in rows]) / 1e6
    ax.plot(steps, [float(r["speed_mps"]) for r in rows], lw=1, alpha=0.6,
            label=f"{label} training (stochastic)".strip())
    for v_des, points in check_points(rows).items():
        s, v, fell = (np.array(x) for x in zip(*points, strict=True))
        name = "check (deterministic, 5 s)" if v_des is None else f"check at {v_des:g} m/s"
        line, = ax.plot(s, v, "o-", ms=3, label=f"{label} {name}".strip())
        ax.plot(s[fell], v[fell], "x", color="k", ms=7)
        if v_des is not None:
            ax.axhline(v_des, color=line.get_color(), ls=":", lw=1)
    ax.set_xlabel("environment steps [millions]")
    ax.set_ylabel("forward speed [m/s]")
    ax.grid(alpha=0.3)


def plot_curve(csv_path: Path, png_path: Path) -> None:
    """One run: speeds (checks that fell marked x) and episode return against env steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_curve(csv_path)
    if not rows:
        return
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.5))
    draw_speed(ax1, rows)
    ax1.legend(fontsize=7, title="x: the check fell", title_fontsize=7)
    steps = np.array([float(r["env_steps"]) for r in rows]) / 1e6
    ax2.plot(steps, [float(r["episode_return"]) for r in rows])
    ax2.set_xlabel("environment steps [millions]")
    ax2.set_ylabel("episode return (finished episodes)")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)
    plt.close(fig)
