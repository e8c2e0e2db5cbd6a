"""CPU pinning of the bring-up's nodes (bringup --cpus), and the bench's pinned lockstep."""

import os
import subprocess
import sys

import pytest

from stoch2_analysis import bringup
from stoch2_analysis.bench import derived, pinned_cpus

FIRST = min(os.sched_getaffinity(0))


def test_parse_cpus_and_its_errors():
    assert bringup.parse_cpus([f"sim={FIRST}", f"policy={FIRST},{FIRST}"]) == (
        ("sim", (FIRST,)), ("policy", (FIRST,)))
    for bad, message in (("driver=0", "NODE one of"), ("sim", "NODE one of"),
                         ("sim=a", "CPUs must be integers"),
                         ("sim=4096", "CPU 4096 is not one this machine lets us use")):
        with pytest.raises(ValueError, match=message):
            bringup.parse_cpus([bad])


def test_a_pinned_child_and_every_thread_it_starts_run_on_its_cpus():
    code = ("import os, threading; seen = []; "
            "t = threading.Thread(target=lambda: seen.append(sorted(os.sched_getaffinity(0)))); "
            "t.start(); t.join(); print(sorted(os.sched_getaffinity(0)), seen[0])")
    out = subprocess.run([sys.executable, "-c", code], preexec_fn=bringup._child_setup(0, (FIRST,)),
                         capture_output=True, text=True, check=True).stdout.split("]")
    assert out[0] + "]" == f"[{FIRST}]" and out[1].strip() + "]" == f"[{FIRST}]"
    assert bringup._child_setup(0, ()) is None  # nothing asked: the child as it was


@pytest.mark.skipif(not bringup.AUTOGROUP.exists(), reason="kernel without autogroup scheduling")
def test_a_niced_node_in_its_own_session_gets_the_nice_level_for_its_scheduling_group_too():
    # Under autogroups a process's nice ranks it only inside its session; the recorder
    # starts in a session of its own, so its nice level must reach the group to mean anything.
    code = ("import os; print(os.getpriority(os.PRIO_PROCESS, 0)); "
            "print(open('/proc/self/autogroup').read())")
    out = subprocess.run([sys.executable, "-c", code], start_new_session=True,
                         preexec_fn=bringup._child_setup(5, ()), capture_output=True, text=True,
                         check=True).stdout.splitlines()
    assert int(out[0]) == os.getpriority(os.PRIO_PROCESS, 0) + 5
    assert out[1].split()[-2:] == ["nice", "5"], out[1]  # "/autogroup-N nice 5"
    # in the parent's session (no start_new_session) the group, the caller's, is left alone
    group = bringup.AUTOGROUP.read_text()
    subprocess.run([sys.executable, "-c", "pass"], preexec_fn=bringup._child_setup(5, ()),
                   check=True)
    assert bringup.AUTOGROUP.read_text() == group


def test_the_bench_pins_sim_apart_from_policy_and_recorder_and_reports_it():
    cpus = dict(pinned_cpus())
    if len(os.sched_getaffinity(0)) >= 2:
        assert cpus["sim"] != cpus["policy"] == cpus["recorder"]
    figures = {"graph.pingpong_per_s": 2000.0, "sim.control_steps_per_s": 500.0,
               "graph.lockstep_steps_per_s": 200.0, "graph.lockstep_pinned_steps_per_s": 300.0}
    out = derived(figures)
    assert out["graph.lockstep_bound_steps_per_s"] == 400.0  # 1 / (0.5 ms + 2 ms)
    assert out["graph.lockstep_over_bound"] == 0.5
    assert out["graph.lockstep_pinned_over_bound"] == 0.75
