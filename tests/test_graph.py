"""The node graph as real processes over DDS on loopback: bag contents and lockstep parity."""

import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader

from stoch2_analysis import bringup
from stoch2_analysis.bag_reader import read_bag
from stoch2_analysis.evaluate import EvalConfig, run_trial, summarize
from stoch2_analysis.trace import read_trace
from stoch2_policy.controllers import make_controller
from stoch2_sim import interfaces as I
from stoch2_sim import robot as R

SECONDS = 5.0  # [s] sim time (>= 2 s for the graph checks, 5 s for parity)
STEPS = round(SECONDS / 0.01)
RHYTHM_SECONDS = 2.0  # [s] sim time of the learned-rhythm parity run


def graph_config(path, controller: str = "scripted", seconds: float = SECONDS,
                 v_des: float = 2.0, spine: str = "active") -> str:
    """ros__parameters for the three nodes, the sim matching EvalConfig(spine).sim_config(0)."""
    settings = I.SimNodeSettings(mode="lockstep", duration_s=seconds, watchdog_timeout_s=30.0,
                                 wait_subscribers=2, wait_all_topics=True)
    params = {
        "sim_node": {"ros__parameters": I.to_parameters(EvalConfig(spine=spine).sim_config(0),
                                                        settings)},
        "policy_node": {"ros__parameters": {"controller": controller, "spine_mode": spine,
                                            "v_des": v_des, "wait_command_readers": 2}},
        "recorder_node": {"ros__parameters": {"topics": [t.name for t in I.TOPICS]}},
    }
    path.write_text(yaml.safe_dump(params))
    return str(path)


def _run_graph(tmp, controller: str, seconds: float, v_des: float = 2.0,
               spine: str = "active") -> dict:
    config = bringup.BringupConfig(config=graph_config(tmp / "graph.yaml", controller, seconds,
                                                       v_des, spine),
                                   out=str(tmp / "bag"), duration_s=seconds,
                                   log_dir=str(tmp / "logs"), wall_limit_s=60.0)
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    codes = bringup.run(config, env)
    logs = {p.stem: p.read_text() for p in (tmp / "logs").iterdir()}
    return {"codes": codes, "bag": tmp / "bag", "logs": logs, "topics": read_bag(tmp / "bag")}


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    return _run_graph(tmp_path_factory.mktemp("graph"), "scripted", SECONDS)


def _stamps(items) -> list[int]:
    key = "clock" if hasattr(items[0][1], "clock") else "header"
    if key == "clock":
        return [I.join_stamp(m.clock.sec, m.clock.nanosec) for _, m in items]
    return [I.join_stamp(m.header.stamp.sec, m.header.stamp.nanosec) for _, m in items]


def test_nodes_exit_cleanly_and_leave_a_bag(graph):
    assert graph["codes"] == {"sim": 0, "policy": 0, "recorder": 0}, graph["logs"]
    assert (graph["bag"] / "metadata.yaml").is_file()
    assert f"{STEPS} steps" in graph["logs"]["sim"] and "'accepted': 500" in graph["logs"]["sim"]


def test_every_contract_topic_is_recorded_with_its_type_and_count(graph):
    topics = graph["topics"]
    assert set(topics) == {t.name for t in I.TOPICS}
    for name in ("/joint_states", "/imu/data", "/odom", "/clock"):
        assert len(topics[name]) == STEPS + 1, name  # t = 0 .. SECONDS
    assert STEPS <= len(topics["/joint_commands"]) <= STEPS + 1
    mcap = next(graph["bag"].glob("*.mcap"))
    with open(mcap, "rb") as f:
        summary = make_reader(f).get_summary()
    types = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert types == {t.name: t.msg_type for t in I.TOPICS}


def test_the_recorder_writes_in_arrival_order_with_reception_times(graph):
    mcap = next(graph["bag"].glob("*.mcap"))
    with open(mcap, "rb") as f:
        times = [m.log_time for _, _, m in make_reader(f).iter_messages(log_time_order=False)]
    assert times == sorted(times)  # takes are polled, yet the file is in arrival order
    assert times[0] > 10**18  # wall-clock reception times (ns since 1970), not sim stamps


