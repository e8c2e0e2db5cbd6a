"""policy_node: answers each state on /joint_states + /imu/data with one /joint_commands.

    ros2 run stoch2_policy policy_node --ros-args -p controller:=scripted
    ros2 param set /policy_node v_des 1.5     # live, for a speed-conditioned policy
                                              # or a speed schedule (switches policy)

The command carries the stamp of the state it answers; the controller's time is that
stamp in seconds (config.stamp_seconds, as the simulator keeps its own time), so lockstep
runs match in-process ones bit for bit. A rhythm policy's phase is controller state: it
advances one control period per answered state and restarts when time goes back (the sim
restarted). A policy file whose layout this stack does not know is refused at start with
the field it names (exit code 2).
"""

from __future__ import annotations

import json
import sys
import time
from array import array
from pathlib import Path

import numpy as np
from rcl_interfaces.msg import ParameterType, SetParametersResult
from rcl_interfaces.srv import GetParameters
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState

from stoch2_policy.controllers import (
    RELEASED_POLICIES,
    RELEASED_SCHEDULES,
    command,
    make_controller,
    study_policy_note,
)
from stoch2_policy.observation import assemble
from stoch2_sim import interfaces as I
from stoch2_sim import robot as R
from stoch2_sim.config import SPINE_MODES, check_spine_mode, stamp_seconds
from stoch2_sim.ros_node import (
    GcPauses,
    catch_signals,
    log_final,
    make_executor,
    qos_profile,
    read_parameters,
    run_node,
    set_rt_priority,
    spin_until_signal,
    wait_until,
)

DEFAULTS = {
    "controller": "scripted",  # 'scripted', a released policy or schedule name, or a file
    "spine_mode": "active",  # must match the sim's spine_mode and the policy file's spine
    "v_des": 2.0,  # [m/s] command of a speed-conditioned policy or a schedule (others
    #               ignore it)
    "stand_s": 0.0,  # [s] hold the standing pose this long before the controller starts
    "stand_blend_s": 1.0,  # [s] then crossfade from the pose into the controller this long
    "stats_file": "",  # write the count of commands sent here as JSON at exit (empty: don't)
    "driver_node": "sim_node",  # node whose spine_mode is checked at start ('': no check)
    "driver_wait_s": 10.0,  # [s] wall wait for the driver's parameters (then a warning)
    "wait_command_readers": 0,  # readers /joint_commands must have matched before answering
    "wait_command_readers_s": 10.0,  # [s] wall wait for them (then a warning)
    "rt_priority": 0,  # SCHED_FIFO priority 1-99 of the answering thread (0: normal)
}
SPECS = {
    "controller": I.ParamSpec("'scripted', a released policy name "
                              f"({', '.join(RELEASED_POLICIES)}), a released speed schedule "
                              f"({', '.join(RELEASED_SCHEDULES)}), a policy file or a "
                              "schedule file (*.schedule.json)"),
    "spine_mode": I.ParamSpec(f"one of {list(SPINE_MODES)}; must match the driver's "
                              "spine_mode and the policy file's spine"),
    "v_des": I.ParamSpec("[m/s] command of a speed-conditioned policy or speed schedule; "
                         "settable live",
                         -10.0, 10.0, dynamic=True),
    "stand_s": I.ParamSpec("[s] hold the standing pose (controllers.STAND_ACTION) this long "
                           "of the run's time before the controller starts (0: start at once)",
                           0.0, 600.0),
    "stand_blend_s": I.ParamSpec("[s] after stand_s, crossfade the action from the standing pose "
                                 "into the controller's over this long (with stand_s > 0)",
                                 0.0, 60.0),
    "stats_file": I.ParamSpec("write the count of commands sent here as JSON at exit"),
    "driver_node": I.ParamSpec("node whose spine_mode is checked at start ('': no check)"),
    "driver_wait_s": I.ParamSpec("[s] wall wait for the driver's parameters", 0.0, 600.0),
    "wait_command_readers": I.ParamSpec("readers (the driver's, a recorder's) the command "
                                        "publisher must have matched before the first answer",
                                        0, 100),
    "wait_command_readers_s": I.ParamSpec("[s] wall wait for them (then a warning)", 0.0, 600.0),
    "rt_priority": I.ParamSpec("SCHED_FIFO priority of the answering thread (0: normal)",
                               0, 99),
}


def _stamp(msg) -> int:
    return I.join_stamp(msg.header.stamp.sec, msg.header.stamp.nanosec)


