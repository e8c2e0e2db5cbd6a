"""`make bench`: speed figures of the stack, printed and written to runs/bench.json.

Every figure is measured on one core in this process unless its name says otherwise;
ratios compare figures from the same run. Timing noise on this machine is about 25 %.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from stoch2_policy.action import joint_targets
from stoch2_policy.gait import BoundGait
from stoch2_sim.simulator import SimConfig, Simulator


def _bound_targets(seconds: float, config: SimConfig) -> list[np.ndarray]:
    gait = BoundGait()
    n = round(seconds / config.control_dt_s)
    return [joint_targets(gait.action(k * config.control_dt_s), config.spine_mode).position
            for k in range(n)]


def closure_error_during_bound_mm(seconds: float = 10.0, config: SimConfig = SimConfig()) -> float:
    """Largest closure gap of any leg, sampled every control step of the scripted bound."""
    sim = Simulator(config)
    worst = 0.0
    for target in _bound_targets(seconds, config):
        sim.step(target)
        worst = max(worst, float(sim.closure_gaps_m().max()))
    sim.close()
    return worst * 1000.0


def _raw_physics_rate(config: SimConfig, targets: list[np.ndarray]) -> float:
    """stepSimulation alone, during the same bound: torques held over each control step."""
    sim = Simulator(config)
    p, body, ids = sim.p, sim.body, sim.motor_ids
    physics_s = 0.0
    for target in targets:
        q = np.array([s[0] for s in p.getJointStates(body, ids)])
        tau = np.clip(config.kp * (target - q), -config.torque_limit_nm, config.torque_limit_nm)
        p.setJointMotorControlArray(body, ids, p.TORQUE_CONTROL, forces=tau)
        t0 = time.perf_counter()
        for _ in range(config.substeps):
            p.stepSimulation()
        physics_s += time.perf_counter() - t0
    sim.close()
    return len(targets) * config.substeps / physics_s


def bench_sim(seconds: float = 10.0) -> dict:
    """Raw physics rate, control-step rate, realtime factor and closure error."""
    config = SimConfig()
    targets = _bound_targets(seconds, config)
    raw = _raw_physics_rate(config, targets)
    sim = Simulator(config)
    t0 = time.perf_counter()
    for target in targets:
        sim.step(target)
    control = len(targets) / (time.perf_counter() - t0)
    sim.close()
    return {
        "sim.raw_physics_steps_per_s": round(raw, 1),
        "sim.control_steps_per_s": round(control, 1),
        "sim.realtime_factor": round(control * config.control_dt_s, 2),
        "sim.control_hz": config.control_hz,
        "sim.physics_dt_s": config.physics_dt_s,
        "sim.substeps": config.substeps,
        "sim.solver_iterations": config.solver_iterations,
        "sim.control_over_raw": round(control * config.substeps / raw, 3),
        "sim.closure_error_mm_max": round(closure_error_during_bound_mm(seconds, config), 4),
    }


def _collect_rate(envs: int, steps_per_env: int) -> float:
    """Env steps per second of PPO rollout collection with `envs` worker processes."""
    import torch

    from stoch2_policy.ppo import PPO, ActorCritic, PPOConfig
    from stoch2_policy.train import TrainConfig, collect, make_vector_env

    torch.set_num_threads(1)
    config = TrainConfig(envs=envs)
    vec = make_vector_env(config)
    ppo = PPO(ActorCritic(34, 5), PPOConfig())
    episodes = {"return": np.zeros(envs), "length": np.zeros(envs, dtype=int),
                "done_returns": [], "done_lengths": []}
    obs, _ = vec.reset(seed=0)
    _, obs = collect(vec, ppo, obs, 50, episodes)  # warm up the workers
    t0 = time.perf_counter()
    collect(vec, ppo, obs, steps_per_env, episodes)
    rate = steps_per_env * envs / (time.perf_counter() - t0)
    vec.close()
    return rate


def bench_train(steps_per_env: int = 1500) -> dict:
    """Training throughput with one worker per core, and its scaling over one worker."""
    import os

    cores = os.cpu_count() or 1
    single = _collect_rate(1, steps_per_env)
    parallel = _collect_rate(cores, steps_per_env)
    return {
        "train.workers": cores,
        "train.single_env_steps_per_s": round(single, 1),
        "train.env_steps_per_s": round(parallel, 1),
        "train.scaling_efficiency": round(parallel / (cores * single), 3),
    }


def _pingpong(count: int = 3000) -> float:
    """Round trips per second of a bare rclpy request/response loop between two processes."""
    import subprocess
    import sys

    from stoch2_analysis.bringup import child_env

    env = child_env()
    echo = subprocess.Popen([sys.executable, "-m", "stoch2_analysis.pingpong_node", "echo"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        out = subprocess.run([sys.executable, "-m", "stoch2_analysis.pingpong_node", "ping",
                              str(count)], env=env, capture_output=True, text=True, check=True,
                             timeout=120)
    finally:
        echo.terminate()
        echo.wait(timeout=10)
    return json.loads(out.stdout.strip().splitlines()[-1])["pingpong_per_s"]


def _graph_run(mode: str, seconds: float, folder: Path) -> dict:
    """Sim, policy (scripted) and recorder for `seconds`; the nodes' stats and the bag."""
    from stoch2_analysis.bag_reader import read_raw
    from stoch2_analysis.demo import run_graph
    from stoch2_analysis.evaluate import EvalConfig

    overrides = {"sim_node": {"mode": mode, "watchdog_timeout_s": 30.0,
                              "stats_file": str(folder / "sim_stats.json")},
                 "policy_node": {"stats_file": str(folder / "policy_stats.json")}}
    run_graph(EvalConfig(seconds=seconds), folder, Path("config/demo.yaml"), overrides)
    sim = json.loads((folder / "sim_stats.json").read_text())
    published = sim["published"] + json.loads((folder / "policy_stats.json").read_text())[
        "published"]
    return {"sim": sim, "published": published, "recorded": len(read_raw(folder / "bag")[1]),
            "bag": folder / "bag"}


