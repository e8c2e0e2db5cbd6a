"""Bring up sim, policy and recorder as separate processes and leave a bag.

    python -m stoch2_analysis.bringup --config config/demo.yaml --duration 10 \
        --out runs/latest/bag

`--cpus sim=0 policy=1 recorder=1` pins each node's process to CPUs, as `taskset -c` or a
launch file's prefix would on a robot.

Runs for `duration` seconds of sim time (the sim node exits then) or until Ctrl-C, then
stops sim and policy (SIGINT, SIGTERM after a timeout) and the recorder last, so that it
finalises the bag with everything the others published. DDS stays on this machine
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST is set for every child).
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

NODES = (("recorder", "stoch2_analysis.recorder_node"), ("policy", "stoch2_policy.policy_node"),
         ("sim", "stoch2_sim.sim_node"))
"""Start order; the recorder starts first and stops last."""


@dataclass(frozen=True)
class BringupConfig:
    """One bring-up."""

    config: str  # ros__parameters YAML with sections sim_node, policy_node, recorder_node
    out: str  # bag directory (replaced when it holds only a previous bag)
    duration_s: float = 10.0  # [s] sim time; 0: until Ctrl-C
    stop_timeout_s: float = 5.0  # [s] wall wait after SIGINT before SIGTERM (then SIGKILL)
    drain_s: float = 0.5  # [s] wall pause before stopping the recorder
    log_dir: str = ""  # each node's output goes to <log_dir>/<node>.log; empty: inherited
    wall_limit_s: float = 0.0  # [s] wall-clock limit on the whole run (0: none)
    recorder_nice: int = 0  # > 0: the recorder yields the CPU to the control loop (its
    #                         session's scheduling group too: _autogroup_nice). 0: the
    #                         same share; at 5 a loaded make test once recorded no
    #                         /joint_commands in a 5 s run (late discovery, docs/interfaces.md)
    cpus: tuple[tuple[str, tuple[int, ...]], ...] = ()  # (node, CPUs) to pin it to, as
    #                                                   `taskset -c` would; absent: any CPU


def parse_cpus(items: list[str]) -> tuple[tuple[str, tuple[int, ...]], ...]:
    """['sim=0', 'policy=1,2'] -> BringupConfig.cpus; a clear error naming a node this
    bring-up does not start or a CPU this process may not run on."""
    allowed = os.sched_getaffinity(0)
    names = [name for name, _ in NODES]
    out = []
    for item in items:
        node, sep, cpus = item.partition("=")
        if not sep or node not in names:
            raise ValueError(f"--cpus takes NODE=CPU[,CPU...] with NODE one of {names}, "
                             f"got {item!r}")
        try:
            ids = tuple(sorted({int(c) for c in cpus.split(",")}))
        except ValueError:
            raise ValueError(f"--cpus {node}: CPUs must be integers, got {cpus!r}") from None
        bad = [c for c in ids if c not in allowed]
        if bad:
            raise ValueError(f"--cpus {node}: CPU {bad[0]} is not one this machine lets us use "
                             f"({sorted(allowed)})")
        out.append((node, ids))
    return tuple(out)


AUTOGROUP = Path("/proc/self/autogroup")


def _autogroup_nice(nice: int, tries: int = 5) -> None:
    """Give the calling process's scheduling group the nice level `nice`.

    Under Linux's autogroup scheduling (kernel.sched_autogroup_enabled, on in most
    distributions' kernels) every session is a scheduling group, and CPU time is shared
    between groups first: a process's own nice level only ranks it among the processes of
    its session. Each node starts in a session of its own, so its nice level means nothing
    against the other nodes unless its group gets it too. Without autogroups there is no
    file and nothing to do. The kernel lets an unprivileged process raise its group's
    nice level at most once per 0.1 s across the machine (EAGAIN): retried. Only a session
    leader does it: a process in its parent's session would renice that whole session."""
    if os.getsid(0) != os.getpid():
        return
    for attempt in range(tries):
        try:
            AUTOGROUP.write_text(str(nice))
            return
        except FileNotFoundError:
            return
        except BlockingIOError:
            time.sleep(0.11 * (attempt + 1))


def _child_setup(nice: int, cpus: tuple[int, ...]):
    """What a node's process does before it starts, in its new session: its nice level
    (its own and its scheduling group's) and CPU set (every thread it creates, DDS ones
    included, inherits both)."""
    if not (nice or cpus):
        return None

    def setup() -> None:
        if nice:
            os.nice(nice)
            _autogroup_nice(nice)
        if cpus:
            os.sched_setaffinity(0, cpus)
    return setup


def child_env(base: dict | None = None) -> dict:
    """The environment of the nodes: DDS on loopback, unbuffered output."""
    env = dict(os.environ if base is None else base)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    return env


