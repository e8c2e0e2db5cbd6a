"""`make bench`: speed figures of the stack, printed and written to runs/bench.json.

Every figure is measured on one core in this process unless its name says otherwise;
ratios compare figures from the same run. Timing noise on this machine is about 25 %.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import signal
import time
from dataclasses import replace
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


def control_rate(config: SimConfig, targets: list[np.ndarray]) -> float:
    """Control steps per second of Simulator.step through `targets` (one fresh simulator)."""
    sim = Simulator(config)
    t0 = time.perf_counter()
    for target in targets:
        sim.step(target)
    rate = len(targets) / (time.perf_counter() - t0)
    sim.close()
    return rate


def _side_by_side_worker(config: SimConfig, targets: list[np.ndarray], barrier, rates) -> None:
    sim = Simulator(config)
    barrier.wait()  # every simulator is built: they step together
    t0 = time.perf_counter()
    for target in targets:
        sim.step(target)
    rates.put(len(targets) / (time.perf_counter() - t0))
    sim.close()


def side_by_side_control_rate(config: SimConfig, targets: list[np.ndarray],
                              count: int) -> float:
    """Control steps per second of `count` bare simulators stepping through `targets` side by
    side, one process each, started together: the sum of their rates (what `count` rollout
    workers could reach if their env, actor and update cost nothing)."""
    ctx = multiprocessing.get_context("fork")
    barrier, rates = ctx.Barrier(count), ctx.Queue()
    procs = [ctx.Process(target=_side_by_side_worker, args=(config, targets, barrier, rates))
             for _ in range(count)]
    for proc in procs:
        proc.start()
    total = sum(rates.get(timeout=600) for _ in procs)
    for proc in procs:
        proc.join()
    return total


def bench_sim(seconds: float = 10.0) -> dict:
    """Raw physics rate, control-step rate, realtime factor and closure error."""
    config = SimConfig()
    targets = _bound_targets(seconds, config)
    raw = _raw_physics_rate(config, targets)
    control = control_rate(config, targets)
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


def train_rate(workers: int, updates: int = 6, eval_every: int = 0,
               overlap: bool | None = None) -> dict:
    """Training throughput of stoch2_policy.runner with `workers` rollout workers: env steps
    per second of whole iterations (rollout + update) after one warm-up iteration, the
    update's share of that time, and the actor's inference time per step in the workers.

    overlap: the iteration's schedule (TrainConfig.overlap); None: the trainer's default."""
    import tempfile

    from stoch2_policy.runner import Runner
    from stoch2_policy.train_config import TrainConfig

    config = TrainConfig(envs=workers, eval_every=eval_every)
    if overlap is not None:
        config = replace(config, overlap=overlap)
    with tempfile.TemporaryDirectory(prefix="stoch2-bench-train-") as folder:
        runner = Runner(config, Path(folder))
        try:
            runner.iterate()  # warm up the workers and the optimiser
            t0 = time.perf_counter()
            rows = [runner.iterate() for _ in range(updates)]
            wall = time.perf_counter() - t0
        finally:
            runner.close()
    busy = sum(r["rollout_s"] + r["update_s"] for r in rows)
    return {"env_steps_per_s": updates * config.ppo.steps_per_env * workers / wall,
            "update_fraction": sum(r["update_s"] for r in rows) / busy,
            "update_s_per_iteration": float(np.mean([r["update_s"] for r in rows])),
            "steps_per_env": config.ppo.steps_per_env,
            "inference_us_per_step": float(np.mean([r["inference_us_per_step"] for r in rows]))}


def fraction_ceiling(run: dict, sim_rate: float, side_by_side_rate: float,
                     workers: int) -> float:
    """The fraction of `workers` x the simulator a run's trainer would reach if its env's own
    Python (prior, IK, observation, reward) cost nothing: each iteration still takes
    steps_per_env steps of the simulators side by side (at side_by_side_rate, their summed
    rate) plus the actor's inference, and then the update."""
    step_s = workers / side_by_side_rate + run["inference_us_per_step"] * 1e-6
    iteration_s = run["steps_per_env"] * step_s + run["update_s_per_iteration"]
    return run["steps_per_env"] * workers / iteration_s / (workers * sim_rate)


