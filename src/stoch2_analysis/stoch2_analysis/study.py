"""The spine-versus-rigid study in one command, through the node graph, bags kept.

    python -m stoch2_analysis.study --speeds 0.5 1.0 1.5 2.0 2.5 --trials 5 --out runs/study

For each model (active spine, rigid) and target speed, `trials` runs of `seconds` go
through sim, policy and recorder; the table (mean +- std over trials) and the plots
(CoT, stride length and peak torque against speed; torque profiles) come from the bags.
The controller of a (model, speed) is, in this order: a per-speed policy
stoch2_policy/policies/<spine|rigid>_v<speed>.pt (the study's way), the model's
speed-conditioned policy <spine|rigid>_cmd.pt commanded to that speed (ours: one policy
per model), else the model's fixed-speed policy; the table says which ran.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from stoch2_analysis.demo import run_graph
from stoch2_analysis.evaluate import EvalConfig
from stoch2_analysis.render import render_gif
from stoch2_analysis.report import _plt, plot_cycle_profiles
from stoch2_analysis.summary import METRIC_LABELS, summarize
from stoch2_analysis.trace import read_trace
from stoch2_analysis.uncertainty import intervals
from stoch2_policy.controllers import policy_path
from stoch2_sim import robot as R

TABLE_KEYS = ("mean_speed_mps", "cot", "stride_length_m", "stride_frequency_hz",
              "peak_leg_torque_nm", "p95_leg_torque_nm", "rms_leg_torque_nm",
              "leg_torque_at_limit_fraction", "spine_work_share", "froude", "body_lengths_per_s")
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
    tiles: bool = True  # gait GIF and tiles per model at the middle speed


def controller_for(model: str, speed: float, config: StudyConfig) -> str:
    """Per-speed policy, else speed-conditioned, else fixed-speed (or an override)."""
    if model in config.overrides:
        return config.overrides[model]
    per_speed = policy_path(f"{MODELS[model]}_v{speed:g}")
    if per_speed.is_file():
        return str(per_speed)
    conditioned = f"{MODELS[model]}_cmd"
    return conditioned if policy_path(conditioned).is_file() else MODELS[model]


STUDY_CLAIMS = {  # the published study's headline comparisons (docs: shared facts)
    "cot_ratio_rigid_to_spine": 2.0,
    "stride_gain_at_1.5_percent": 200.0,
    "peak_torque_change_percent": -30.0,
    "top_speed_spine_mps": 2.1,
    "top_speed_rigid_mps": 1.8,
}


def run_study(config: StudyConfig, out: Path) -> dict:
    """Run every trial; returns {model: {speed: {"trials": [...], "controller": ...}}}."""
    from tqdm import tqdm

    results: dict = {}
    traces: dict = {}
    bar = tqdm(total=len(config.models) * len(config.speeds) * config.trials, unit="trial",
               desc="study", dynamic_ncols=True)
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
                bar.update()
                bar.write(f"study: {model} v_des {speed:g} trial {trial}: "
                          f"{result['mean_speed_mps']:.3f} m/s"
                          + (" (fell)" if result["falls"] else ""))
            results.setdefault(model, {})[speed] = {"controller": controller, "trials": runs}
    bar.close()
    if config.tiles:
        mid = config.speeds[len(config.speeds) // 2]
        for model in config.models:
            render_gif(EvalConfig(controller=controller_for(model, mid, config), spine=model,
                                  v_des=mid, seconds=2.5), out / f"gait_{model}.gif",
                       tiles=out / f"tiles_{model}_v{mid:g}.png")
    write_outputs(results, traces, config, out)
    return results


def rebuild(config: StudyConfig, out: Path) -> dict:
    """Results from the bags a study kept under `out` (no new runs): re-analyse the logs."""
    results: dict = {}
    traces: dict = {}
    for model in config.models:
        for speed in config.speeds:
            folders = sorted((out / model / f"v{speed:g}").glob("trial*"))
            if not folders:
                continue
            runs = []
            for folder in folders:
                trace = read_trace(folder / "bag")
                runs.append(summarize(trace))
                traces.setdefault((model, speed), trace)
            params = yaml.safe_load((folders[0] / "params.yaml").read_text())
            controller = params["policy_node"]["ros__parameters"]["controller"]
            results.setdefault(model, {})[speed] = {"controller": controller, "trials": runs}
    if not results:
        raise ValueError(f"{out}: no study bags (model/v<speed>/trial<k>/bag) to rebuild from")
    write_outputs(results, traces, config, out)
    return results


def _mean_of(results: dict, model: str, speed: float, key: str) -> float:
    return _stats(results[model][speed]["trials"], key)[0]


def compare(results: dict) -> dict:
    """Our numbers for each of the study's claims (spine = 'active', rigid = 'rigid').

    Ratios are taken per target speed and averaged over the speeds both models ran;
    the top speed is the fastest mean over a target speed's trials with no fall."""
    if not {"active", "rigid"} <= set(results):
        return {}
    speeds = [v for v in results["active"] if v in results["rigid"]]

    def ratio(key: str) -> list[float]:  # rigid / spine at each speed
        return [_mean_of(results, "rigid", v, key) / _mean_of(results, "active", v, key)
                for v in speeds]

    ours = {"cot_ratio_rigid_to_spine": float(np.nanmean(ratio("cot"))),
            "cot_ratio_per_speed": dict(zip(speeds, ratio("cot"), strict=True)),
            "peak_torque_change_percent": float(np.nanmean(
                [100.0 * (1.0 / r - 1.0) for r in ratio("peak_leg_torque_nm")])),
            "rms_torque_change_percent": float(np.nanmean(
                [100.0 * (1.0 / r - 1.0) for r in ratio("rms_leg_torque_nm")])),
            "p95_torque_change_percent": float(np.nanmean(
                [100.0 * (1.0 / r - 1.0) for r in ratio("p95_leg_torque_nm")]))}
    if 1.5 in speeds:
        stride = ratio("stride_length_m")[speeds.index(1.5)]
        ours["stride_gain_at_1.5_percent"] = 100.0 * (1.0 / stride - 1.0)
    for model, name in MODELS.items():
        clean = [_mean_of(results, model, v, "mean_speed_mps") for v in results[model]
                 if not any(r["fell"] for r in results[model][v]["trials"])]
        ours[f"top_speed_{name}_mps"] = float(max(clean)) if clean else float("nan")
    ours["intervals"] = intervals(results, limit_nm=R.TORQUE_LIMIT_NM)
    return ours


