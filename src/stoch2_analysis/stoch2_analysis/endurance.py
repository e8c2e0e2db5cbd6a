"""Bounds that last: each policy for `seconds` (60 by default) at each target speed, several
start-noise seeds, in-process: falls, time to the fall, speed and heading drift.

    python -m stoch2_analysis.endurance --controllers spine rigid spine_cmd rigid_cmd \
        --speeds 0.5 1.0 1.5 2.0 --seconds 60 --trials 5 --out docs/study/endurance

Writes OUT/endurance.json and OUT/endurance.md (one row per controller and speed, then
each controller's falls per hour of running over all its runs, with a 95 % interval) and
OUT/survival.png (per speed, the share of runs still bounding over time). A
fixed-speed policy runs its own speed whatever the target; the row says which it ran.
With `--graph` every trial runs through the node graph instead (lockstep, bags kept under
OUT/graph/), several graphs at once on their own ROS domains; a trial's figures stop at
its first fall, as in-process.

`--lateral ki_yaw_per_s=0.3 max_steer=0.3` replaces gains of the lateral stabiliser in each
loaded controller (in-process; the actors stay the released ones): a screen of a stabiliser
setting without training. Its rows record the override.

`--push-interval 4 --push-speed 0.3` pushes the body in every trial (SimConfig's pushes: a
horizontal velocity change of 0.3 m/s in a random heading, 2-6 s apart, drawn from the
trial's seed on a stream of its own, so the starts are those of the runs without pushes).

`--stand 0.5` starts every run standing: the controller holds the standing pose
(controllers.StandFirst) for the first 0.5 s of the run's time, then starts its gait from
there, crossfading into it over `--stand-blend` s (1 by default; 0: at once), as a robot
put down on its feet would, instead of at once with the body dropped from its start
height. The run's seconds include the stand.

`--profile 0:0.5,15:1.0,30:1.5,45:2.0` drives each controller through a command profile
instead (in-process; a speed schedule or a speed-conditioned policy follows it, a
fixed-speed one ignores it): the command changes at each time [s], as `ros2 param set
/policy_node v_des` would, and OUT/profile.md gives the speed held in each segment.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

from stoch2_analysis.evaluate import EvalConfig, run_trial
from stoch2_analysis.summary import summarize
from stoch2_analysis.trace import Trace
from stoch2_analysis.uncertainty import poisson_interval
from stoch2_policy.controllers import (
    RELEASED_POLICIES,
    RELEASED_SCHEDULES,
    check_stand,
    make_controller,
)
from stoch2_policy.lateral import LateralConfig
from stoch2_sim import robot as R
from stoch2_sim.config import check_pushes

LATERAL_SETTINGS = tuple(f.name for f in fields(LateralConfig)
                         if f.name not in ("control_dt_s", "steer_residual"))
"""The stabiliser settings --lateral may replace (its control period is the robot's; the
steering output's size is part of the policy's layout)."""


def parse_lateral(items: list[str]) -> dict[str, float]:
    """`NAME=VALUE` items into overrides of LateralConfig; a clear error for anything else."""
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--lateral takes NAME=VALUE, got {item!r}")
        if name not in LATERAL_SETTINGS:
            raise ValueError(f"--lateral: unknown setting {name!r} "
                             f"(one of {', '.join(LATERAL_SETTINGS)})")
        try:
            out[name] = float(value)
        except ValueError:
            raise ValueError(f"--lateral {name} must be a number, got {value!r}") from None
    return out


def with_lateral(agent, controller: str, overrides: dict[str, float]):
    """The agent with its lateral stabiliser's settings replaced (checked by LateralConfig)."""
    lateral = getattr(getattr(agent, "prior", None), "lateral", None)
    if lateral is None:
        raise ValueError(f"--lateral: controller {controller!r} has no lateral stabiliser")
    lateral.config = replace(lateral.config, **overrides)
    return agent


