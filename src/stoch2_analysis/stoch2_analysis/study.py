"""The spine-versus-rigid study in one command, through the node graph, bags kept.

    python -m stoch2_analysis.study --speeds 0.5 1.0 1.5 2.0 2.5 --trials 5 --out runs/study
    python -m stoch2_analysis.study --file config/study/headline_7nm.yaml   # seeds per model

For each model (active spine, rigid), target speed and policy, `trials` runs of `seconds`
go through sim, policy and recorder; the table (mean +- std over trials) and the plots
(CoT, stride length and peak torque against speed; torque profiles) come from the bags,
and each claim's 95 % interval is a bootstrap over the policies (training seeds), then
the trials (uncertainty.py). Each run's robot is the one its policy was trained for (spine
mode and spine torque limit from the policy file).

The policies of a model are, in this order: those the study file lists (one per training
seed), a per-speed policy stoch2_policy/policies/<spine|rigid>_v<speed>.pt (the study's
way), the model's speed-conditioned policy <spine|rigid>_cmd.pt commanded to that speed
(ours: one policy per model), else the model's fixed-speed policy; the table says which
ran. `workers` graphs run at once, each on its own ROS domain (DDS on loopback).

A study run again under the same folder takes the trials an earlier run finished (each
trial's trial.json, kept only for the same policy file and length) and runs the rest; a
failed trial does not stop the others, and the study then ends with exit code 1 naming
it, so the same command runs only what failed. Delete the folder to run everything anew.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from stoch2_analysis.demo import graph_pool, run_graph
from stoch2_analysis.evaluate import EvalConfig, labels_of, trained_robot
from stoch2_analysis.render import render_gif
from stoch2_analysis.report import _plt, plot_cycle_profiles
from stoch2_analysis.summary import METRIC_LABELS, summarize
from stoch2_analysis.trace import Trace, read_trace
from stoch2_analysis.uncertainty import intervals, top_speed, top_speed_pooled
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
    policies: dict = field(default_factory=dict)  # model -> controllers (one per training
    #                                               seed), or model -> {speed: controllers}
    tiles: bool = True  # gait GIF and tiles per model at the middle speed
    workers: int = 1  # graphs at once (each on its own ROS domain)
    title: str = "Spine versus rigid"
    endurance: str = ""  # endurance.json of the same policies: its falls join the table


STUDY_FILE_KEYS = ("speeds", "trials", "seconds", "models", "workers", "title", "tiles",
                   "out", "endurance")


def load_study_file(path: Path) -> tuple[StudyConfig, Path | None]:
    """A study file (YAML): speeds, trials, seconds, workers, title, tiles, out, endurance,
    and models: {active: [policy, ...], rigid: [...]} (each policy commanded to every
    speed), or per target speed {active: {2.0: [policy, ...], 1.5: [...]}, ...} (the
    speeds are then those the models share, unless `speeds` names them); ValueError
    naming what is wrong."""
    spec = yaml.safe_load(Path(path).read_text()) or {}
    unknown = sorted(set(spec) - set(STUDY_FILE_KEYS))
    if unknown:
        raise ValueError(f"study file {path}: unknown key {unknown[0]!r} "
                         f"(known: {', '.join(STUDY_FILE_KEYS)})")
    models = {m: _model_policies(path, m, v) for m, v in (spec.get("models") or {}).items()}
    d = StudyConfig()
    per_speed = [set(p) for p in models.values() if isinstance(p, dict)]
    speeds = spec.get("speeds") or (sorted(set.intersection(*per_speed)) if per_speed
                                    else d.speeds)
    config = StudyConfig(
        speeds=tuple(float(v) for v in speeds),
        trials=int(spec.get("trials", d.trials)), seconds=float(spec.get("seconds", d.seconds)),
        models=tuple(models) or d.models, workers=int(spec.get("workers", d.workers)),
        policies=models, title=str(spec.get("title", d.title)),
        tiles=bool(spec.get("tiles", d.tiles)), endurance=str(spec.get("endurance", d.endurance)))
    return config, (Path(spec["out"]) if spec.get("out") else None)


def _model_policies(path: Path, model: str, value) -> tuple | dict:
    """A model's policies in a study file: a list, or {speed: list}; ValueError if wrong."""
    if model not in MODELS:
        raise ValueError(f"study file {path}: model {model!r} is not one of {list(MODELS)}")
    lists = value.items() if isinstance(value, dict) else [(None, value)]
    out = {}
    for speed, policies in lists:
        where = f"{model!r}" + (f" at {speed}" if speed is not None else "")
        if not (isinstance(policies, list) and policies):
            raise ValueError(f"study file {path}: model {where} needs a list of policies")
        for policy in policies:
            if not policy_path(str(policy)).is_file():
                raise ValueError(f"study file {path}: policy {policy!r} of {where} not found")
        out[speed] = tuple(str(p) for p in policies)
    return out[None] if None in out else {float(v): ps for v, ps in out.items()}


