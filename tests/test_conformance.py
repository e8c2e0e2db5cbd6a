"""Driver conformance: any driver of the topic contract (default: sim_node in realtime).

Set STOCH2_DRIVER_CMD to a shell-quoted command line to check another driver; it must
publish the state topics at its control rate and listen on /joint_commands.
"""

import os
import shlex
import subprocess
import sys
import threading
import time
from collections import defaultdict
from contextlib import contextmanager

import numpy as np
import pytest
import rclpy
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState

from stoch2_sim import interfaces as I
from stoch2_sim import robot as R
from stoch2_sim.ros_node import qos_profile

DEFAULT_DRIVER = [sys.executable, "-m", "stoch2_sim.sim_node", "--ros-args",
                  "-p", "mode:=realtime", "-p", "watchdog_timeout_s:=0.5"]
DRIVERS = [DEFAULT_DRIVER] + ([shlex.split(os.environ["STOCH2_DRIVER_CMD"])]
                              if os.environ.get("STOCH2_DRIVER_CMD") else [])
RATE_HZ = I.state_rate_hz()
NAMES = list(R.MOTOR_JOINTS)


def _stamp(msg) -> int:
    t = msg.clock if isinstance(msg, Clock) else msg.header.stamp
    return I.join_stamp(t.sec, t.nanosec)


class Harness:
    """An in-process rclpy node that records the driver's topics and answers its states."""

    def __init__(self, domain_id: int | None = None):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node("conformance_harness", context=self.context)
        self.received = defaultdict(list)  # topic -> [(wall s, msg)]
        self.answer = True
        self.answer_position = np.zeros(R.NUM_MOTORS)
        types = {I.JOINT_STATES.name: JointState, I.IMU.name: Imu, I.ODOM.name: Odometry,
                 I.CLOCK.name: Clock}
        for topic in I.STATE_TOPICS:
            self.node.create_subscription(types[topic.name], topic.name, self._on(topic.name),
                                          qos_profile(topic.qos))
        self.pub = self.node.create_publisher(JointState, I.JOINT_COMMANDS.name,
                                              qos_profile(I.JOINT_COMMANDS.qos))
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _on(self, topic: str):
        def callback(msg) -> None:
            self.received[topic].append((time.monotonic(), msg))
            if topic == I.JOINT_STATES.name and self.answer:
                self.send(NAMES, self.answer_position, stamp_ns=_stamp(msg))
        return callback

    def send(self, names, positions, velocities=(), stamp_ns: int | None = None) -> None:
        """Publish one command (default stamp: the newest state's)."""
        if stamp_ns is None:
            stamp_ns = _stamp(self.received[I.JOINT_STATES.name][-1][1])
        msg = JointState(name=list(names), position=[float(v) for v in positions],
                         velocity=[float(v) for v in velocities])
        msg.header.stamp.sec, msg.header.stamp.nanosec = I.split_stamp(stamp_ns)
        self.pub.publish(msg)

    def count(self, topic: str = I.JOINT_STATES.name) -> int:
        """Messages received so far on `topic`."""
        return len(self.received[topic])

    def wait_for(self, predicate, timeout_s: float) -> bool:
        """Poll `predicate` until true or timeout."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if predicate():
                return True
            time.sleep(0.02)
        return predicate()

    def close(self) -> None:
        """Stop spinning and shut the context down."""
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@contextmanager
def driver_and_harness(cmd: list[str], log, domain_id: int | None = None):
    """The driver's process (output to `log`) and a Harness, on `domain_id` (default: the
    test's ROS_DOMAIN_ID); both stopped at the end."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", PYTHONUNBUFFERED="1")
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    with open(log, "w") as out:
        proc = subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT)
    harness = Harness(domain_id)
    try:
        yield harness, proc
    finally:
        harness.close()
        proc.send_signal(2)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


@pytest.fixture(scope="module", params=DRIVERS, ids=lambda cmd: " ".join(cmd[1:4]))
def driver(request, tmp_path_factory):
    log = tmp_path_factory.mktemp("driver") / "driver.log"
    with driver_and_harness(request.param, log) as (harness, proc):
        assert harness.wait_for(lambda: harness.count() > 20, 30.0), log.read_text()
        yield harness, proc, log