def trial(controller: str, v_des: float, seconds: float, seed: int,
          graph_out: str = "", lateral: dict[str, float] | None = None,
          push: tuple[float, float] = (0.0, 0.0),
          stand: tuple[float, float] = (0.0, 1.0)) -> dict:
    """One long trial on the robot the controller was trained for, in-process or (graph_out:
    the run's folder) through the node graph: fell?, when, speed, yaw drift.

    lateral: overrides of the controller's lateral stabiliser (in-process only).
    push: (mean interval [s], speed change [m/s]) of pushes on the body (SimConfig's).
    stand: (stand [s], crossfade [s]) of a standing start (StandFirst; the run's seconds
    include them; 0 s standing: the study's start)."""
    config = EvalConfig.trained(controller, v_des=v_des, seconds=seconds, seed=seed,
                                push_interval_s=push[0], push_speed_mps=push[1],
                                stand_s=stand[0], stand_blend_s=stand[1])
    if graph_out:
        if lateral:
            raise ValueError("--lateral runs in-process only, not with --graph")
        from stoch2_analysis.demo import run_graph

        _, trace = run_graph(config, Path(graph_out), Path(TEMPLATE))
        trace = until_fall(trace)
    else:
        agent = make_controller(controller, v_des, *stand)
        if lateral:
            agent = with_lateral(agent, controller, lateral)
        trace = run_trial(config.sim_config(0), agent, seconds)
    metrics = summarize(trace)
    row = {"controller": controller, "v_des": v_des, "seed": seed, "seconds": seconds,
           "fell": bool(trace.fell),
           "seconds_run": round(float(trace.time_s[-1]), 2), "graph": bool(graph_out),
           "mean_speed_mps": metrics["mean_speed_mps"], "yaw_drift_deg": metrics["yaw_drift_deg"]}
    if config.sim_config(0).pushes:
        row.update(push_interval_s=push[0], push_speed_mps=push[1])
    if stand[0]:
        row.update(stand_s=stand[0], stand_blend_s=stand[1])
    return {**row, "lateral": lateral} if lateral else row


TEMPLATE = "config/demo.yaml"


def parse_profile(text: str) -> list[tuple[float, float]]:
    """'t0:v0,t1:v1,...' -> [(t0, v0), ...], times from 0 and increasing; ValueError naming
    the entry that is not."""
    out = []
    for entry in text.split(","):
        try:
            t, v = (float(x) for x in entry.split(":"))
        except ValueError:
            raise ValueError(f"profile entry {entry!r} is not TIME:SPEED") from None
        if out and t <= out[-1][0] or not out and t != 0.0:
            raise ValueError(f"profile entry {entry!r}: times start at 0 and increase")
        out.append((t, v))
    return out


def profile_trial(controller: str, profile: list[tuple[float, float]], seconds: float,
                  seed: int) -> dict:
    """One in-process trial whose command follows `profile`: per segment, the command, the
    speed held (its second half, after the change has settled) and whether it fell there."""
    config = EvalConfig.trained(controller, v_des=profile[0][1], seconds=seconds, seed=seed)
    agent = make_controller(controller, profile[0][1])
    steps = {round(t / config.sim_config(0).control_dt_s): v for t, v in profile}

    def watch(_sim, k):
        if k in steps and k > 0:
            agent.set_command(steps[k])

    trace = run_trial(config.sim_config(0), agent, seconds, watch)
    x, t = trace.base_position[:, 0], trace.time_s
    bounds = [p[0] for p in profile] + [seconds]
    segments = []
    for (start, v), end in zip(profile, bounds[1:], strict=True):
        mid = (start + end) / 2.0
        i, j = np.searchsorted(t, mid), np.searchsorted(t, end, side="right") - 1
        held = float((x[j] - x[i]) / (t[j] - t[i])) if j > i else float("nan")
        segments.append({"from_s": start, "v_des": v, "speed_mps": held,
                         "fell": bool(trace.fell and t[-1] <= end and t[-1] >= start)})
    return {"controller": controller, "seed": seed, "seconds": seconds, "fell": bool(trace.fell),
            "seconds_run": round(float(t[-1]), 2), "segments": segments}