def controller_for(model: str, speed: float, config: StudyConfig) -> str:
    """Per-speed policy, else speed-conditioned, else fixed-speed (or an override)."""
    if model in config.overrides:
        return config.overrides[model]
    per_speed = policy_path(f"{MODELS[model]}_v{speed:g}")
    if per_speed.is_file():
        return str(per_speed)
    conditioned = f"{MODELS[model]}_cmd"
    return conditioned if policy_path(conditioned).is_file() else MODELS[model]


def controllers_for(model: str, speed: float, config: StudyConfig) -> list[str]:
    """The policies a (model, speed) runs: the study file's seeds (for that speed, where it
    names them per speed), else controller_for's one."""
    policies = config.policies.get(model)
    if isinstance(policies, dict):
        if speed not in policies:
            raise ValueError(f"model {model!r} has no policies for {speed:g} m/s")
        return list(policies[speed])
    return list(policies or [controller_for(model, speed, config)])


STUDY_CLAIMS = {  # the published study's headline comparisons (docs: shared facts)
    "cot_ratio_rigid_to_spine": 2.0,
    "stride_gain_at_1.5_percent": 200.0,
    "peak_torque_change_percent": -30.0,
    "top_speed_spine_mps": 2.1,
    "top_speed_rigid_mps": 1.8,
}


def seed_of(model: str, speed: float, controller: str, config: StudyConfig,
            label: str) -> str:
    """What the bootstrap draws a trial's policy as: with policies named per target speed,
    the k-th policy of every speed is training seed k ("seed<k>", one lineage across the
    speeds); otherwise the policy's own label."""
    policies = config.policies.get(model)
    if isinstance(policies, dict) and controller in policies.get(speed, ()):
        return f"seed{policies[speed].index(controller)}"
    return label


def _trial_folder(out: Path, model: str, speed: float, label: str | None, trial: int) -> Path:
    base = out / model / f"v{speed:g}"
    return (base / label if label else base) / f"trial{trial}"


def _jobs(config: StudyConfig, out: Path) -> list[tuple]:
    """(model, speed, controller, group, trial, folder) of every run; group is what the
    bootstrap draws the run's policy as (seed_of)."""
    jobs = []
    for model in config.models:
        for speed in config.speeds:
            controllers = controllers_for(model, speed, config)
            labels = labels_of(controllers)
            nested = len(controllers) > 1
            for controller, label in zip(controllers, labels, strict=True):
                for trial in range(config.trials):
                    folder = _trial_folder(out, model, speed, label if nested else None, trial)
                    group = seed_of(model, speed, controller, config, label)
                    jobs.append((model, speed, controller, group, trial, folder))
    return jobs


def _eval_config(model: str, speed: float, controller: str, trial: int,
                 seconds: float) -> EvalConfig:
    """A study run on the robot `controller` was trained for, as `model`."""
    limit = trained_robot(controller)["spine_torque_limit_nm"]
    return EvalConfig(controller=controller, spine=model, v_des=speed, seconds=seconds,
                      seed=trial, spine_torque_limit_nm=limit)


DONE_FILE = "trial.json"
"""A finished trial's metrics, in its folder beside the bag: a study run again takes them
instead of running the trial (the same policy file, the same length)."""


def _policy_digest(controller: str) -> str:
    """sha256 of the policy (or schedule) file a controller name stands for; the name
    itself for 'scripted' and anything that is not a file. (A schedule's own file only: an
    entry retrained under the same name is not seen; delete the study's folder then.)"""
    path = policy_path(controller)
    return hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else controller


