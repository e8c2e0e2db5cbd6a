"""`make demo`: the node graph in lockstep for 10 s of sim time, a bag, and its summary.

Sim, policy and recorder run as separate processes (stoch2_analysis.bringup) with the
settings of an in-process evaluation (EvalConfig), so the summary printed here -- the
analysis of the bag -- can be checked against `python -m stoch2_analysis.evaluate`.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import shutil
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import yaml

from stoch2_analysis import bringup
from stoch2_analysis.analyze import SETTINGS_FILE, recorded_settings
from stoch2_analysis.bag_reader import read_bag
from stoch2_analysis.evaluate import EvalConfig
from stoch2_analysis.render import render_gif
from stoch2_analysis.report import write_report
from stoch2_analysis.summary import aggregate, format_summary, summarize
from stoch2_analysis.trace import Trace, read_trace
from stoch2_analysis.viz import add_visualisation
from stoch2_sim import interfaces as I

DEFAULT_CONTROLLER = "spine"


def graph_parameters(config: EvalConfig, template: Path, seconds: float) -> dict:
    """The bring-up's ros__parameters, complete: SimConfig's and SimNodeSettings' defaults,
    then what the template names, then the evaluation's own settings (spine, seed, start
    noise, duration, the spine torque limit, pushes and a standing start where it names
    them), so an edit of the template's physics shows in the run."""
    params = yaml.safe_load(template.read_text())
    for node in ("sim_node", "policy_node", "recorder_node"):
        params.setdefault(node, {}).setdefault("ros__parameters", {})
    sim = params["sim_node"]["ros__parameters"]
    trial = config.sim_config(0)
    sim.update(spine_mode=trial.spine_mode, seed=trial.seed,
               start_noise_rad=trial.start_noise_rad, duration_s=float(seconds))
    if config.spine_torque_limit_nm is not None:  # else the template's
        sim["spine_torque_limit_nm"] = config.spine_torque_limit_nm
    if trial.pushes:  # else the template's
        sim.update(push_interval_s=trial.push_interval_s, push_speed_mps=trial.push_speed_mps)
    params["sim_node"]["ros__parameters"] = I.to_parameters(*I.from_parameters(sim))
    params["policy_node"]["ros__parameters"].update(controller=config.controller,
                                                    spine_mode=config.spine,
                                                    v_des=float(config.v_des))
    if config.stand_s:  # else the template's
        params["policy_node"]["ros__parameters"].update(
            stand_s=float(config.stand_s), stand_blend_s=float(config.stand_blend_s))
    return params


def run_graph(config: EvalConfig, out: Path, template: Path,
              node_overrides: dict | None = None,
              cpus: tuple[tuple[str, tuple[int, ...]], ...] = ()) -> tuple[dict, Trace]:
    """Bring the graph up with `config`'s settings, record out/bag, summarise the bag.

    node_overrides: extra ros__parameters per node name (e.g. the sim's mode).
    cpus: the bring-up's CPU pinning (bringup.BringupConfig.cpus).
    """
    out.mkdir(parents=True, exist_ok=True)
    params = graph_parameters(config, template, config.seconds)
    for node, values in (node_overrides or {}).items():
        params[node]["ros__parameters"].update(values)
    params_path = out / "params.yaml"
    params_path.write_text(yaml.safe_dump(params))
    bag = out / "bag"
    codes = bringup.run(bringup.BringupConfig(config=str(params_path), out=str(bag),
                                              duration_s=config.seconds,
                                              log_dir=str(out / "logs"), cpus=cpus))
    if any(codes.values()):
        raise RuntimeError(f"a node failed: exit codes {codes}; logs in {out / 'logs'}")
    shutil.copy(params_path, bag / SETTINGS_FILE)
    trace = read_trace(bag)
    result = aggregate([summarize(trace)], config)
    result["source"] = f"bag {bag}"
    result["topic_counts"] = {t: len(m) for t, m in read_bag(bag).items()}
    return result, trace


def _own_domain(free) -> None:
    """Pool initialiser: this worker's graphs run on a ROS domain of their own."""
    os.environ["ROS_DOMAIN_ID"] = str(free.get())


def graph_pool(workers: int) -> ProcessPoolExecutor:
    """`workers` processes for run_graph, each on its own ROS domain (the current
    ROS_DOMAIN_ID and the next ones), so that graphs running at once do not meet."""
    workers = max(1, workers)
    base = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    free = multiprocessing.Manager().Queue()
    for k in range(workers):
        free.put((base + k) % 233)
    return ProcessPoolExecutor(workers, initializer=_own_domain, initargs=(free,))


def run_demo(config: EvalConfig, out: Path, template: Path) -> dict:
    """The demo: the graph run, its summary.json, report and a gait GIF."""
    result, trace = run_graph(config, out, template)
    (out / "summary.json").write_text(json.dumps(result, indent=2) + "\n")
    gif = render_gif(replace(config, seconds=3.0), out / "gait.gif",
                     tiles=out / "gait_tiles.png")
    metrics = {f"{config.controller} ({config.spine})": {
        **result["per_trial"][0], "falls": result["falls"],
        "settings": recorded_settings(out / "bag")}}
    write_report({label: trace for label in metrics}, metrics, out, gif=gif.name,
                 tiles="gait_tiles.png")
    add_visualisation(out / "bag")  # /tf and /robot_description, for Foxglove
    return result


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controller", default=DEFAULT_CONTROLLER)
    ap.add_argument("--spine", choices=("active", "rigid"), default="active")
    ap.add_argument("--v-des", type=float, default=2.0,
                    help="command of a speed-conditioned policy [m/s]")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--config", type=Path, default=Path("config/demo.yaml"))
    ap.add_argument("--out", type=Path, default=Path("runs/latest"))
    a = ap.parse_args(argv)
    config = EvalConfig(controller=a.controller, spine=a.spine, v_des=a.v_des, seconds=a.seconds)
    print(f"demo: sim, policy ({a.controller}) and recorder in lockstep for {a.seconds} s ...",
          flush=True)
    try:
        result = run_demo(config, a.out, a.config)
    except (RuntimeError, ValueError, OSError) as exc:
        print(f"demo: {exc}", file=sys.stderr)
        return 1
    print(format_summary(result))
    print(f"  bag             {a.out / 'bag'}  {result['topic_counts']}")
    print(f"wrote {a.out / 'summary.json'}, {a.out / 'report.md'} (plots), "
          f"{a.out / 'gait.gif'} and {a.out / 'gait_tiles.png'}; the bag has /tf and "
          "/robot_description for Foxglove (layout: config/foxglove_layout.json)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