def bench_train(updates: int = 10, rounds: int = 3) -> dict:
    """Training throughput with one worker and with one worker per core, in the trainer's
    default schedule (train.*) and in the other one (train.other_*: overlapped update
    against the strictly on-policy one), each against the simulator's own rate.

    This machine's speed drifts by 10 % within a minute, so the simulator's rate is measured
    again right before each round of the four training figures, and each fraction of the
    simulator is the median over `rounds` of the round's own ratio (train.sim_control_steps_
    per_s: the median of those simulator rates). Rates are medians over the rounds.

    Each round also runs one bare simulator per core side by side (train.side_by_side_over_
    sim: their summed rate against cores x one alone), and from it and the round's runs the
    ceilings: the fraction each trainer would reach if its env's own Python cost nothing,
    with its actor and update as measured (train.single_fraction_ceiling, train.fraction_
    ceiling; `fraction_ceiling`)."""
    from stoch2_policy.train_config import TrainConfig

    cores = os.cpu_count() or 1
    default = TrainConfig().overlap
    config = SimConfig()
    targets = _bound_targets(10.0, config)
    cases = {"single": (1, None), "parallel": (cores, None),
             "other_single": (1, not default), "other_parallel": (cores, not default)}
    runs: dict[str, list[dict]] = {k: [] for k in cases}
    sims, side = [], []
    for _ in range(rounds):
        sims.append(control_rate(config, targets))
        side.append(side_by_side_control_rate(config, targets, cores))
        for name, (workers, overlap) in cases.items():
            runs[name].append(train_rate(workers, updates, overlap=overlap))

    def median(name: str, key: str) -> float:
        return float(np.median([r[key] for r in runs[name]]))

    def fraction(name: str) -> float:
        workers = cases[name][0]
        return round(float(np.median([r["env_steps_per_s"] / (workers * sim)
                                      for r, sim in zip(runs[name], sims, strict=True)])), 3)

    def ceiling(name: str) -> float:
        workers = cases[name][0]
        return round(float(np.median([
            fraction_ceiling(r, sim, sim if workers == 1 else pair, workers)
            for r, sim, pair in zip(runs[name], sims, side, strict=True)])), 3)

    single, parallel = median("single", "env_steps_per_s"), median("parallel", "env_steps_per_s")
    return {
        "train.workers": cores,
        "train.overlap": default,
        "train.rounds": rounds,
        "train.sim_control_steps_per_s": round(float(np.median(sims)), 1),
        "train.single_env_steps_per_s": round(single, 1),
        "train.env_steps_per_s": round(parallel, 1),
        "train.single_fraction_of_sim": fraction("single"),
        "train.fraction_of_sim": fraction("parallel"),
        "train.scaling_efficiency": round(parallel / (cores * single), 3),
        "train.sim_side_by_side_control_steps_per_s": round(float(np.median(side)), 1),
        "train.side_by_side_over_sim": round(float(np.median(
            [pair / (cores * sim) for pair, sim in zip(side, sims, strict=True)])), 3),
        "train.single_fraction_ceiling": ceiling("single"),
        "train.fraction_ceiling": ceiling("parallel"),
        "train.update_fraction": round(median("parallel", "update_fraction"), 4),
        "train.single_update_fraction": round(median("single", "update_fraction"), 4),
        "train.inference_us_per_step": round(median("parallel", "inference_us_per_step"), 2),
        "train.other_single_env_steps_per_s": round(median("other_single", "env_steps_per_s"), 1),
        "train.other_env_steps_per_s": round(median("other_parallel", "env_steps_per_s"), 1),
        "train.other_single_fraction_of_sim": fraction("other_single"),
        "train.other_fraction_of_sim": fraction("other_parallel"),
        "train.other_update_fraction": round(median("other_parallel", "update_fraction"), 4),
    }