def profile_table(results: list[dict]) -> list[str]:
    """Markdown: per controller and segment, the speed held over the seeds and the falls."""
    first = results[0]["segments"]
    rows = ["| controller | falls | " + " | ".join(
                f"{s['from_s']:g} s: {s['v_des']:g} m/s" for s in first) + " |",
            "|---|---|" + "---|" * len(first)]
    for controller in sorted({r["controller"] for r in results}):
        group = [r for r in results if r["controller"] == controller]
        cells = []
        for i in range(len(first)):
            held = np.array([r["segments"][i]["speed_mps"] for r in group], dtype=float)
            held = held[np.isfinite(held)]
            cells.append(f"{held.mean():.2f} ± {held.std():.2f}" if held.size else "–")
        falls = [r["seconds_run"] for r in group if r["fell"]]
        rows.append(f"| {controller} | {len(falls)}/{len(group)}"
                    f"{' (first at ' + format(min(falls), 'g') + ' s)' if falls else ''} | "
                    + " | ".join(cells) + " |")
    return rows


def until_fall(trace: Trace) -> Trace:
    """The trace up to and including its first fallen state (all of it if none fell)."""
    fallen = [R.is_fallen(o, p[2]) for o, p in zip(trace.orientation, trace.base_position,
                                                   strict=True)]
    if not any(fallen):
        return replace(trace, fell=False)
    end = fallen.index(True) + 1
    cut = {f.name: getattr(trace, f.name)[:end] for f in fields(trace)
           if isinstance(getattr(trace, f.name), np.ndarray)}
    return replace(trace, **cut, fell=True)


def run(controllers: list[str], speeds: list[float], seconds: float, trials: int,
        workers: int, graph_dir: Path | None = None, first_seed: int = 0,
        lateral: dict[str, float] | None = None,
        push: tuple[float, float] = (0.0, 0.0),
        stand: tuple[float, float] = (0.0, 1.0)) -> list[dict]:
    """Every (controller, speed, seed) trial, seeds first_seed .. first_seed + trials - 1,
    spread over `workers` processes (graphs on their own ROS domains when `graph_dir` is
    given; lateral: stabiliser overrides, in-process; push, stand: as in `trial`)."""
    from tqdm import tqdm

    from stoch2_analysis.demo import graph_pool

    if lateral:
        if graph_dir is not None:
            raise ValueError("--lateral runs in-process only, not with --graph")
        for c in controllers:  # refused before any trial runs
            with_lateral(make_controller(c), c, lateral)
    check_pushes(*push)  # refused before any trial
    check_stand(stand[0])  # refused before any trial
    check_stand(stand[1], "stand_blend_s")
    jobs = [(c, v, seconds, s, "", lateral, push, stand) for c in controllers for v in speeds
            for s in range(first_seed, first_seed + trials)]
    if graph_dir is not None:
        jobs = [(c, v, t, s, str(graph_dir / Path(c).stem / f"v{v:g}" / f"trial{s}"), None, p,
                 st) for c, v, t, s, _, _, p, st in jobs]
    pool = graph_pool(workers) if graph_dir else ProcessPoolExecutor(max_workers=workers)
    with pool:
        futures = [pool.submit(trial, *job) for job in jobs]
        return [f.result() for f in tqdm(futures, desc="endurance", unit="trial")]


def table(results: list[dict], seconds: float | None) -> list[str]:
    """Markdown: falls, time to fall, speed and yaw drift per controller and speed (seconds:
    the runs' length, None when they differ)."""
    falls_in = f"falls in {seconds:g} s" if seconds else "falls"
    rows = [f"| controller | v_des [m/s] | {falls_in} | first fall at [s] | "
            "speed [m/s] | yaw drift [deg], mean ± std (max abs) | run |",
            "|---|---|---|---|---|---|---|"]
    keys = sorted({(r["controller"], r["v_des"]) for r in results},
                  key=lambda k: (k[0], k[1]))
    for controller, v in keys:
        group = [r for r in results if r["controller"] == controller and r["v_des"] == v]
        falls = [r["seconds_run"] for r in group if r["fell"]]
        yaw = np.array([r["yaw_drift_deg"] for r in group], dtype=float)
        speed = np.array([r["mean_speed_mps"] for r in group], dtype=float)
        rows.append(f"| {controller} | {v:g} | {len(falls)}/{len(group)} | "
                    f"{min(falls) if falls else '–'} | {speed.mean():.2f} ± {speed.std():.2f} | "
                    f"{yaw.mean():.1f} ± {yaw.std():.1f} ({np.abs(yaw).max():.1f}) | "
                    f"{'graph' if group[0].get('graph') else 'in-process'}{_pushes(group[0])}"
                    f"{_stand(group[0])} |")
    return rows