def comparison_rows(ours: dict) -> list[str]:
    """Markdown table: the study's claim next to our number."""
    rows = ["| claim | study | ours |", "|---|---|---|"]
    for key, claim in STUDY_CLAIMS.items():
        value = ours.get(key, float("nan"))
        rows.append(f"| {key} | {claim:g} | {value:.2f} |")
    for key in ("p95_torque_change_percent", "rms_torque_change_percent"):
        if key in ours:
            rows.append(f"| {key} | (not given) | {ours[key]:.2f} |")
    return rows + ["", *interval_rows(ours.get("intervals", {}))]


def interval_rows(claims: dict) -> list[str]:
    """Markdown table: each claim with its 95 % bootstrap interval and verdict."""
    rows = ["| claim | study | ours | 95 % interval | verdict | policies (spine, rigid) |",
            "|---|---|---|---|---|---|"]
    for c in claims.values():
        pol = c["policies"]
        rows.append(f"| {c['claim']} | {c['study']:g} {c['unit']} | {c['value']:.2f} | "
                    f"{c['low']:.2f} … {c['high']:.2f} | {c['verdict']} | "
                    f"{pol.get('active', 0)}, {pol.get('rigid', 0)} |")
    return rows


def _stats(runs: list[dict], key: str) -> tuple[float, float]:
    """Mean and std over the trials that did not fall (over all of them if every one fell):
    a gait's cost or stride is not that of the stumble that ended a trial early."""
    standing = [r for r in runs if not r.get("fell")] or runs
    values = [r[key] for r in standing if r.get(key) is not None and not np.isnan(r[key])]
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
    ours = compare(results)
    (out / "comparison.json").write_text(json.dumps(ours, indent=2, default=str) + "\n")
    claims = ["", "## Against the study", "", *comparison_rows(ours), ""] if ours else []
    tiles = [f"![{p.stem}]({p.name})" for p in sorted(out.glob("tiles_*.png"))]
    (out / "table.md").write_text("\n".join(["# Spine versus rigid", "", *rows, *claims, ""]
                                            + [f"![{p.stem}]({p.name})" for p in plots]
                                            + tiles) + "\n")


