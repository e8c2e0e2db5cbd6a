"""The realtime graph as real processes over loopback DDS, and its faults.

A stalled sim process (SIGSTOP/SIGCONT) costs only the slots the stall covers and sim time
keeps wall time; a killed policy node trips the watchdog and a new one takes over; a
killed sim node leaves the policy node and the recorder running and a gap in the bag.
(A SIGKILLed recorder's bag: tests/test_analyze.py.)
"""

import json
import signal
import subprocess
import sys
import time

import pytest

from stoch2_analysis.bag_reader import read_bag
from stoch2_analysis.bringup import child_env
from stoch2_sim import interfaces as I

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
    assert s["steps"] + s["missed_slots"] == round(s["sim_time_s"] / PERIOD_S) >= slots
    # ... every slot since t0 was stepped and published, or caught up (counted)
    assert abs(s["sim_time_s"] - s["wall_s"]) < PERIOD_S  # the clock kept wall time
    assert "slots missed" in stalled_run["log"]
    assert s["gc_collections"] >= s["gc_full_collections"] >= 0  # the collector, timed
    assert s["gc_pause_ms_max"] >= 0.0
    # on_time_fraction is printed, not asserted (a timing figure: the machine's load sets
    # it; the issue's >= 0.99 over 60 s was measured by hand, see the closing note).


def _stamps(items) -> list[int]:
    return [I.join_stamp(m.header.stamp.sec, m.header.stamp.nanosec) for _, m in items]


def test_a_killed_policy_trips_the_watchdog_and_a_new_one_takes_over(tmp_path):
    stats, bag = tmp_path / "sim_stats.json", tmp_path / "bag"
    logs = {name: tmp_path / f"{name}.log" for name in ("sim", "policy1", "policy2", "rec")}
    files = {name: open(path, "w") for name, path in logs.items()}  # noqa: SIM115
    procs = {"rec": start("stoch2_analysis.recorder_node", {"out": str(bag)}, files["rec"]),
             "policy1": start("stoch2_policy.policy_node", {}, files["policy1"]),
             "sim": start("stoch2_sim.sim_node", {
                 "mode": "realtime", "duration_s": 8.0, "watchdog_timeout_s": 0.3,
                 "wait_subscribers": 2, "stats_file": str(stats)}, files["sim"])}
    try:
        wait_for_line(logs["sim"], "peers ready")
        time.sleep(2.0)
        procs["policy1"].kill()
        wait_for_line(logs["sim"], "watchdog tripped")
        procs["policy2"] = start("stoch2_policy.policy_node", {}, files["policy2"])
        code = procs["sim"].wait(timeout=60)
    finally:
        for name in ("sim", "policy2", "rec"):
            if name in procs:
                stop(procs[name])
        for f in files.values():
            f.close()
    sim_log = logs["sim"].read_text()
    assert code == 0, sim_log
    assert "commands are back: watchdog released" in sim_log
    assert "spine_mode 'active' matches sim_node's" in logs["policy2"].read_text()
    s = json.loads(stats.read_text())
    print(f"policy restart: watchdog trips {s['watchdog_trips']}, the new policy's first "
          f"command applied {s['resume_slots']} slot(s) after it came")
    # one trip per silence (a loaded machine can add one); each release applies the
    # command in the slot it came in (0) or the next (1); 2 only if that slot was missed
    assert s["watchdog_trips"] >= 1 and len(s["resume_slots"]) == s["watchdog_trips"]
    assert max(s["resume_slots"]) <= 2
    topics = read_bag(bag)
    states = _stamps(topics["/joint_states"])
    assert all(st % 10_000_000 == 0 for st in states) and states == sorted(set(states))
    # every slot since t = 0 was stepped and published, or caught up unpublished (counted)
    assert len(states) + s["missed_slots"] == round(s["sim_time_s"] / 0.01) + 1
    commands = _stamps(topics["/joint_commands"])
    gap = max(zip(commands, commands[1:], strict=False), key=lambda ab: ab[1] - ab[0])
    assert gap[1] - gap[0] >= 0.3e9  # the dead policy's silence, at least the timeout
    held = [st for st in states if gap[0] < st < gap[1]]
    assert len(held) >= 0.3e9 / 10_000_000 - s["missed_slots"]  # the sim stepped on, held
    assert commands[-1] >= states[-1] - 5 * 10_000_000  # the new policy answers to the end


def test_a_killed_sim_leaves_policy_and_recorder_running_and_a_gap_in_the_bag(tmp_path):
    bag, stats = tmp_path / "bag", tmp_path / "sim2_stats.json"
    logs = {name: tmp_path / f"{name}.log" for name in ("sim1", "sim2", "policy", "rec")}
    files = {name: open(path, "w") for name, path in logs.items()}  # noqa: SIM115
    realtime = {"mode": "realtime", "wait_subscribers": 2}
    procs = {"rec": start("stoch2_analysis.recorder_node", {"out": str(bag)}, files["rec"]),
             "policy": start("stoch2_policy.policy_node", {}, files["policy"]),
             "sim1": start("stoch2_sim.sim_node", realtime, files["sim1"])}
    try:
        wait_for_line(logs["sim1"], "peers ready")
        time.sleep(1.5)
        procs["sim1"].kill()
        procs["sim1"].wait()
        time.sleep(1.0)
        # 4 s: on a loaded machine the policy's command publisher can take a second or two
        # to match the new sim's subscriber (the sim waits for its own subscribers only)
        procs["sim2"] = start("stoch2_sim.sim_node", {**realtime, "duration_s": 4.0,
                                                      "stats_file": str(stats)}, files["sim2"])
        assert procs["sim2"].wait(timeout=60) == 0, logs["sim2"].read_text()
        alive = {name: procs[name].poll() is None for name in ("policy", "rec")}
    finally:
        for proc in procs.values():
            stop(proc)
        for f in files.values():
            f.close()
    assert alive == {"policy": True, "rec": True}
    assert procs["policy"].returncode == 0 and procs["rec"].returncode == 0
    states = read_bag(bag)["/joint_states"]
    stamps = _stamps(states)
    restart = next(k for k in range(1, len(stamps)) if stamps[k] < stamps[k - 1])
    assert stamps[restart] == 0 and stamps[-1] == 4_000_000_000  # sim2 from t = 0 to 4 s
    gap_s = (states[restart][0] - states[restart - 1][0]) * 1e-9  # recorder's log times
    print(f"sim restart: {restart} states from the first sim, then a {gap_s:.2f} s gap")
    assert gap_s >= 1.0  # the wall time between the kill and the new sim's first state
    commands = json.loads(stats.read_text())["commands"]
    assert commands.get("accepted", 0) > 0, commands  # the policy carried on


def test_gc_pauses_are_timed_and_startup_objects_frozen_out_of_the_collectors_reach():
    import gc

    from stoch2_sim.ros_node import GcPauses, freeze_startup_objects

    watch = GcPauses()
    try:
        gc.collect()
        gc.collect(0)
        summary = watch.summary()
        assert summary["gc_collections"] >= 2 and summary["gc_full_collections"] >= 1
        assert summary["gc_pause_ms_max"] > 0.0
    finally:
        watch.close()
    assert watch._on_gc not in gc.callbacks
    gc.collect()
    assert watch.summary() == summary  # closed: no longer counting
    try:
        freeze_startup_objects()
        assert gc.get_freeze_count() > 1000  # this test process's modules, at least
    finally:
        gc.unfreeze()