def bench_sb3(updates: int = 20, rounds: int = 2) -> dict:
    """This trainer against Stable-Baselines3 PPO on Stoch2Bound-v0, side by side: the same
    env settings, worker processes, rollout length, batch, epochs, networks and steps.
    Neither runs periodic checks. The two alternate for `rounds` rounds (this machine's
    speed drifts) and the speed-up is the median of each round's ratio. Each round also
    steps one bare simulator per worker side by side: sb3.ceiling_speedup is their summed
    rate against SB3's, the speed-up of a trainer whose env, actor and update cost nothing.
    Needs stable-baselines3 (`make bench-sb3` installs it)."""
    workers = os.cpu_count() or 1
    config = SimConfig()
    targets = _bound_targets(10.0, config)
    ours, sb3, bare = [], [], []
    for _ in range(rounds):
        ours.append(train_rate(workers, updates)["env_steps_per_s"])
        sb3.append(_sb3_rate(workers, updates))
        bare.append(side_by_side_control_rate(config, targets, workers))
    return {"sb3.workers": workers, "sb3.env_steps": updates * 512 * workers,
            "sb3.rounds": rounds,
            "sb3.ours_env_steps_per_s": round(float(np.median(ours)), 1),
            "sb3.sb3_env_steps_per_s": round(float(np.median(sb3)), 1),
            "sb3.speedup": round(float(np.median(np.array(ours) / np.array(sb3))), 2),
            # a trainer whose env, actor and update cost nothing: bare simulators side by side
            "sb3.sim_side_by_side_control_steps_per_s": round(float(np.median(bare)), 1),
            "sb3.ceiling_speedup": round(float(np.median(np.array(bare) / np.array(sb3))), 2)}


def _sb3_rate(workers: int, updates: int) -> float:
    """Env steps per second of SB3's PPO learn() after one warm-up rollout."""
    import torch
    from stable_baselines3 import PPO as SB3PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    from stoch2_policy.ppo import PPOConfig

    torch.set_num_threads(1)
    cfg = PPOConfig()
    vec = make_vec_env("Stoch2Bound-v0", n_envs=workers, seed=0, vec_env_cls=SubprocVecEnv,
                       vec_env_kwargs={"start_method": "fork"})
    batch = cfg.steps_per_env * workers // cfg.minibatches
    model = SB3PPO("MlpPolicy", vec, n_steps=cfg.steps_per_env, batch_size=batch,
                   n_epochs=cfg.epochs, learning_rate=cfg.lr, gamma=cfg.gamma,
                   gae_lambda=cfg.gae_lambda, clip_range=cfg.clip, ent_coef=cfg.entropy_coef,
                   vf_coef=cfg.value_coef, max_grad_norm=cfg.max_grad_norm, device="cpu",
                   policy_kwargs={"net_arch": {"pi": [128, 64], "vf": [128, 64]}}, seed=0)
    model.learn(cfg.steps_per_env * workers)  # warm up
    steps = updates * cfg.steps_per_env * workers
    t0 = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    rate = steps / (time.perf_counter() - t0)
    vec.close()
    return rate


def _run_beside(side: list[list[str]], ping: list[str]) -> float:
    """Start the `side` modules (python -m ...), run the `ping` module's command to its end,
    stop the side ones (SIGINT, then SIGKILL after 10 s: never leave one spinning on a core);
    the pingpong_per_s the ping printed last."""
    import subprocess
    import sys

    from stoch2_analysis.bringup import child_env

    env = child_env()
    procs = [subprocess.Popen([sys.executable, "-m", *args], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for args in side]
    try:
        out = subprocess.run([sys.executable, "-m", *ping], env=env, capture_output=True,
                             text=True, check=True, timeout=120)
    finally:
        for proc in procs:
            proc.send_signal(signal.SIGINT)
        for proc in procs:
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=10)
    return json.loads(out.stdout.strip().splitlines()[-1])["pingpong_per_s"]


PINGPONG = "stoch2_analysis.pingpong_node"


def _pingpong(count: int = 3000) -> float:
    """Round trips per second of a bare rclpy request/response loop between two processes."""
    return _run_beside([[PINGPONG, "echo"]], [PINGPONG, "ping", str(count)])