AGAINST_SPEED = ("cot", "stride_length_m", "rms_leg_torque_nm", "leg_torque_at_limit_fraction")
"""Plotted against the measured forward speed, as the study drew them."""


def plot_against_speed(results: dict, out: Path) -> list[Path]:
    """Speed reached against the command; CoT, stride and torque against the speed reached."""
    plt = _plt()
    fig, axes = plt.subplots(1, 1 + len(AGAINST_SPEED), figsize=(16, 3.9))
    top = max(max(by_speed) for by_speed in results.values())
    axes[0].plot([0, top], [0, top], color="0.6", lw=0.8, ls="--", label="reached = commanded")
    for model, by_speed in results.items():
        speeds = list(by_speed)
        reached = [_stats(by_speed[v]["trials"], "mean_speed_mps") for v in speeds]
        x, x_err = [m for m, _ in reached], [s for _, s in reached]
        axes[0].errorbar(speeds, x, x_err, marker="o", capsize=3, label=f"{model} spine")
        for ax, key in zip(axes[1:], AGAINST_SPEED, strict=True):
            stats = [_stats(by_speed[v]["trials"], key) for v in speeds]
            ax.errorbar(x, [m for m, _ in stats], [s for _, s in stats], xerr=x_err,
                        marker="o", capsize=3, label=f"{model} spine")
    axes[0].set(xlabel="commanded speed [m/s]", ylabel="forward speed reached [m/s]")
    for ax, key in zip(axes[1:], AGAINST_SPEED, strict=True):
        ax.set(xlabel="forward speed reached [m/s]", ylabel=METRIC_LABELS[key])
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.yaxis.label.set_size(8)
    axes[0].legend(fontsize=8)
    fig.suptitle("Spine versus rigid: mean ± std over the trials that did not fall, one point "
                 "per commanded speed (lines join them in the order commanded)", fontsize=10)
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
    ap.add_argument("--models", nargs="+", choices=d.models, default=list(d.models),
                    help="run only these (with --rebuild: the table takes every model's bags)")
    ap.add_argument("--controller", help="run this controller for both models (a baseline)")
    ap.add_argument("--out", type=Path, default=Path("runs/study"))
    ap.add_argument("--rebuild", action="store_true",
                    help="no new runs: re-analyse the bags already under --out")
    ap.add_argument("--compare-only", action="store_true",
                    help="no runs, no bags: the claims and their intervals from OUT/results.json")
    a = ap.parse_args(argv)
    if a.compare_only:
        return _compare_only(a.out)
    overrides = {m: a.controller for m in d.models} if a.controller else {}
    config = StudyConfig(speeds=tuple(a.speeds), trials=a.trials, seconds=a.seconds,
                         overrides=overrides,
                         models=d.models if a.rebuild else tuple(a.models))
    if a.rebuild:
        try:
            rebuild(config, a.out)
        except (ValueError, OSError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    else:
        run_study(config, a.out)
    print(f"wrote {a.out / 'table.md'}")
    return 0


def _compare_only(out: Path) -> int:
    """Rewrite OUT/comparison.json and OUT/claims.md from OUT/results.json."""
    try:
        raw = json.loads((out / "results.json").read_text())
    except (OSError, ValueError) as exc:
        print(f"error: {out / 'results.json'}: {exc}", file=sys.stderr)
        return 2
    results = {m: {float(v): e for v, e in bs.items()} for m, bs in raw.items()}
    ours = compare(results)
    (out / "comparison.json").write_text(json.dumps(ours, indent=2, default=str) + "\n")
    (out / "claims.md").write_text("\n".join(comparison_rows(ours)) + "\n")
    print("\n".join(interval_rows(ours.get("intervals", {}))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
