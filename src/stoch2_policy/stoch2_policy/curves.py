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


def _smooth(values: list[float], window: int = 20) -> np.ndarray:
    """Trailing rolling mean over `window` rows (fewer at the start)."""
    v = np.asarray(values, dtype=float)
    return np.array([v[max(0, i - window + 1):i + 1].mean() for i in range(len(v))])


def late_mean(rows: list[dict], key: str, last_steps: int) -> float:
    """Mean of `key` over the rows of the last `last_steps` env steps (finite values)."""
    end = float(rows[-1]["env_steps"])
    values = [float(r[key]) for r in rows if float(r["env_steps"]) > end - last_steps]
    values = [v for v in values if np.isfinite(v)]
    return float(np.mean(values)) if values else float("nan")


def compare_groups(groups: dict[str, list[Path]], png: Path, last_steps: int = 50_000) -> dict:
    """Learning curves of groups of runs (e.g. two trainers, three seeds each) on shared
    axes, and per run the training speed and episode return over the last `last_steps`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    summary: dict[str, list[dict]] = {}
    panels = (("speed_mps", "training forward speed [m/s]"),
              ("reward_velocity", "speed reward per step (of 1)"))
    for (label, folders), color in zip(groups.items(), ("C0", "C3", "C2", "C1"), strict=False):
        for k, folder in enumerate(folders):
            rows = read_curve(folder / "curve.csv")
            steps = np.array([float(r["env_steps"]) for r in rows]) / 1e6
            for ax, (key, _) in zip(axes, panels, strict=True):
                ax.plot(steps, _smooth([float(r[key]) for r in rows]), color=color, lw=1.2,
                        alpha=0.85, label=label if k == 0 else None)
            summary.setdefault(label, []).append(
                {"run": str(folder), "speed_mps": late_mean(rows, "speed_mps", last_steps),
                 "reward_velocity": late_mean(rows, "reward_velocity", last_steps),
                 "episode_return": late_mean(rows, "episode_return", last_steps),
                 "env_steps": int(rows[-1]["env_steps"]), "wall_s": float(rows[-1]["wall_s"])})
    for ax, (_, ylabel) in zip(axes, panels, strict=True):
        ax.set_ylabel(ylabel)
    for ax in axes:
        ax.set_xlabel("environment steps [millions] (rolling mean over 20 updates)")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return summary


def main(argv: list[str] | None = None) -> int:
    """CLI: python -m stoch2_policy.curves --group NAME RUN... [--group ...] --out PNG."""
    import argparse
    import json

    ap = argparse.ArgumentParser(description="Compare the learning curves of groups of runs.")
    ap.add_argument("--group", nargs="+", action="append", required=True,
                    metavar=("NAME", "RUN"), help="a label and its run folders")
    ap.add_argument("--out", type=Path, required=True, help="PNG to write")
    ap.add_argument("--last-steps", type=int, default=50_000)
    a = ap.parse_args(argv)
    groups = {g[0]: [Path(p) for p in g[1:]] for g in a.group}
    summary = compare_groups(groups, a.out, a.last_steps)
    for label, runs in summary.items():
        speeds = [r["speed_mps"] for r in runs]
        rewards = [r["reward_velocity"] for r in runs]
        print(f"{label}: speed {np.mean(speeds):.3f} ± {np.std(speeds):.3f} m/s, speed reward "
              f"{np.mean(rewards):.3f} ± {np.std(rewards):.3f} per step (last {a.last_steps} "
              f"steps; {len(runs)} runs)")
    a.out.with_suffix(".json").write_text(json.dumps(summary, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
