"""sim_node: the Stoch 2 driver over the PyBullet Simulator (topic contract: interfaces.py).

    ros2 run stoch2_sim sim_node --ros-args --params-file config/demo.yaml

lockstep: publish the state at t, wait for the /joint_commands answering t (same stamp),
step one control period, repeat (deterministic). realtime: step k runs at t0 + k dt of
the wall clock with the newest good command; after a stall the missed slots are stepped
unpublished with the last targets (the world and the motors' PD loops do not stop) and
counted, so sim time keeps wall time (interfaces.WallGrid, docs/interfaces.md). Bad
commands are rejected or clamped by interfaces.CommandChecker, counted and logged
rate-limited; a silent policy trips the watchdog. Publishes /clock (sim time); exits
after duration_s of sim time when set.
"""

from __future__ import annotations

import json
import sys
import time
from array import array
from dataclasses import asdict
from pathlib import Path

import numpy as np
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState

from stoch2_sim import interfaces as I
from stoch2_sim import robot as R
from stoch2_sim.ros_node import (
    GcPauses,
    log_final,
    qos_profile,
    read_parameters,
    run_node,
    set_rt_priority,
    spin_until_signal,
    stamp_msg,
)
from stoch2_sim.simulator import SimState, Simulator


def _doubles(values: np.ndarray) -> array:
    """float64 array -> the array('d') a sequence<double> field holds (no per-element copy)."""
    return array("d", np.asarray(values, dtype=np.float64).tobytes())


def fill_joint_state(msg: JointState, state: SimState, stamp: Time) -> JointState:
    """Write a state into a /joint_states message whose names are MOTOR_JOINTS."""
    msg.header.stamp = stamp
    msg.position, msg.velocity = _doubles(state.position), _doubles(state.velocity)
    msg.effort = _doubles(state.effort)
    return msg


def fill_imu(msg: Imu, state: SimState, stamp: Time) -> Imu:
    """Write a state into an /imu/data message (covariances stay zero: unknown)."""
    msg.header.stamp = stamp
    o, g, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
    o.x, o.y, o.z, o.w = state.imu_orientation.tolist()
    g.x, g.y, g.z = state.imu_angular_velocity.tolist()
    a.x, a.y, a.z = state.imu_linear_acceleration.tolist()
    return msg


def fill_odom(msg: Odometry, state: SimState, stamp: Time) -> Odometry:
    """Write a state into an /odom message: odom -> base_link pose, twist in base_link."""
    msg.header.stamp = stamp
    pose, twist = msg.pose.pose, msg.twist.twist
    pose.position.x, pose.position.y, pose.position.z = state.base_position.tolist()
    o = pose.orientation
    o.x, o.y, o.z, o.w = state.imu_orientation.tolist()
    twist.linear.x, twist.linear.y, twist.linear.z = state.base_linear_velocity.tolist()
    twist.angular.x, twist.angular.y, twist.angular.z = state.base_angular_velocity.tolist()
    return msg


def new_state_messages() -> dict:
    """One empty message per state topic (STATE_TOPICS), with its fixed names and frames.

    The driver fills the same four every step: constructing an Imu or an Odometry
    (nested messages, zeroed covariance arrays) costs about ten times filling one, and
    publish() serialises the message before it returns."""
    imu, odom = Imu(), Odometry()
    imu.header.frame_id = I.IMU_FRAME
    odom.header.frame_id, odom.child_frame_id = I.ODOM_FRAME, I.BASE_FRAME
    return {I.IMU.name: imu, I.JOINT_STATES.name: JointState(name=list(R.MOTOR_JOINTS)),
            I.ODOM.name: odom, I.CLOCK.name: ClockMsg()}


def joint_state_msg(state: SimState, stamp: Time) -> JointState:
    """/joint_states message of a state."""
    return fill_joint_state(new_state_messages()[I.JOINT_STATES.name], state, stamp)


def imu_msg(state: SimState, stamp: Time) -> Imu:
    """/imu/data message of a state (covariances zero: unknown)."""
    return fill_imu(new_state_messages()[I.IMU.name], state, stamp)


def odom_msg(state: SimState, stamp: Time) -> Odometry:
    """/odom message: ground-truth odom -> base_link pose, twist in base_link."""
    return fill_odom(new_state_messages()[I.ODOM.name], state, stamp)