def _graph_job(job: tuple, seconds: float, template: str) -> tuple[dict, Trace]:
    model, speed, controller, label, trial, folder = job
    (folder / DONE_FILE).unlink(missing_ok=True)
    result, trace = run_graph(_eval_config(model, speed, controller, trial, seconds), folder,
                              Path(template))
    metrics = {**result["per_trial"][0], "policy": label, "controller": controller}
    (folder / DONE_FILE).write_text(json.dumps({
        "metrics": metrics, "seconds": seconds, "policy_sha256": _policy_digest(controller)},
        default=str) + "\n")
    return metrics, trace


def _finished(job: tuple, seconds: float) -> dict | None:
    """The metrics of a trial an earlier run of the study finished, else None."""
    _, _, controller, _, _, folder = job
    try:
        done = json.loads((folder / DONE_FILE).read_text())
    except (OSError, ValueError):
        return None
    same = (done.get("seconds") == seconds and (folder / "bag").is_dir()
            and done.get("policy_sha256") == _policy_digest(controller))
    return done["metrics"] if same else None


class TrialsFailedError(RuntimeError):
    """Some trials of a study failed; the others are kept, and a rerun runs only these."""


def run_study(config: StudyConfig, out: Path) -> dict:
    """Run every trial; returns {model: {speed: {"trials": [...], "controller": ...}}}."""
    from tqdm import tqdm

    jobs = _jobs(config, out)
    results: dict = {}
    traces: dict = {}
    failed: list[str] = []
    earlier = {job[-1]: m for job in jobs if (m := _finished(job, config.seconds)) is not None}
    bar = tqdm(total=len(jobs), unit="trial", desc="study", dynamic_ncols=True)
    if earlier:
        bar.write(f"study: {len(earlier)} of {len(jobs)} trials finished in an earlier run "
                  f"under {out}: taken from there")
    with graph_pool(config.workers) as pool:
        futures = [None if job[-1] in earlier else
                   pool.submit(_graph_job, job, config.seconds, config.template)
                   for job in jobs]
        for job, future in zip(jobs, futures, strict=True):
            model, speed, controller, label, trial, folder = job
            if future is None:
                metrics = earlier[folder]
                trace = None if (model, speed) in traces else read_trace(folder / "bag")
            else:
                try:
                    metrics, trace = future.result()
                except RuntimeError as exc:  # a node failed: the others go on
                    failed.append(f"{folder}: {exc}")
                    bar.write(f"study: {folder}: failed: {exc}")
                    bar.update()
                    continue
            entry = results.setdefault(model, {}).setdefault(speed, {"trials": []})
            entry["trials"].append(metrics)
            entry.setdefault("policies", [])
            if controller not in entry["policies"]:
                entry["policies"].append(controller)
            entry["controller"] = ", ".join(labels_of(entry["policies"]))
            traces.setdefault((model, speed), trace)
            bar.update()
            bar.write(f"study: {model} v_des {speed:g} {Path(controller).stem} trial {trial}: "
                      f"{metrics['mean_speed_mps']:.3f} m/s" + (" (fell)" if metrics["fell"]
                                                               else ""))
    bar.close()
    if failed:
        raise TrialsFailedError(f"{len(failed)} of {len(jobs)} trials failed (the rest are "
                                f"kept; the same command runs only these again):\n"
                                + "\n".join(failed))
    if config.tiles:
        mid = config.speeds[len(config.speeds) // 2]
        for model in config.models:
            first = controllers_for(model, mid, config)[0]
            render_gif(_eval_config(model, mid, first, 0, 2.5), out / f"gait_{model}.gif",
                       tiles=out / f"tiles_{model}_v{mid:g}.png")
    write_outputs(results, traces, config, out)
    return results


def rebuild(config: StudyConfig, out: Path) -> dict:
    """Results from the bags a study kept under `out` (no new runs): re-analyse the logs."""
    results: dict = {}
    traces: dict = {}
    for model in config.models:
        for speed in config.speeds:
            base = out / model / f"v{speed:g}"
            folders = sorted(base.glob("trial*")) + sorted(base.glob("*/trial*"))
            if not folders:
                continue
            runs, controllers = [], []
            for folder in folders:
                trace = read_trace(folder / "bag")
                params = yaml.safe_load((folder / "params.yaml").read_text())
                controller = params["policy_node"]["ros__parameters"]["controller"]
                label = folder.parent.name if folder.parent != base else Path(controller).stem
                runs.append({**summarize(trace), "controller": controller,
                             "policy": seed_of(model, speed, controller, config, label)})
                controllers += [controller] if controller not in controllers else []
                traces.setdefault((model, speed), trace)
            results.setdefault(model, {})[speed] = {
                "controller": ", ".join(labels_of(controllers)), "policies": controllers,
                "trials": runs}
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
        by_speed = {v: e["trials"] for v, e in results[model].items()}
        ours[f"top_speed_{name}_mps"] = top_speed(by_speed)
        ours[f"top_speed_pooled_{name}_mps"] = top_speed_pooled(by_speed)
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
    long_runs = _endurance_rows(config.endurance)
    long_head = (f"falls in {long_runs[0]['seconds']:g} s | " if long_runs else "")
    rows = [f"| model | v_des | controller | falls in {config.seconds:g} s | {long_head}"
            + " | ".join(TABLE_KEYS) + " |",
            "|---|---|---|---|" + ("---|" if long_runs else "") + "---|" * len(TABLE_KEYS)]
    for model, by_speed in results.items():
        for speed, entry in by_speed.items():
            cells = [f"{m:.3f} ± {s:.3f}" for m, s in (_stats(entry["trials"], k)
                                                      for k in TABLE_KEYS)]
            falls = sum(bool(r["fell"]) for r in entry["trials"])
            long = ""
            if long_runs:
                mine = [r for r in long_runs if r["v_des"] == speed
                        and r["controller"] in entry.get("policies", [entry["controller"]])]
                long = f"{sum(r['fell'] for r in mine)}/{len(mine)} | " if mine else "– | "
            rows.append(f"| {model} | {speed:g} | {_shown(entry['controller'])} | "
                        f"{falls}/{len(entry['trials'])} | {long}" + " | ".join(cells) + " |")
    plots = plot_against_speed(results, out)
    mid = config.speeds[len(config.speeds) // 2]
    chosen = {f"{m} v{mid:g}": traces[(m, mid)] for m in config.models if (m, mid) in traces}
    if chosen:
        plots.append(plot_cycle_profiles(chosen, out / "torque_profiles.png"))
    ours = compare(results)
    (out / "comparison.json").write_text(json.dumps(ours, indent=2, default=str) + "\n")
    claims = ["", "## Against the study", "", *comparison_rows(ours), ""] if ours else []
    tiles = [f"![{p.stem}]({p.name})" for p in sorted(out.glob("tiles_*.png"))]
    (out / "table.md").write_text("\n".join([f"# {config.title}", "", *rows, *claims, ""]
                                            + [f"![{p.stem}]({p.name})" for p in plots]
                                            + tiles) + "\n")


def _endurance_rows(path: str) -> list[dict]:
    """The long runs of an endurance.json (empty without one), each with its length [s]."""
    if not path:
        return []
    rows = json.loads(Path(path).read_text())
    longest = max(r["seconds_run"] for r in rows)  # files from before "seconds" was kept
    return [{"seconds": longest, **row} for row in rows]


def _shown(controller: str) -> str:
    """A controller as the table shows it (file names without their folders)."""
    return ", ".join(Path(c.strip()).name for c in controller.split(","))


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
    ap.add_argument("--file", type=Path, help="study file (YAML): the policies of each model "
                    "(one per training seed), speeds, trials, seconds, workers, out")
    ap.add_argument("--workers", type=int, default=d.workers, help="graphs at once")
    a = ap.parse_args(argv)
    if a.compare_only:
        return _compare_only(a.out)
    overrides = {m: a.controller for m in d.models} if a.controller else {}
    config = StudyConfig(speeds=tuple(a.speeds), trials=a.trials, seconds=a.seconds,
                         overrides=overrides, workers=a.workers,
                         models=d.models if a.rebuild else tuple(a.models))
    out = a.out
    if a.file:
        try:
            config, file_out = load_study_file(a.file)
        except (ValueError, OSError, yaml.YAMLError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        out = file_out if file_out and a.out == ap.get_default("out") else a.out
    if a.rebuild:
        try:
            rebuild(config, out)
        except (ValueError, OSError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    else:
        try:
            run_study(config, out)
        except TrialsFailedError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
    print(f"wrote {out / 'table.md'}")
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
