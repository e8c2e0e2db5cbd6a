"""Replay: the schedule core, and a bag replayed while recorded again comes back identical."""

import os
import signal
import subprocess
import sys
import time

import pytest
from rclpy.serialization import serialize_message

from stoch2_analysis.bag_reader import read_raw
from stoch2_analysis.bag_writer import BagWriter
from stoch2_analysis.replay import ReplayConfig, schedule
from stoch2_sim import interfaces as I
from stoch2_sim.sim_node import imu_msg, joint_state_msg, odom_msg, stamp_msg
from stoch2_sim.simulator import Simulator

MSGS = [(1_000_000_000 + k * 10_000_000, t, bytes([k])) for k in range(5) for t in ("/a", "/b")]


def test_schedule_timing_rate_offset_and_topics():
    times = [at for at, _, _ in schedule(MSGS, ReplayConfig(rate=2.0))]
    assert times == pytest.approx([0.0, 0.0, 0.005, 0.005, 0.01, 0.01, 0.015, 0.015, 0.02, 0.02])
    late = list(schedule(MSGS, ReplayConfig(start_offset_s=0.02, topics=("/b",))))
    assert [d for _, _, d in late] == [bytes([2]), bytes([3]), bytes([4])]
    looped = schedule(MSGS, ReplayConfig(loop=True))
    assert len([next(looped) for _ in range(25)]) == 25


def test_bad_rate_is_a_clear_error():
    with pytest.raises(ValueError, match="rate"):
        ReplayConfig(rate=0.0)


def _bag(path, steps=150):
    sim = Simulator()
    with BagWriter(path) as writer:
        for k in range(steps):
            s = sim.step([0.0] * 10) if k else sim.state
            ns = I.time_to_stamp_ns(s.time_s)
            for topic, build in (("/joint_states", joint_state_msg), ("/imu/data", imu_msg),
                                 ("/odom", odom_msg)):
                writer.write(topic, serialize_message(build(s, stamp_msg(ns))), ns)
    sim.close()
    return path


def test_replay_while_recording_gives_the_same_messages(tmp_path):
    original = _bag(tmp_path / "original")
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    rec = subprocess.Popen([sys.executable, "-m", "stoch2_analysis.recorder_node", "--ros-args",
                            "-p", f"out:={tmp_path / 'again'}", "-p",
                            "topics:=['/joint_states', '/imu/data', '/odom']"], env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    time.sleep(1.5)
    play = subprocess.run([sys.executable, "-m", "stoch2_analysis.replay_node", "--ros-args",
                           "-p", f"bag:={original}", "-p", "rate:=2.0", "-p",
                           "wait_subscribers_s:=10.0"], env=env, capture_output=True,
                          text=True, timeout=60)
    assert play.returncode == 0, play.stderr
    time.sleep(1.0)
    rec.send_signal(signal.SIGINT)
    rec.communicate(timeout=30)
    _, first = read_raw(original)
    _, second = read_raw(tmp_path / "again")
    by_topic = lambda msgs: {t: [d for _, tt, d in msgs if tt == t]  # noqa: E731
                             for t in {m[1] for m in msgs}}
    assert by_topic(second) == by_topic(first)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_looping_replay_stops_cleanly_on_ctrl_c_and_sigterm(tmp_path, sig):
    original = _bag(tmp_path / "original", steps=20)
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", PYTHONUNBUFFERED="1")
    play = subprocess.Popen([sys.executable, "-m", "stoch2_analysis.replay_node", "--ros-args",
                             "-p", f"bag:={original}", "-p", "loop:=true", "-p",
                             "wait_subscribers_s:=0.0"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    time.sleep(3.0)  # started and looping over its 0.2 s bag
    assert play.poll() is None
    play.send_signal(sig)
    out, _ = play.communicate(timeout=15)
    assert play.returncode == 0 and "Traceback" not in out, out
    published = int(out.rsplit("published ", 1)[1].split()[0])
    assert published > 60, out  # more than one pass of the 60 messages
