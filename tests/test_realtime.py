"""The realtime driver keeps wall time: a stalled sim process (SIGSTOP/SIGCONT) costs only
the slots the stall covers, and sim time equals wall time since start at the end."""

import json
import signal
import subprocess
import sys
import time

import pytest

from stoch2_analysis.bringup import child_env

SECONDS = 10.0  # [s] sim time of the run (the 60 s case was measured by hand)
PERIOD_S = 0.01
STALL_S = 0.2


def start(module: str, params: dict, log) -> subprocess.Popen:
    """One node as a process, its parameters on the command line."""
    cmd = [sys.executable, "-m", module, "--ros-args"]
    for name, value in params.items():
        cmd += ["-p", f"{name}:={value}"]
    return subprocess.Popen(cmd, env=child_env(), stdout=log, stderr=subprocess.STDOUT)


def wait_for_line(path, text: str, timeout_s: float = 30.0) -> None:
    """Block until `text` shows in the log file at `path`."""
    deadline = time.monotonic() + timeout_s
    while text not in path.read_text():
        assert time.monotonic() < deadline, path.read_text()
        time.sleep(0.05)


def stop(proc: subprocess.Popen) -> None:
    """SIGINT, then kill after a timeout."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="module")
def stalled_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("stall")
    stats = tmp / "sim_stats.json"
    sim_log, policy_log = tmp / "sim.log", tmp / "policy.log"
    with open(sim_log, "w") as slog, open(policy_log, "w") as plog:
        policy = start("stoch2_policy.policy_node", {}, plog)
        sim = start("stoch2_sim.sim_node", {"mode": "realtime", "duration_s": SECONDS,
                                            "watchdog_timeout_s": 5.0,
                                            "stats_file": str(stats)}, slog)
        try:
            wait_for_line(sim_log, "peers ready")
            time.sleep(3.0)
            sim.send_signal(signal.SIGSTOP)
            time.sleep(STALL_S)
            sim.send_signal(signal.SIGCONT)
            code = sim.wait(timeout=SECONDS + 60)
        finally:
            sim.send_signal(signal.SIGCONT)
            stop(sim)
            stop(policy)
    return {"code": code, "stats": json.loads(stats.read_text()), "log": sim_log.read_text()}


def test_a_stall_costs_its_own_slots_and_sim_time_keeps_wall_time(stalled_run):
    assert stalled_run["code"] == 0, stalled_run["log"]
    s = stalled_run["stats"]
    slots = round(SECONDS / PERIOD_S)
    print(f"stall of {STALL_S} s in {SECONDS} s at 100 Hz: missed {s['missed_slots']}, "
          f"late {s['late_steps']}, overruns {s['overruns']}, on time "
          f"{s['on_time_fraction']:.4f}, sim {s['sim_time_s']:.3f} s vs wall {s['wall_s']:.3f} s")
    assert s["missed_slots"] >= 0.9 * STALL_S / PERIOD_S  # the stall is counted ...
    assert s["steps"] + s["missed_slots"] == slots  # ... and every slot is either one
    assert abs(s["sim_time_s"] - s["wall_s"]) < PERIOD_S  # the clock kept wall time
    assert "slots missed" in stalled_run["log"]
    # The old timer lost the grid after one stall (0.29 of the steps on time); one stall
    # must now cost about its own slots, not the rest of the run.
    assert s["on_time_fraction"] >= 0.9