def fall_rate(group: list[dict]) -> dict:
    """Falls per hour of running over runs of any length: falls over the time the runs ran
    (each up to its fall or its end), with the exact 95 % Poisson interval. The rate of a
    constant hazard; a gait that falls mostly in its first seconds is better read from the
    time to the fall."""
    falls = sum(1 for r in group if r["fell"])
    hours = sum(r["seconds_run"] for r in group) / 3600.0
    lower, upper = poisson_interval(falls)
    return {"runs": len(group), "falls": falls, "hours": hours,
            "per_hour": falls / hours, "per_hour_95": (lower / hours, upper / hours)}


def fall_rate_table(results: list[dict]) -> list[str]:
    """Markdown: falls per hour of running per controller, over all its speeds."""
    rows = ["| controller | runs | running time [h] | falls | falls per hour [95 %] |"
            " mean time between falls [min] |", "|---|---|---|---|---|---|"]
    for controller in sorted({r["controller"] for r in results}):
        f = fall_rate([r for r in results if r["controller"] == controller])
        lo, hi = f["per_hour_95"]
        between = (f"{60.0 / f['per_hour']:.0f}" if f["falls"]
                   else f"none in {60.0 * f['hours']:.0f}")
        rows.append(f"| {controller} | {f['runs']} | {f['hours']:.2f} | {f['falls']} | "
                    f"{f['per_hour']:.2f} [{lo:.2f}, {hi:.2f}] | {between} |")
    return rows


