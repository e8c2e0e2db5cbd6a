"""The spine-versus-rigid study in one command, through the node graph, bags kept.

    python -m stoch2_analysis.study --speeds 0.5 1.0 1.5 2.0 2.5 --trials 5 --out runs/study

For each model (active spine, rigid) and target speed, `trials` runs of `seconds` go
through sim, policy and recorder; the table (mean +- std over trials) and the plots
(CoT, stride length and peak torque against speed; torque profiles) come from the bags.
The controller of a (model, speed) is the per-speed policy
stoch2_policy/policies/<spine|rigid>_v<speed>.pt when it exists, else the model's
released policy; the table says which ran.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from stoch2_analysis.demo import run_graph
from stoch2_analysis.evaluate import EvalConfig
from stoch2_analysis.report import _plt, plot_cycle_profiles
from stoch2_policy.controllers import policy_path

TABLE_KEYS = ("mean_speed_mps", "cot", "stride_length_m", "peak_leg_torque_nm",
              "rms_leg_torque_nm", "froude", "body_lengths_per_s")
MODELS = {"active": "spine", "rigid": "rigid"}


@dataclass(frozen=True)
class StudyConfig:
    """What the study runs."""

    speeds: tuple[float, ...] = (0.5, 1.0, 1.5, 2.0, 2.5)  # [m/s] target speeds
    trials: int = 5
    seconds: float = 10.0  # [s] sim time per trial
    models: tuple[str, ...] = ("active", "rigid")
    template: str = "config/demo.yaml"
    overrides: dict = field(default_factory=dict)  # model -> controller (tests, baselines)


def controller_for(model: str, speed: float, config: StudyConfig) -> str:
    """Per-speed policy if released, else the model's policy (or an override)."""
    if model in config.overrides:
        return config.overrides[model]
    per_speed = policy_path(f"{MODELS[model]}_v{speed:g}")
    return str(per_speed) if per_speed.is_file() else MODELS[model]


def run_study(config: StudyConfig, out: Path) -> dict:
    """Run every trial; returns {model: {speed: {"trials": [...], "controller": ...}}}."""
    results: dict = {}
    traces: dict = {}
    for model in config.models:
        for speed in config.speeds:
            controller = controller_for(model, speed, config)
            runs = []
            for trial in range(config.trials):
                ev = EvalConfig(controller=controller, spine=model, v_des=speed,
                                seconds=config.seconds, seed=trial)
                result, trace = run_graph(ev, out / model / f"v{speed:g}" / f"trial{trial}",
                                          Path(config.template))
                runs.append(result["per_trial"][0])
                traces.setdefault((model, speed), trace)
                print(f"study: {model} v_des {speed:g} trial {trial}: "
                      f"{result['mean_speed_mps']:.3f} m/s", flush=True)
            results.setdefault(model, {})[speed] = {"controller": controller, "trials": runs}
    write_outputs(results, traces, config, out)
    return results


def _stats(runs: list[dict], key: str) -> tuple[float, float]:
    values = [r[key] for r in runs if r.get(key) is not None and not np.isnan(r[key])]
    return (float(np.mean(values)), float(np.std(values))) if values else (np.nan, np.nan)


def write_outputs(results: dict, traces: dict, config: StudyConfig, out: Path) -> None:
    """results.json, table.md and the plots."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(results, indent=2, default=str) + "\n")
    rows = ["| model | v_des | controller | falls | " + " | ".join(TABLE_KEYS) + " |",
            "|---|---|---|---|" + "---|" * len(TABLE_KEYS)]
    for model, by_speed in results.items():
        for speed, entry in by_speed.items():
            cells = [f"{m:.3f} ± {s:.3f}" for m, s in (_stats(entry["trials"], k)
                                                      for k in TABLE_KEYS)]
            falls = sum(bool(r["fell"]) for r in entry["trials"])
            rows.append(f"| {model} | {speed:g} | {Path(entry['controller']).name} | {falls} | "
                        + " | ".join(cells) + " |")
    plots = plot_against_speed(results, out)
    mid = config.speeds[len(config.speeds) // 2]
    chosen = {f"{m} v{mid:g}": traces[(m, mid)] for m in config.models if (m, mid) in traces}
    if chosen:
        plots.append(plot_cycle_profiles(chosen, out / "torque_profiles.png"))
    (out / "table.md").write_text("\n".join(["# Spine versus rigid", "", *rows, ""]
                                            + [f"![{p.stem}]({p.name})" for p in plots]) + "\n")


def plot_against_speed(results: dict, out: Path) -> list[Path]:
    """Speed reached, CoT, stride length and RMS leg torque against the target speed."""
    plt = _plt()
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6))
    for model, by_speed in results.items():
        speeds = list(by_speed)
        for ax, key in zip(axes, ("mean_speed_mps", "cot", "stride_length_m",
                                  "rms_leg_torque_nm"), strict=True):
            stats = [_stats(by_speed[v]["trials"], key) for v in speeds]
            ax.errorbar(speeds, [m for m, _ in stats], [s for _, s in stats], marker="o",
                        capsize=3, label=model)
            ax.set_title(key, fontsize=9)
            ax.set_xlabel("target speed [m/s]")
            ax.grid(alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    path = out / "against_speed.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return [path]


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    d = StudyConfig()
    ap.add_argument("--speeds", type=float, nargs="+", default=list(d.speeds))
    ap.add_argument("--trials", type=int, default=d.trials)
    ap.add_argument("--seconds", type=float, default=d.seconds)
    ap.add_argument("--controller", help="run this controller for both models (a baseline)")
    ap.add_argument("--out", type=Path, default=Path("runs/study"))
    a = ap.parse_args(argv)
    overrides = {m: a.controller for m in d.models} if a.controller else {}
    config = StudyConfig(speeds=tuple(a.speeds), trials=a.trials, seconds=a.seconds,
                         overrides=overrides)
    run_study(config, a.out)
    print(f"wrote {a.out / 'table.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