class SimNode(Node):
    """Thin rclpy shell: parameters, publishers, the command subscription and timers."""

    def __init__(self):
        super().__init__("sim_node")
        self.config, self.settings = I.from_parameters(
            read_parameters(self, I.parameter_defaults(), I.sim_parameter_specs()))
        self.sim = Simulator(self.config)
        s = self.settings
        age_ns = 0 if s.mode == "lockstep" else I.time_to_stamp_ns(s.max_command_age_s)
        self.checker = I.CommandChecker(I.CheckerConfig(max_age_ns=age_ns))
        self.watchdog = I.Watchdog(I.WatchdogConfig(s.watchdog_timeout_s, s.watchdog_action))
        self.pubs = {t.name: self.create_publisher(I.message_class(t.msg_type), t.name,
                                                   qos_profile(t.qos))
                     for t in I.STATE_TOPICS}
        self.msgs = new_state_messages()  # refilled and published every step
        self.sub = self.create_subscription(JointState, I.JOINT_COMMANDS.name, self._on_command,
                                            qos_profile(I.JOINT_COMMANDS.qos))
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.targets = np.zeros(R.NUM_MOTORS)  # last good position targets
        self.velocity: np.ndarray | None = None
        self.stamp_ns = 0
        self.stats = I.LoopStats(self.config.control_dt_s)
        self.gc = GcPauses()
        self.published = 0
        self.started = False
        self.done = False
        self._ready_since: float | None = None
        self.grid: I.WallGrid | None = None
        self._released_at: float | None = None  # wall time a command released the watchdog
        self.steps = 0
        self.t_start = time.perf_counter()
        period = self.config.control_dt_s if s.mode == "realtime" else 0.01
        self.timer = self.create_timer(period, self._on_timer, clock=self.wall)
        self.get_logger().info(f"{s.mode} at {self.config.control_hz:.0f} Hz, watchdog "
                               f"{s.watchdog_action} after {s.watchdog_timeout_s} s")

    # --- time and publishing ----------------------------------------------------------
    def _now_s(self) -> float:
        """Wall seconds on the steady clock (self.wall's: CLOCK_MONOTONIC, without a Time)."""
        return time.monotonic()

    def _publish(self, state: SimState) -> None:
        self.stamp_ns = I.time_to_stamp_ns(state.time_s)
        stamp = stamp_msg(self.stamp_ns)
        pubs, msgs = self.pubs, self.msgs
        pubs[I.IMU.name].publish(fill_imu(msgs[I.IMU.name], state, stamp))  # the policy's first
        pubs[I.JOINT_STATES.name].publish(fill_joint_state(msgs[I.JOINT_STATES.name], state,
                                                           stamp))
        self.stats.published(self.stamp_ns, time.perf_counter())
        pubs[I.ODOM.name].publish(fill_odom(msgs[I.ODOM.name], state, stamp))
        msgs[I.CLOCK.name].clock = stamp
        pubs[I.CLOCK.name].publish(msgs[I.CLOCK.name])
        self.published += len(pubs)

    def _step(self, position: np.ndarray, velocity: np.ndarray | None) -> None:
        self.stats.stepped(self._now_s())
        self._advance(position, velocity)

    def _advance(self, position: np.ndarray, velocity: np.ndarray | None) -> None:
        t0 = time.perf_counter()
        state = self.sim.step(position, velocity)
        self.stats.simulated(time.perf_counter() - t0)
        self.steps += 1
        self._publish(state)
        end = self.settings.duration_s
        if end > 0 and state.time_s >= end - 0.5 * self.config.control_dt_s:
            self.done = True

    # --- start-up (lockstep waits for its peers) --------------------------------------
    def _peers_ready(self) -> bool:
        """Subscribers (and, in lockstep, a command publisher) are there before t = 0.

        Realtime waits too, so that a recorder started with the graph misses nothing. With
        wait_all_topics the command topic needs a reader besides this node's own (the
        recorder's): graph discovery, as this node sees it. Whether the policy's writer has
        matched that reader only the policy node sees (its wait_command_readers).
        """
        s = self.settings
        pubs = self.pubs.values() if s.wait_all_topics else []
        policy = s.mode == "realtime" or self.sub.get_publisher_count() >= 1
        commands_read = (not s.wait_all_topics
                         or self.count_subscribers(I.JOINT_COMMANDS.name) >= 2)
        return (self.pubs[I.JOINT_STATES.name].get_subscription_count() >= s.wait_subscribers
                and policy and commands_read
                and all(p.get_subscription_count() >= 1 for p in pubs))

    def _try_start(self) -> None:
        if not self._peers_ready():
            self._ready_since = None
            return
        now = self._now_s()
        self._ready_since = self._ready_since or now
        if now - self._ready_since < self.settings.settle_s:
            return
        self.started = True
        self.t_start = time.perf_counter()
        self.watchdog.feed(now)
        if self.settings.mode == "realtime":
            self.timer.cancel()  # from here on tick() keeps the wall-time grid
            self.grid = I.WallGrid(now, self.config.control_dt_s)
        self._publish(self.sim.state)
        self.get_logger().info("peers ready: publishing from t = 0")

    # --- realtime: the wall-time grid -------------------------------------------------
    def tick(self) -> float:
        """Run the realtime slot that is due, if any; seconds until the next one."""
        if self.grid is None or self.done:
            return 0.05
        now = self._now_s()
        due = self.grid.take(now)
        if due is not None:
            slot, missed = due
            end = round(self.settings.duration_s / self.config.control_dt_s)
            over = slot - end if end > 0 else 0  # a catch-up ends at duration_s too
            self._realtime_step(slot - max(over, 0), missed - max(over, 0), now)
        return max(0.0, self.grid.time_of(self.grid.next_slot) - self._now_s())

    def _realtime_step(self, slot: int, missed: int, now: float) -> None:
        """Catch up `missed` slots unpublished, then step and publish `slot`."""
        self._poll_watchdog(now)
        for _ in range(missed):
            position, velocity = self._targets()
            self.sim.step(position, velocity)
            self.steps += 1
        if missed:
            self.get_logger().warning(f"{missed} slots missed (stall of "
                                      f"{missed * self.config.control_dt_s:.3f} s); caught up",
                                      throttle_duration_sec=self.settings.log_throttle_s)
        self._advance(*self._targets())
        self.stats.stepped(now, now - self.grid.time_of(slot), missed, self._now_s() - now)
        if self._released_at is not None:  # the first step with the new policy's command
            self.stats.resumed(slot - self.grid.slot(self._released_at))
            self._released_at = None

    def _targets(self) -> tuple[np.ndarray, np.ndarray | None]:
        """Position and velocity targets of this step: the command's, or the watchdog's."""
        if self.watchdog.tripped:
            return self.watchdog.targets(self.targets, self.sim.state.position), None
        return self.targets, self.velocity

    def _poll_watchdog(self, now: float) -> None:
        if self.watchdog.poll(now):
            self.get_logger().warning(
                f"watchdog tripped: no good command for {self.watchdog.config.timeout_s} s, "
                f"{self.watchdog.config.action} (trip {self.watchdog.trips})")

    # --- callbacks --------------------------------------------------------------------
    def _on_timer(self) -> None:
        if self.done:
            return
        if not self.started:
            self._try_start()
            return
        self._poll_watchdog(self._now_s())
        if self.watchdog.tripped:  # lockstep without commands: step on the wall clock
            self._step(*self._targets())

    def _on_command(self, msg: JointState) -> None:
        if not self.started or self.done:
            return
        stamp = I.join_stamp(msg.header.stamp.sec, msg.header.stamp.nanosec)
        result = self.checker.check(msg.name, msg.position, msg.velocity, stamp, self.stamp_ns)
        if isinstance(result, I.Rejected):
            self.get_logger().warning(
                f"rejected command ({result.reason}): {result.detail}; counts "
                f"{dict(self.checker.counts)}", throttle_duration_sec=self.settings.log_throttle_s)
            return
        if result.clamped:
            self.get_logger().warning(f"clamped {result.clamped} targets to the joint limits",
                                      throttle_duration_sec=self.settings.log_throttle_s)
        self.targets, self.velocity = result.position, result.velocity
        self.stats.commanded(stamp, time.perf_counter())
        if self.watchdog.tripped:
            self.get_logger().info("commands are back: watchdog released")
            self._released_at = self._now_s()
        self.watchdog.feed(self._now_s())
        if self.settings.mode == "lockstep":
            self._step(self.targets, self.velocity)

    def report(self) -> str:
        """One line for the log at exit."""
        wall = time.perf_counter() - self.t_start
        rate = self.steps / wall if wall > 0 else 0.0
        return (f"{self.steps} steps to t = {self.sim.state.time_s:.3f} s, {rate:.0f} steps/s "
                f"wall; commands {dict(self.checker.counts)}; watchdog trips "
                f"{self.watchdog.trips}")

    def write_stats(self) -> None:
        """The loop figures and counts as JSON, when a stats_file is set."""
        if not self.settings.stats_file:
            return
        figures = {**self.stats.summary(), "mode": self.settings.mode,
                   "published": self.published, "commands": dict(self.checker.counts),
                   "watchdog_trips": self.watchdog.trips, "sim_time_s": self.sim.state.time_s,
                   **self.gc.summary(),
                   "sim_config": asdict(self.config)}
        if self.grid is not None and self.stats.steps:
            figures["wall_s"] = self.stats.last_step_s - self.grid.t0_s
        Path(self.settings.stats_file).write_text(json.dumps(figures, indent=2) + "\n")

    def drain(self, timeout_s: float = 2.0) -> None:
        """Wait until subscribers have acknowledged everything published (reliable QoS)."""
        for pub in self.pubs.values():
            pub.wait_for_all_acked(Duration(seconds=timeout_s))

    def finish(self) -> None:
        """At exit: the final log line, the stats file, the simulator."""
        log_final(self, self.report())
        self.write_stats()
        self.sim.close()


def _spin(node: SimNode) -> None:
    set_rt_priority(node, node.settings.rt_priority)
    if spin_until_signal(node, lambda: node.done, node.tick) is None:
        node.drain()


def main(args: list[str] | None = None) -> int:
    """Entry point `sim_node`."""
    return run_node("sim_node", SimNode, _spin, args)


if __name__ == "__main__":
    sys.exit(main())