def survival(group: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    """Kaplan-Meier estimate of the share of runs still bounding over time: (times [s],
    share just after each), from 1 at 0 s down by each fall; a run that ended without a fall
    leaves the count at its end (runs of different lengths pool correctly)."""
    events = sorted((r["seconds_run"], bool(r["fell"])) for r in group)
    times, shares, share, at_risk = [0.0], [1.0], 1.0, len(events)
    for t, fell in events:
        if fell:
            share *= 1.0 - 1.0 / at_risk
            times.append(t)
            shares.append(share)
        at_risk -= 1
    times.append(max(t for t, _ in events))
    shares.append(share)
    return np.array(times), np.array(shares)


def survival_plot(results: list[dict], path: Path) -> None:
    """One panel per target speed: each controller's share of runs still bounding."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    speeds = sorted({r["v_des"] for r in results})
    width = max(3.2 * len(speeds), 5.0)  # one panel still has room for its legend
    fig, axes = plt.subplots(1, len(speeds), figsize=(width, 3.0), sharey=True, squeeze=False)
    for ax, v in zip(axes[0], speeds, strict=True):
        for controller in sorted({r["controller"] for r in results}):
            group = [r for r in results if r["controller"] == controller and r["v_des"] == v]
            if group:
                t, share = survival(group)
                ax.step(t, share, where="post", label=f"{controller} ({len(group)} runs)")
        ax.set_title(f"command {v:g} m/s")
        ax.set_xlabel("time [s]")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("share of runs still bounding")
    axes[0][-1].legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _stand(row: dict) -> str:
    """', standing S s first, B s crossfade' for a row of runs that start standing, else ''."""
    if not row.get("stand_s"):
        return ""
    return f", standing {row['stand_s']:g} s first, {row['stand_blend_s']:g} s crossfade"


def _pushes(row: dict) -> str:
    """', pushes V m/s every S s' for a row of runs with pushes, else ''."""
    if not row.get("push_speed_mps"):
        return ""
    return f", pushes {row['push_speed_mps']:g} m/s every {row['push_interval_s']:g} s"


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controllers", nargs="+",
                    default=sorted(RELEASED_SCHEDULES) + sorted(RELEASED_POLICIES))
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.5, 1.0, 1.5, 2.0])
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--first-seed", type=int, default=0,
                    help="start-noise seed of the first trial (the study's are 0-4; pick and "
                    "release checks use others)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", type=Path, default=Path("runs/endurance"))
    ap.add_argument("--graph", action="store_true",
                    help="through the node graph (bags under OUT/graph/), not in-process")
    ap.add_argument("--lateral", nargs="+", default=[], metavar="NAME=VALUE",
                    help="replace lateral stabiliser settings of every controller (in-process): "
                    + ", ".join(LATERAL_SETTINGS))
    ap.add_argument("--push-interval", type=float, default=0.0, metavar="S",
                    help="push the body every S s on average (0.5-1.5 x S apart; 0: no pushes)")
    ap.add_argument("--push-speed", type=float, default=0.0, metavar="MPS",
                    help="each push changes the body's horizontal velocity by MPS, random heading")
    ap.add_argument("--stand", type=float, default=0.0, metavar="S",
                    help="each controller holds the standing pose for the first S s of a run "
                    "(StandFirst: started on its feet, not in the air; 0: at once)")
    ap.add_argument("--stand-blend", type=float, default=1.0, metavar="S",
                    help="with --stand: crossfade from the standing pose into the controller's "
                    "action over S s (0: hand over at once)")
    ap.add_argument("--profile", default="",
                    help="a command profile TIME:SPEED,... instead of fixed speeds (in-process)")
    ap.add_argument("--from", dest="from_files", type=Path, nargs="+", default=[],
                    metavar="JSON", help="run nothing: tabulate and plot the runs of these "
                    "endurance.json files together (e.g. two sets of start seeds) into OUT")
    a = ap.parse_args(argv)
    if a.from_files:
        return _tabulate(a.from_files, a.out)
    if a.profile and (a.lateral or a.push_interval or a.push_speed or a.stand):
        print("error: --lateral, pushes and --stand run with fixed speeds, not with --profile",
              file=sys.stderr)
        return 2
    if a.profile:
        return _run_profile(a)
    try:
        results = run(a.controllers, a.speeds, a.seconds, a.trials, a.workers,
                      a.out / "graph" if a.graph else None, a.first_seed,
                      parse_lateral(a.lateral), (a.push_interval, a.push_speed),
                      (a.stand, a.stand_blend))
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    write_results(results, a.out)
    return 0


def write_results(results: list[dict], out: Path) -> None:
    """OUT/endurance.json, OUT/endurance.md (printed too) and OUT/survival.png."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "endurance.json").write_text(json.dumps(results, indent=2) + "\n")
    lengths = sorted({r["seconds"] for r in results if "seconds" in r})
    rows = table(results, lengths[0] if len(lengths) == 1 else None)
    rows += [""] + fall_rate_table(results)
    (out / "endurance.md").write_text("\n".join(rows) + "\n")
    survival_plot(results, out / "survival.png")
    print("\n".join(rows))


RUN_KEYS = frozenset({"controller", "v_des", "fell", "seconds_run", "mean_speed_mps",
                      "yaw_drift_deg"})
"""What a run of endurance.json needs to be tabulated again (--from)."""


def _tabulate(files: list[Path], out: Path) -> int:
    """--from: the runs of earlier endurance.json files, written together into `out`."""
    results = []
    for f in files:
        try:
            rows = json.loads(f.read_text())
        except (OSError, ValueError) as exc:
            print(f"error: {f}: cannot be read as endurance results ({exc})", file=sys.stderr)
            return 2
        if not isinstance(rows, list) or not all(
                isinstance(r, dict) and RUN_KEYS <= r.keys() for r in rows):
            print(f"error: {f}: not a list of endurance runs ({', '.join(sorted(RUN_KEYS))})",
                  file=sys.stderr)
            return 2
        results += rows
    write_results(results, out)
    return 0


def _run_profile(a) -> int:
    try:
        profile = parse_profile(a.profile)
        for c in a.controllers:  # every command of the profile must be one it takes
            agent = make_controller(c)
            for _, v in profile:
                agent.set_command(v)
        with ProcessPoolExecutor(max_workers=a.workers) as pool:
            futures = [pool.submit(profile_trial, c, profile, a.seconds, s)
                       for c in a.controllers
                       for s in range(a.first_seed, a.first_seed + a.trials)]
            results = [f.result() for f in futures]
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "profile.json").write_text(json.dumps(results, indent=2) + "\n")
    rows = profile_table(results)
    (a.out / "profile.md").write_text("\n".join(rows) + "\n")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