_MOTOR_JOINT_LIST = list(R.MOTOR_JOINTS)


def _ordered(msg: JointState) -> tuple:
    """Position, velocity, effort of a JointState in MOTOR_JOINTS order; ValueError naming
    what is wrong when a joint is absent or an array is not one value per name."""
    names = list(msg.name)
    for field, values in (("position", msg.position), ("velocity", msg.velocity),
                          ("effort", msg.effort)):
        if len(values) != len(names):
            raise ValueError(f"/joint_states {field} has {len(values)} values for "
                             f"{len(names)} names")
    if names == _MOTOR_JOINT_LIST:  # the driver's order: the arrays as they came
        return msg.position, msg.velocity, msg.effort
    missing = [n for n in R.MOTOR_JOINTS if n not in names]
    if missing:
        raise ValueError(f"/joint_states lacks joint {missing[0]!r}")
    idx = [names.index(n) for n in R.MOTOR_JOINTS]
    return tuple(np.asarray(a, dtype=float)[idx] for a in (msg.position, msg.velocity,
                                                           msg.effort))


class PolicyNode(Node):
    """Thin rclpy shell around a Controller."""

    def __init__(self):
        super().__init__("policy_node")
        params = read_parameters(self, DEFAULTS, SPECS)
        self.spine_mode = check_spine_mode(params["spine_mode"])
        self.controller = make_controller(params["controller"], params["v_des"],
                                          params["stand_s"], params["stand_blend_s"])
        check_policy_spine(self.spine_mode, self.controller)
        if (note := study_policy_note(params["controller"])) is not None:
            self.get_logger().warning(note)
        self.driver = (params["driver_node"], params["driver_wait_s"])
        self.command_readers = (params["wait_command_readers"], params["wait_command_readers_s"])
        self.rt_priority = params["rt_priority"]
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.stats_file = params["stats_file"]
        self.gc = GcPauses()
        self.pub = self.create_publisher(JointState, I.JOINT_COMMANDS.name,
                                         qos_profile(I.JOINT_COMMANDS.qos))
        self.create_subscription(JointState, I.JOINT_STATES.name, self._on_joints,
                                 qos_profile(I.JOINT_STATES.qos))
        self.create_subscription(Imu, I.IMU.name, self._on_imu, qos_profile(I.IMU.qos))
        self.out = JointState(name=list(R.MOTOR_JOINTS))  # refilled for every answer
        self.pairer = I.StampPairer()
        self.last_answered = -1
        self.answered = 0
        self.get_logger().info(f"controller {self.controller.name}, spine {self.spine_mode}")

    def _on_set_parameters(self, params) -> SetParametersResult:
        """A new v_des takes effect at the next state; a bad one is refused with the reason."""
        for param in params:
            if param.name == "v_des":
                try:
                    self.controller.set_command(float(param.value))
                except (TypeError, ValueError) as exc:
                    return SetParametersResult(successful=False, reason=str(exc))
                self.get_logger().info(f"v_des {float(param.value):g} m/s")
            elif param.name in DEFAULTS:
                return SetParametersResult(successful=False,
                                           reason=f"{param.name} is read at start only")
        return SetParametersResult(successful=True)

    def check_driver(self) -> None:
        """Refuse to run (ValueError) when the driver's spine_mode differs from ours."""
        name, wait_s = self.driver
        if not name:
            return
        theirs = driver_spine_mode(self, name, wait_s)
        if theirs is None:
            self.get_logger().warning(f"cannot read {name}'s spine_mode within {wait_s} s: "
                                      f"spine mode not checked against the driver")
        elif theirs != self.spine_mode:
            raise ValueError(f"spine mode mismatch: policy_node spine_mode "
                             f"{self.spine_mode!r} but {name} spine_mode {theirs!r}")
        else:
            self.get_logger().info(f"spine_mode {theirs!r} matches {name}'s")

    def wait_for_command_readers(self) -> None:
        """Before the first answer: the command publisher has matched wait_command_readers
        readers (its own view of the match, which only it has: a recorder that the driver
        sees may not yet be matched to this writer, and would miss every command)."""
        count, wait_s = self.command_readers
        if count <= 0:
            return
        if wait_until(lambda: self.pub.get_subscription_count() >= count, wait_s):
            return
        self.get_logger().warning(f"/joint_commands has {self.pub.get_subscription_count()} "
                                  f"readers after {wait_s} s, not {count}: answering anyway")

    def _on_joints(self, msg: JointState) -> None:
        stamp = _stamp(msg)
        self._answer(stamp, self.pairer.add(0, stamp, msg))

    def _on_imu(self, msg: Imu) -> None:
        stamp = _stamp(msg)
        self._answer(stamp, self.pairer.add(1, stamp, msg))

    def _answer(self, stamp: int, pair: tuple | None) -> None:
        if pair is None:
            return
        joints, imu = pair
        if stamp <= self.last_answered:  # time went back: the sim restarted
            self.controller.reset()
        self.last_answered = stamp
        try:
            q = imu.orientation
            obs = assemble(*_ordered(joints), [q.x, q.y, q.z, q.w])
            targets = command(self.controller, obs, stamp_seconds(stamp), self.spine_mode)
        except ValueError as exc:
            self.get_logger().warning(f"cannot answer state {stamp} ns: {exc}",
                                      throttle_duration_sec=1.0)
            return
        out = self.out  # publish() serialises it before it returns
        out.position = array("d", targets.position.tobytes())
        out.header.stamp = joints.header.stamp
        self.pub.publish(out)
        self.answered += 1

    def finish(self) -> None:
        """At exit: the final log line and the stats file."""
        log_final(self, f"answered {self.answered} states")
        if self.stats_file:
            Path(self.stats_file).write_text(json.dumps({"published": self.answered,
                                                         **self.gc.summary()}))