def _keeps_publishing(harness, proc, messages: int = 10, timeout_s: float = 10.0) -> bool:
    """The driver is alive and `messages` more states arrive (within a generous wall limit:
    on a loaded machine the harness may take a while to receive them; no rate is asserted)."""
    before = harness.count()
    arrived = harness.wait_for(lambda: harness.count() >= before + messages, timeout_s)
    return arrived and proc.poll() is None


def test_topics_and_types_are_advertised(driver):
    harness, _, _ = driver
    want = {t.name: t.msg_type for t in I.STATE_TOPICS}

    def advertised():
        graph = dict(harness.node.get_topic_names_and_types())
        return all(want[name] in graph.get(name, []) for name in want)
    assert harness.wait_for(advertised, 5.0), harness.node.get_topic_names_and_types()
    assert harness.node.count_subscribers(I.JOINT_COMMANDS.name) >= 1


def test_joint_names_order_and_lengths(driver):
    harness, _, _ = driver
    for _, msg in harness.received[I.JOINT_STATES.name][-20:]:
        assert list(msg.name) == NAMES
        assert len(msg.position) == len(msg.velocity) == len(msg.effort) == R.NUM_MOTORS
        assert np.all(np.isfinite(msg.position))


def test_frames_and_imu_at_rest_reads_gravity(driver):
    harness, _, _ = driver
    imu = harness.received[I.IMU.name][-1][1]
    odom = harness.received[I.ODOM.name][-1][1]
    assert imu.header.frame_id == I.IMU_FRAME
    assert (odom.header.frame_id, odom.child_frame_id) == (I.ODOM_FRAME, I.BASE_FRAME)
    q = imu.orientation
    assert np.hypot(np.hypot(q.x, q.y), np.hypot(q.z, q.w)) == pytest.approx(1.0, abs=1e-6)


def test_rates_and_stamps(driver):
    harness, _, _ = driver
    start = harness.count()
    time.sleep(1.0)
    window = harness.received[I.JOINT_STATES.name][start:]
    wall = window[-1][0] - window[0][0]
    rate = (len(window) - 1) / wall
    assert 0.5 * RATE_HZ <= rate <= 1.5 * RATE_HZ, rate  # loose: a loaded 2-core machine
    stamps = np.array([_stamp(m) for _, m in window])
    steps = np.diff(stamps)
    period_ns = round(1e9 / RATE_HZ)
    assert np.all(steps > 0) and np.all(steps % period_ns == 0)
    # Mostly one period apart: a stalled driver catches missed slots up unpublished
    # (docs/interfaces.md), and on a loaded 2-core machine a second's window can hold a
    # burst of them (44 % of the gaps in one run here), so the median gap is what holds.
    assert np.median(steps) == period_ns
    sim_rate = (stamps[-1] - stamps[0]) * 1e-9 / wall
    assert 0.5 <= sim_rate <= 1.5, sim_rate  # realtime driver: sim time ~ wall time


def test_every_state_topic_shares_the_joint_state_stamps(driver):
    harness, _, _ = driver
    js = {_stamp(m) for _, m in harness.received[I.JOINT_STATES.name][5:-5]}
    for topic in (I.IMU.name, I.ODOM.name, I.CLOCK.name):
        other = {_stamp(m) for _, m in harness.received[topic]}
        assert len(js - other) <= 0.05 * len(js), topic


@pytest.mark.parametrize("kind", ["nan", "inf", "unknown", "missing", "wrong_length", "stale",
                                  "future"])
def test_bad_commands_are_refused_and_the_driver_keeps_publishing(driver, kind):
    harness, proc, _ = driver
    names, pos = list(NAMES), np.zeros(R.NUM_MOTORS)
    newest = _stamp(harness.received[I.JOINT_STATES.name][-1][1])
    stamp = {"stale": 0, "future": newest + 10**9}.get(kind, newest)
    if kind in ("nan", "inf"):
        pos[2] = np.nan if kind == "nan" else np.inf
    elif kind == "unknown":
        names[0] = "tail_joint"
    elif kind == "missing":
        names, pos = names[:9], pos[:9]
    elif kind == "wrong_length":
        pos = pos[:7]
    for _ in range(5):
        harness.send(names, pos, stamp_ns=stamp)
    assert _keeps_publishing(harness, proc)
    assert np.all(np.isfinite(harness.received[I.JOINT_STATES.name][-1][1].position))