def test_messages_follow_the_contract(graph):
    topics = graph["topics"]
    stamps = _stamps(topics["/joint_states"])
    assert stamps == [k * 10_000_000 for k in range(STEPS + 1)]
    for name in ("/imu/data", "/odom", "/clock"):
        assert _stamps(topics[name]) == stamps, name
    assert set(_stamps(topics["/joint_commands"])) <= set(stamps)
    js = topics["/joint_states"][-1][1]
    assert list(js.name) == list(R.MOTOR_JOINTS)
    assert len(js.position) == len(js.velocity) == len(js.effort) == R.NUM_MOTORS
    imu, odom = topics["/imu/data"][-1][1], topics["/odom"][-1][1]
    assert imu.header.frame_id == I.IMU_FRAME
    assert (odom.header.frame_id, odom.child_frame_id) == (I.ODOM_FRAME, I.BASE_FRAME)
    cmd = topics["/joint_commands"][0][1]
    assert list(cmd.name) == list(R.MOTOR_JOINTS) and len(cmd.position) == R.NUM_MOTORS


def test_lockstep_graph_matches_in_process_run_trial(graph):
    bag = read_trace(graph["bag"])
    ref = run_trial(EvalConfig().sim_config(0), make_controller("scripted"), SECONDS)
    assert bag.position.shape == ref.position.shape == (STEPS + 1, R.NUM_MOTORS)
    err_q = float(np.abs(bag.position - ref.position).max())
    err_x = float(np.abs(bag.base_position[:, 0] - ref.base_position[:, 0]).max())
    print(f"parity over {SECONDS} s: max |dq| {err_q:.3g} rad, max |dx| {err_x:.3g} m")
    assert err_q <= 1e-9 and err_x <= 1e-9
    assert summarize(bag)["distance_m"] == pytest.approx(summarize(ref)["distance_m"], abs=1e-9)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_recorder_finalises_the_bag_on_sigint_and_sigterm(tmp_path, sig):
    out = tmp_path / "bag"
    cmd = bringup.node_command("stoch2_analysis.recorder_node",
                               bringup.BringupConfig(config=graph_config(tmp_path / "g.yaml"),
                                                     out=str(out)))
    proc = subprocess.Popen(cmd, env=bringup.child_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    # wait for the node's own "recording" line, not only the file: on a freshly installed
    # tree the .mcap appears while the node is still starting
    deadline = time.monotonic() + 30
    while not any("recording [" in line for line in list(lines)) and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    proc.send_signal(sig)
    proc.wait(timeout=15)
    reader.join(timeout=5)
    output = "".join(lines)
    assert proc.returncode == 0, output
    assert (out / "metadata.yaml").is_file() and "bag finished" in output
    assert set(read_bag(out)) == {t.name for t in I.TOPICS}


def test_lockstep_graph_runs_a_released_schedule_with_body_rates_as_in_process(tmp_path):
    """The released rigid speed schedule at 2.0 m/s, a speed other than its fastest (so the
    policy node switches entry before its first state). Its entries are learned-rhythm
    policies with the lateral stabiliser; the 2.0 m/s one is interpolated, 0.6 of the 1.5
    m/s entry's output (which steers and takes no body rates) and 0.4 of the 2.5 m/s one's
    (which takes the body rates, differenced by the schedule's prior from the quaternions,
    and does not steer). The phase, the stabiliser's last angles and heading reference and
    the rates' last angles are controller state, which the node must step exactly as
    run_trial does. Through the graph against run_trial, to 1e-9."""
    graph = _run_graph(tmp_path, "rigid_speeds", RHYTHM_SECONDS, v_des=2.0, spine="rigid")
    assert graph["codes"] == {"sim": 0, "policy": 0, "recorder": 0}, graph["logs"]
    assert "study's policies" not in graph["logs"]["policy"]  # a schedule: no warning
    controller = make_controller("rigid_speeds", 2.0)
    low, high = (controller.policies[v] for v in (controller.active.low, controller.active.high))
    assert 0.0 < controller.active.weight < 1.0 and controller.prior.rate_inputs
    assert low.prior.steers and not low.prior.rate_inputs
    assert high.prior.rate_inputs and not high.prior.steers
    act, offsets, frequencies = controller.act, [], []

    def recording_act(observation, time_s):
        action = act(observation, time_s)
        offsets.append(action[5:])
        frequencies.append(controller.prior.frequency_hz)
        return action

    controller.act = recording_act
    ref = run_trial(EvalConfig(spine="rigid").sim_config(0), controller, RHYTHM_SECONDS)
    bag = read_trace(graph["bag"])
    steps = round(RHYTHM_SECONDS / 0.01)
    assert bag.position.shape == ref.position.shape == (steps + 1, R.NUM_MOTORS)
    assert np.abs(np.array(offsets)).max() > 1e-4  # the stabiliser acts
    assert np.ptp(frequencies) > 0.5  # the learned frequency really moves the phase
    err_q = float(np.abs(bag.position - ref.position).max())
    err_x = float(np.abs(bag.base_position - ref.base_position).max())
    print(f"schedule parity over {RHYTHM_SECONDS} s: max |dq| {err_q:.3g} rad, "
          f"max |dx| {err_x:.3g} m, f {min(frequencies):.2f}-{max(frequencies):.2f} Hz")
    assert err_q <= 1e-9 and err_x <= 1e-9


def test_lockstep_graph_runs_a_steering_policy_as_in_process(tmp_path):
    """A policy with the steering output (lateral.steer_residual), its steering row set to
    small random weights so that the output moves: the node must give it the stabiliser's
    state and the output exactly as run_trial does. Through the graph, to 1e-9."""
    import json

    import torch
    from test_steer import _steer_file

    _, path = _steer_file(tmp_path)
    blob = torch.load(path, weights_only=True)
    last = max(k for k in blob["state_dict"] if k.startswith("actor.") and k.endswith(".weight"))
    generator = torch.Generator().manual_seed(0)
    blob["state_dict"][last][-1] = 0.3 * torch.randn(blob["state_dict"][last].shape[1],
                                                     generator=generator)
    torch.save(blob, path)
    assert json.loads(blob["metadata"])["action_names"][-1] == "lateral.steer_residual"
    graph = _run_graph(tmp_path, str(path), RHYTHM_SECONDS, v_des=1.5, spine="rigid")
    assert graph["codes"] == {"sim": 0, "policy": 0, "recorder": 0}, graph["logs"]
    controller = make_controller(str(path))
    assert controller.prior.steers
    act, outputs = controller.act, []

    def recording_act(observation, time_s):
        action = act(observation, time_s)
        outputs.append(action[6])
        return action

    controller.act = recording_act
    ref = run_trial(EvalConfig(spine="rigid").sim_config(0), controller, RHYTHM_SECONDS)
    bag = read_trace(graph["bag"])
    assert bag.position.shape == ref.position.shape
    assert np.ptp(outputs) > 0.05  # the steering moves
    err_q = float(np.abs(bag.position - ref.position).max())
    err_x = float(np.abs(bag.base_position - ref.base_position).max())
    assert err_q <= 1e-9 and err_x <= 1e-9


def test_lockstep_graph_runs_an_ensemble_entry_as_in_process(tmp_path):
    """A schedule whose 2.0 m/s entry is an ensemble (the mean raw output of two policies
    trained at 2.0 m/s): the policy node reads the file and runs it exactly as run_trial
    does. Through the graph, to 1e-9."""
    from pathlib import Path

    from stoch2_policy.controllers import policy_path
    from stoch2_policy.schedule import Ensemble, write_schedule

    folder = policy_path("spine").parent / "spine_speeds"
    other = (Path(__file__).parents[1] / "docs" / "study" / "ablations" / "long_episodes"
             / "picks" / "spine_v2.0_long_seed0.pt")
    path = write_schedule(tmp_path / "ens.schedule.json",
                          {1.0: str(folder / "v1.pt"), 2.0: (str(folder / "v2.pt"), str(other))})
    graph = _run_graph(tmp_path, str(path), RHYTHM_SECONDS, v_des=2.0)
    assert graph["codes"] == {"sim": 0, "policy": 0, "recorder": 0}, graph["logs"]
    controller = make_controller(str(path), 2.0)
    assert isinstance(controller.active, Ensemble)
    ref = run_trial(EvalConfig().sim_config(0), controller, RHYTHM_SECONDS)
    bag = read_trace(graph["bag"])
    assert bag.position.shape == ref.position.shape
    err_q = float(np.abs(bag.position - ref.position).max())
    err_x = float(np.abs(bag.base_position - ref.base_position).max())
    assert err_q <= 1e-9 and err_x <= 1e-9
