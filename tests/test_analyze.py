"""Bag analysis: the same numbers as in-process, truncated and corrupt bags, missing topics."""

import json

import pytest
from rclpy.serialization import serialize_message

from stoch2_analysis import analyze
from stoch2_analysis.evaluate import EvalConfig
from stoch2_analysis.recorder import BagWriter
from stoch2_analysis.summary import summarize
from stoch2_analysis.trace import TraceRecorder
from stoch2_policy import observation
from stoch2_policy.controllers import ScriptedBound, command
from stoch2_sim import interfaces as I
from stoch2_sim.sim_node import imu_msg, joint_state_msg, odom_msg, stamp_msg
from stoch2_sim.simulator import Simulator

SECONDS = 3.0


@pytest.fixture(scope="module")
def run():
    """A short scripted run: its in-process metrics and its states."""
    config = EvalConfig(seconds=SECONDS)
    sim, controller = Simulator(config.sim_config(0)), ScriptedBound()
    states = [sim.state]
    recorder = TraceRecorder()
    recorder.add(sim.state)
    for _ in range(round(SECONDS * 100)):
        s = states[-1]
        states.append(sim.step(command(controller, observation.from_state(s), s.time_s,
                                       "active").position))
        recorder.add(states[-1])
    sim.close()
    return summarize(recorder.trace()), states


def write_bag(path, states, topics=("/joint_states", "/imu/data", "/odom"), chunk=1 << 20):
    builders = {"/joint_states": joint_state_msg, "/imu/data": imu_msg, "/odom": odom_msg}
    with BagWriter(path, chunk_size=chunk) as writer:
        for s in states:
            ns = I.time_to_stamp_ns(s.time_s)
            for topic in topics:
                writer.write(topic, serialize_message(builders[topic](s, stamp_msg(ns))), ns)
    return path


def test_bag_metrics_agree_with_in_process_within_1_percent(run, tmp_path, capsys):
    expected, states = run
    bag = write_bag(tmp_path / "bag", states)
    assert analyze.main([str(bag), "--json", "--out", str(tmp_path / "out")]) == 0
    got = json.loads(capsys.readouterr().out.splitlines()[0])
    for key in ("mean_speed_mps", "distance_m", "cot", "stride_length_m", "froude"):
        assert got[key] == pytest.approx(expected[key], rel=0.01), key
    assert set(got["peak_torque_nm"]) == set(expected["peak_torque_nm"])
    assert (tmp_path / "out" / "report.md").is_file()
    assert (tmp_path / "out" / "cycle_profiles.png").is_file()


def test_missing_topics_are_reported_missing_not_zero(run, tmp_path, capsys):
    _, states = run
    bag = write_bag(tmp_path / "bag", states, topics=("/joint_states",))
    assert analyze.main([str(bag), "--json", "--out", str(tmp_path / "out")]) == 0
    got = json.loads(capsys.readouterr().out.splitlines()[0])
    for key in ("mean_speed_mps", "distance_m", "cot", "stride_length_m"):
        assert got[key] is None, key
    assert got["peak_torque_nm"] is not None  # effort is on /joint_states
    assert "missing" in (tmp_path / "out" / "report.md").read_text()


def test_truncated_bag_is_analysed_with_a_warning(run, tmp_path, capsys):
    _, states = run
    bag = write_bag(tmp_path / "bag", states, chunk=16 * 1024)
    mcap = next(bag.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * 0.6)])  # as a SIGKILLed recorder leaves it
    assert analyze.main([str(bag), "--json", "--out", str(tmp_path / "out")]) == 0
    captured = capsys.readouterr()
    got = json.loads(captured.out.splitlines()[0])
    assert "warning" in captured.err and "truncated" in captured.err
    assert 0 < got["samples"] < len(states) and got["mean_speed_mps"] > 0


def test_corrupt_bag_is_an_error_naming_the_file(tmp_path, capsys):
    bad = tmp_path / "notabag.mcap"
    bad.write_bytes(b"this is not mcap at all" * 50)
    assert analyze.main([str(bad), "--out", str(tmp_path / "out")]) == 2
    assert "notabag.mcap" in capsys.readouterr().err


def test_study_runs_through_the_graph_and_writes_its_table(tmp_path):
    from stoch2_analysis.study import StudyConfig, run_study

    config = StudyConfig(speeds=(1.0,), trials=1, seconds=1.0, models=("active",),
                         overrides={"active": "scripted"})
    results = run_study(config, tmp_path)
    assert results["active"][1.0]["controller"] == "scripted"
    assert (tmp_path / "active" / "v1" / "trial0" / "bag" / "metadata.yaml").is_file()
    table = (tmp_path / "table.md").read_text()
    assert "| active | 1 | scripted | 0 |" in table
    assert (tmp_path / "against_speed.png").is_file()