def node_command(module: str, config: BringupConfig) -> list[str]:
    """The command line of one node."""
    cmd = [sys.executable, "-m", module, "--ros-args", "--params-file", config.config]
    if module.endswith("sim_node"):
        cmd += ["-p", f"duration_s:={float(config.duration_s)}"]
    if module.endswith("recorder_node"):
        cmd += ["-p", f"out:={config.out}"]
    return cmd


def _clear_old_bag(out: Path) -> None:
    if not out.exists():
        return
    if not all(p.suffix in (".mcap", ".yaml") for p in out.iterdir()):
        raise SystemExit(f"bringup: {out} exists and is not a bag; not replacing it")
    shutil.rmtree(out)


def _stop(name: str, proc: subprocess.Popen, timeout_s: float) -> int:
    """SIGINT, then SIGTERM, then SIGKILL; returns the exit code."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if proc.poll() is not None:
            break
        proc.send_signal(sig)
        try:
            proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            print(f"bringup: {name} ignored {signal.Signals(sig).name}", file=sys.stderr)
    return proc.wait()


def _start(config: BringupConfig, env: dict) -> dict[str, subprocess.Popen]:
    procs = {}
    for name, module in NODES:
        out = None
        if config.log_dir:
            Path(config.log_dir).mkdir(parents=True, exist_ok=True)
            out = open(Path(config.log_dir) / f"{name}.log", "w")  # noqa: SIM115
        nice = config.recorder_nice if name == "recorder" else 0
        cpus = dict(config.cpus).get(name, ())
        procs[name] = subprocess.Popen(node_command(module, config), env=env, stdout=out,
                                       stderr=subprocess.STDOUT if out else None,
                                       start_new_session=True,
                                       preexec_fn=_child_setup(nice, cpus))
    return procs


def _wait_for_sim(procs: dict[str, subprocess.Popen], config: BringupConfig) -> str:
    """Block until the sim exits (duration reached), a node dies, a signal, or the limit."""
    caught: list[int] = []

    def handler(signum, frame) -> None:
        caught.append(signum)
    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _poll(procs, config, caught)
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def _poll(procs: dict[str, subprocess.Popen], config: BringupConfig, caught: list) -> str:
    t0 = time.monotonic()
    while not caught:
        for name, proc in procs.items():
            if proc.poll() is not None:
                return name
        if config.wall_limit_s and time.monotonic() - t0 > config.wall_limit_s:
            return "timeout"
        time.sleep(0.05)
    print(f"bringup: {signal.Signals(caught[0]).name}, stopping", file=sys.stderr)
    return "interrupted"


def run(config: BringupConfig, env: dict | None = None) -> dict[str, int]:
    """Start the three nodes, wait, stop them in order; returns each node's exit code."""
    out = Path(config.out)
    _clear_old_bag(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    procs = _start(config, child_env(env))
    reason = _wait_for_sim(procs, config)
    if reason not in ("sim", "interrupted"):
        print(f"bringup: stopping early ({reason} ended first)", file=sys.stderr)
    codes = {name: _stop(name, procs[name], config.stop_timeout_s) for name in ("sim", "policy")}
    time.sleep(config.drain_s)
    codes["recorder"] = _stop("recorder", procs["recorder"], config.stop_timeout_s)
    return codes


def parse_args(argv: list[str] | None = None) -> BringupConfig:
    """Command line -> BringupConfig."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="config/demo.yaml")
    ap.add_argument("--duration", type=float, default=10.0, help="sim seconds (0: until ^C)")
    ap.add_argument("--out", default="runs/latest/bag")
    ap.add_argument("--log-dir", default="", help="write each node's output to a file here")
    ap.add_argument("--cpus", nargs="+", default=[], metavar="NODE=CPUS",
                    help="pin nodes to CPUs, e.g. sim=0 policy=1 recorder=1")
    args = ap.parse_args(argv)
    try:
        cpus = parse_cpus(args.cpus)
    except ValueError as exc:
        ap.error(str(exc))
    return BringupConfig(config=args.config, out=args.out, duration_s=args.duration,
                         log_dir=args.log_dir, cpus=cpus)


def main(argv: list[str] | None = None) -> int:
    """CLI entry point: run, then print the bag's topic counts and metrics."""
    config = parse_args(argv)
    if not Path(config.config).is_file():
        print(f"bringup: config {config.config} not found", file=sys.stderr)
        return 2
    codes = run(config)
    print(f"bringup: exit codes {codes}")
    from stoch2_analysis.bag_reader import read_bag
    from stoch2_analysis.trace import main as bag_main

    counts = {topic: len(items) for topic, items in read_bag(config.out).items()}
    print(f"bringup: bag {config.out}: {counts}")
    return bag_main([config.out]) or int(any(codes.values()))


if __name__ == "__main__":
    sys.exit(main())