def _contract_pingpong(folder: Path, count: int = 3000) -> float:
    """Round trips per second of the graph ping-pong (stoch2_analysis.pingpong_node
    graph_ping): the contract's four state messages out and one command back each round,
    with the recorder recording all five topics, and nothing else (no physics, no policy)."""
    from stoch2_analysis.pingpong_node import graph_topic
    from stoch2_sim import interfaces as I

    topics = ",".join(f"{graph_topic(t)}={t.msg_type}" for t in I.TOPICS)
    recorder = ["stoch2_analysis.recorder_node", "--ros-args", "-p",
                f"out:={folder / 'contract_bag'}", "-p", f"topics:=[{topics}]"]
    return _run_beside([recorder, [PINGPONG, "graph_echo"]],
                       [PINGPONG, "graph_ping", str(count), "1"])


def _graph_run(mode: str, seconds: float, folder: Path, sim: dict | None = None,
               cpus: tuple = ()) -> dict:
    """Sim, policy (scripted) and recorder for `seconds`; the nodes' stats and the bag.

    sim: extra sim_node parameters (e.g. the control and physics periods); cpus: the
    bring-up's CPU pinning."""
    from stoch2_analysis.bag_reader import read_raw
    from stoch2_analysis.demo import run_graph
    from stoch2_analysis.evaluate import EvalConfig

    priority = RT_PRIORITY if mode == "realtime" else 0
    overrides = {"sim_node": {"mode": mode, "watchdog_timeout_s": 30.0,
                              "stats_file": str(folder / "sim_stats.json"),
                              "rt_priority": priority, **(sim or {})},
                 "policy_node": {"stats_file": str(folder / "policy_stats.json"),
                                 "rt_priority": priority}}
    run_graph(EvalConfig(seconds=seconds), folder, Path("config/demo.yaml"), overrides, cpus)
    sim = json.loads((folder / "sim_stats.json").read_text())
    published = sim["published"] + json.loads((folder / "policy_stats.json").read_text())[
        "published"]
    return {"sim": sim, "published": published, "recorded": len(read_raw(folder / "bag")[1]),
            "bag": folder / "bag"}


RT_PRIORITY = 50
"""SCHED_FIFO priority of the sim's and the policy's loop threads in the realtime runs,
as a robot's driver and controller run (ros2_control's default is 50); a node refused
it logs a warning and runs normally. Lockstep runs at normal priority, as its bound's
parts (ping-pong, the sim section) are measured."""

def pinned_cpus() -> tuple:
    """The lockstep graph pinned as a robot's stack would pin it: the driver alone on one
    CPU, the policy and the recorder on another (() with fewer than 2 CPUs)."""
    cpus = sorted(os.sched_getaffinity(0))
    if len(cpus) < 2:
        return ()
    return (("sim", (cpus[0],)), ("policy", (cpus[1],)), ("recorder", (cpus[1],)))


REALTIME_RATES_HZ = (100, 200, 500)
"""Control rates of the realtime runs: those motor drivers of legged robots run at."""


def periods_for(rate_hz: int, max_physics_dt_s: float = SimConfig().physics_dt_s) -> dict:
    """control_dt_s of `rate_hz` and the largest physics step <= max_physics_dt_s that
    divides it (100 Hz: 2 ms x 5; 200 Hz: 1.67 ms x 3; 500 Hz: 2 ms x 1)."""
    control = 1.0 / rate_hz
    return {"control_dt_s": control,
            "physics_dt_s": control / math.ceil(control / max_physics_dt_s - 1e-9)}


def _realtime_figures(rate_hz: int, seconds: float, folder: Path) -> tuple[dict, dict]:
    """One realtime run at `rate_hz`: its bench figures and the run."""
    run = _graph_run("realtime", seconds, folder / f"realtime_{rate_hz}hz", periods_for(rate_hz))
    s, key = run["sim"], f"graph.realtime_{rate_hz}hz"
    return {f"{key}_on_time_fraction": round(s["on_time_fraction"], 5),
            f"{key}_latency_ms_p50": round(s["latency_ms_p50"], 3),
            f"{key}_latency_ms_p99": round(s["latency_ms_p99"], 3),
            f"{key}_missed_slots": s["missed_slots"],
            f"{key}_late_steps": s["late_steps"],
            f"{key}_overruns": s["overruns"],
            f"{key}_lost_messages": run["published"] - run["recorded"]}, run