def check_policy_spine(spine_mode: str, controller) -> None:
    """ValueError when a policy file was trained with another spine than `spine_mode`."""
    trained = getattr(controller, "metadata", {}).get("spine")
    if trained is not None and trained != spine_mode:
        raise ValueError(f"spine mode mismatch: policy_node spine_mode {spine_mode!r} but "
                         f"policy file {controller.name} spine {trained!r}")


DRIVER_RESEND_S = 1.0
"""[s] wall wait for the driver's answer before the request is sent again: a service
can be ready on its request side before its answer can reach us (the answer is then lost)."""


def driver_spine_mode(node: Node, driver: str, wait_s: float) -> str | None:
    """The driver node's spine_mode parameter, or None if it cannot be read in time.

    The parameter client sits on a node of its own, spun alone: spinning `node` here would
    run its subscriptions, and the policy would answer the driver's states before the check
    (and the wait for its command readers) had ended. The request is sent again every
    DRIVER_RESEND_S until one answer is in. Both waits poll with wait_until, so a Ctrl-C
    meanwhile is taken between rclpy calls (KeyboardInterrupt from wait_until) and never
    thrown into rclpy's own code."""
    checker = Node(f"{node.get_name()}_driver_check", namespace=node.get_namespace(),
                   context=node.context, start_parameter_services=False)
    executor = make_executor()
    executor.add_node(checker)
    try:
        client = checker.create_client(GetParameters, f"{driver}/get_parameters")
        if not wait_until(client.service_is_ready, wait_s):
            return None
        futures, sent = [], [float("-inf")]  # the first poll sends at once

        def answered() -> bool:
            if time.monotonic() - sent[0] >= DRIVER_RESEND_S:
                futures.append(client.call_async(GetParameters.Request(names=["spine_mode"])))
                sent[0] = time.monotonic()
            executor.spin_once(timeout_sec=0.01)
            return any(f.done() for f in futures)

        wait_until(answered, wait_s, poll_s=0.0)
        result = next((f.result() for f in futures if f.done()), None)
    finally:
        executor.remove_node(checker)
        executor.shutdown()
        checker.destroy_node()
    if result is None or not result.values:
        return None
    value = result.values[0]
    return value.string_value if value.type == ParameterType.PARAMETER_STRING else None


def _spin(node: PolicyNode) -> None:
    # Signals are a flag from here to the end: a Ctrl-C between the start-up steps (just
    # after "answering anyway", say) used to be a KeyboardInterrupt wherever the interpreter
    # was, and once it was lost there: the node ran on and answered states.
    caught, _ = catch_signals()
    node.check_driver()
    if not caught:
        node.wait_for_command_readers()
    set_rt_priority(node, node.rt_priority)
    spin_until_signal(node, caught=caught)


def main(args: list[str] | None = None) -> int:
    """Entry point `policy_node`."""
    return run_node("policy_node", PolicyNode, _spin, args)


if __name__ == "__main__":
    sys.exit(main())