def bench_graph(lockstep_s: float = 20.0, realtime_s: float = 60.0) -> dict:
    """Round trip, lockstep and realtime loops of the node graph, and the recorder."""
    import tempfile

    from stoch2_analysis.summary import summarize
    from stoch2_analysis.trace import read_trace

    folder = Path(tempfile.mkdtemp(prefix="stoch2-bench-"))
    pingpong = _pingpong()
    lockstep = _graph_run("lockstep", lockstep_s, folder / "lockstep")
    realtime = _graph_run("realtime", realtime_s, folder / "realtime")
    t0 = time.perf_counter()
    summarize(read_trace(realtime["bag"]))
    analysis_s = time.perf_counter() - t0
    return {
        "graph.pingpong_per_s": round(pingpong, 1),
        "graph.lockstep_steps_per_s": round(lockstep["sim"]["steps_per_s"], 1),
        "graph.realtime_on_time_fraction": round(realtime["sim"]["on_time_fraction"], 5),
        "graph.latency_ms_p50": round(realtime["sim"]["latency_ms_p50"], 3),
        "graph.latency_ms_p99": round(realtime["sim"]["latency_ms_p99"], 3),
        "recorder.messages": realtime["recorded"],
        "recorder.lost_messages": realtime["published"] - realtime["recorded"],
        "recorder.lockstep_lost_messages": lockstep["published"] - lockstep["recorded"],
        "analysis.seconds_per_60s_bag": round(analysis_s * 60.0 / realtime_s, 3),
    }


def derived(results: dict) -> dict:
    """Ratios between sections of the same run."""
    out = {}
    if {"graph.pingpong_per_s", "sim.control_steps_per_s"} <= results.keys():
        bound = 1.0 / (1.0 / results["graph.pingpong_per_s"]
                       + 1.0 / results["sim.control_steps_per_s"])
        out["graph.lockstep_bound_steps_per_s"] = round(bound, 1)
        out["graph.lockstep_over_bound"] = round(results["graph.lockstep_steps_per_s"] / bound, 3)
    return out


SECTIONS = {"sim": bench_sim, "train": bench_train, "graph": bench_graph}


def main(argv: list[str] | None = None) -> None:
    """Run the benchmark sections, print them and write the JSON file."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("runs/bench.json"))
    ap.add_argument("--only", choices=sorted(SECTIONS), nargs="*")
    args = ap.parse_args(argv)
    results: dict = {}
    for name in args.only or SECTIONS:
        print(f"[bench] {name} ...", flush=True)
        figures = SECTIONS[name]()
        results.update(figures)
        for key, value in figures.items():
            print(f"  {key:40s} {value}")
    for key, value in derived(results).items():
        results[key] = value
        print(f"  {key:40s} {value}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