def _in_run_bound(pingpong: float, sim: dict) -> dict:
    """Lockstep against a bound from the same run: a round trip plus the sim node's own
    mean Simulator.step time (the sim section's rate is taken in another process)."""
    bound = 1.0 / (1.0 / pingpong + sim["sim_step_ms_mean"] * 1e-3)
    return {"graph.lockstep_sim_step_ms": round(sim["sim_step_ms_mean"], 3),
            "graph.lockstep_in_run_bound_steps_per_s": round(bound, 1),
            "graph.lockstep_over_in_run_bound": round(sim["steps_per_s"] / bound, 3)}


def bench_graph(lockstep_s: float = 20.0, realtime_s: float = 60.0,
                other_rates_s: float = 20.0) -> dict:
    """Round trip (bare, and with the contract's messages and a recorder), lockstep and
    realtime loops of the node graph, and the recorder.

    Realtime runs `realtime_s` at 100 Hz and `other_rates_s` at each other rate."""
    import tempfile

    from stoch2_analysis.summary import summarize
    from stoch2_analysis.trace import read_trace

    folder = Path(tempfile.mkdtemp(prefix="stoch2-bench-"))
    pingpong = _pingpong()
    contract = _contract_pingpong(folder)
    lockstep = _graph_run("lockstep", lockstep_s, folder / "lockstep")
    cpus = pinned_cpus()
    pinned = (_graph_run("lockstep", lockstep_s, folder / "lockstep_pinned", cpus=cpus)
              if cpus else None)
    rates: dict = {}
    for hz in REALTIME_RATES_HZ:
        figures, run = _realtime_figures(hz, realtime_s if hz == 100 else other_rates_s,
                                         folder)
        rates.update(figures)
        if hz == 100:
            realtime = run
    t0 = time.perf_counter()
    summarize(read_trace(realtime["bag"]))
    analysis_s = time.perf_counter() - t0
    return {
        "graph.pingpong_per_s": round(pingpong, 1),
        "graph.contract_pingpong_per_s": round(contract, 1),
        "graph.lockstep_steps_per_s": round(lockstep["sim"]["steps_per_s"], 1),
        **_in_run_bound(pingpong, lockstep["sim"]),
        **({"graph.lockstep_pinned_steps_per_s": round(pinned["sim"]["steps_per_s"], 1),
            "graph.lockstep_pinned_sim_step_ms": round(pinned["sim"]["sim_step_ms_mean"], 3)}
           if pinned else {}),
        "graph.realtime_on_time_fraction": rates["graph.realtime_100hz_on_time_fraction"],
        "graph.latency_ms_p50": rates["graph.realtime_100hz_latency_ms_p50"],
        "graph.latency_ms_p99": rates["graph.realtime_100hz_latency_ms_p99"],
        **rates,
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
        if "graph.contract_pingpong_per_s" in results:  # the contract's messages, recorded
            contract = 1.0 / (1.0 / results["graph.contract_pingpong_per_s"]
                              + 1.0 / results["sim.control_steps_per_s"])
            out["graph.lockstep_contract_bound_steps_per_s"] = round(contract, 1)
            out["graph.lockstep_over_contract_bound"] = round(
                results["graph.lockstep_steps_per_s"] / contract, 3)
        if "graph.lockstep_pinned_steps_per_s" in results:
            out["graph.lockstep_pinned_over_bound"] = round(
                results["graph.lockstep_pinned_steps_per_s"] / bound, 3)
    return out


SECTIONS = {"sim": bench_sim, "train": bench_train, "graph": bench_graph, "sb3": bench_sb3}
DEFAULT_SECTIONS = ("sim", "train", "graph")  # sb3 needs stable-baselines3: make bench-sb3


def main(argv: list[str] | None = None) -> None:
    """Run the benchmark sections, print them and write the JSON file."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("runs/bench.json"))
    ap.add_argument("--only", choices=sorted(SECTIONS), nargs="*")
    args = ap.parse_args(argv)
    results: dict = {}
    for name in args.only or DEFAULT_SECTIONS:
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