def test_bad_commands_are_logged(driver):
    # its own bad command: under pytest-xdist the tests above may run on another worker,
    # with another driver, and the log line reaches the file a moment after the send
    harness, _, log = driver
    pos = np.zeros(R.NUM_MOTORS)
    pos[2] = np.nan
    stamp = _stamp(harness.received[I.JOINT_STATES.name][-1][1])
    harness.send(list(NAMES), pos, stamp_ns=stamp)
    harness.wait_for(lambda: "rejected command" in log.read_text(), 5.0)
    text = log.read_text()
    assert "rejected command" in text, text[-2000:]


def test_out_of_limit_targets_are_clamped(driver):
    harness, proc, log = driver
    target = np.zeros(R.NUM_MOTORS)
    target[R.HIP_INDEX["fl"]] = 3.0
    start = len(harness.received[I.JOINT_STATES.name])
    harness.answer_position = target

    def hip():  # the hip's positions since the target was answered
        return [m.position[R.HIP_INDEX["fl"]]
                for _, m in harness.received[I.JOINT_STATES.name][start:]] or [0.0]

    # wait for the move rather than a fixed second: on a busy machine the first answered
    # commands can reach the driver late (a fixed 1 s window failed in 2 of 4 full runs of
    # the twenty-third stop; the cause is not established)
    harness.wait_for(lambda: max(hip()) > 0.3, 5.0)
    time.sleep(0.5)  # and let it settle against the limit
    harness.answer_position = np.zeros(R.NUM_MOTORS)
    moved, settled = hip(), hip()[-50:]
    assert max(settled) <= R.HIP_LIMIT_RAD + 0.05
    assert max(moved) > 0.3  # it did move towards the (clamped) target
    assert _keeps_publishing(harness, proc)
    assert "clamped" in log.read_text()


def test_watchdog_trips_when_commands_stop_and_driver_keeps_publishing(driver):
    harness, proc, log = driver
    harness.answer = False
    tripped = harness.wait_for(lambda: "watchdog tripped" in log.read_text(), 3.0)
    assert tripped, log.read_text()[-2000:]
    assert _keeps_publishing(harness, proc)
    harness.answer = True
    assert harness.wait_for(lambda: "watchdog released" in log.read_text(), 3.0)


def test_lockstep_waits_for_a_reader_of_the_commands_besides_the_driver(tmp_path):
    """With wait_all_topics, t = 0 waits for the recorder's /joint_commands reader too, so
    that a bag cannot miss the first commands of a run (the stop-28 note's empty topic)."""
    cmd = [sys.executable, "-m", "stoch2_sim.sim_node", "--ros-args", "-p", "mode:=lockstep",
           "-p", "wait_all_topics:=true", "-p", "wait_subscribers:=1", "-p", "settle_s:=0.0",
           "-p", "watchdog_timeout_s:=30.0", "-p", "duration_s:=5.0"]
    log = tmp_path / "driver.log"
    alone = 100 + (int(os.environ["ROS_DOMAIN_ID"]) + 50) % 100  # not the module's driver's
    with driver_and_harness(cmd, log, alone) as (harness, _):  # no other command reader
        assert harness.wait_for(lambda: harness.node.count_subscribers(
            I.JOINT_COMMANDS.name) >= 1 and harness.node.count_publishers(I.CLOCK.name) >= 1,
            30.0), log.read_text()
        assert not harness.wait_for(lambda: harness.count() > 0, 3.0), "started without it"
        reader = rclpy.Context()  # its own node: none is added to the spinning harness
        rclpy.init(context=reader, domain_id=alone)
        node = rclpy.create_node("command_reader", context=reader)
        try:
            node.create_subscription(JointState, I.JOINT_COMMANDS.name, lambda msg: None,
                                     qos_profile(I.JOINT_COMMANDS.qos))
            assert harness.wait_for(lambda: harness.count() > 20, 30.0), log.read_text()
        finally:
            node.destroy_node()
            rclpy.shutdown(context=reader)
