"""policy_node: answers each state on /joint_states + /imu/data with one /joint_commands.

    ros2 run stoch2_policy policy_node --ros-args -p controller:=scripted
    ros2 param set /policy_node v_des 1.5     # live, for a speed-conditioned policy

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
from pathlib import Path

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState

from stoch2_policy.controllers import command, make_controller
from stoch2_policy.observation import assemble
from stoch2_sim import interfaces as I
from stoch2_sim import robot as R
from stoch2_sim.config import stamp_seconds
from stoch2_sim.ros_node import log_final, qos_profile, read_parameters, run_node

DEFAULTS = {
    "controller": "scripted",  # 'scripted', a released policy name or a policy file
    "spine_mode": "active",  # must match the sim's spine_mode
    "v_des": 2.0,  # [m/s] command of a speed-conditioned policy (others ignore it)
    "stats_file": "",  # write the count of commands sent here as JSON at exit (empty: don't)
}


def _stamp(msg) -> int:
    return I.join_stamp(msg.header.stamp.sec, msg.header.stamp.nanosec)


def _ordered(msg: JointState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity, effort of a JointState in MOTOR_JOINTS order (ValueError if absent)."""
    names = list(msg.name)
    idx = [names.index(n) for n in R.MOTOR_JOINTS]
    return tuple(np.asarray(a, dtype=float)[idx] for a in (msg.position, msg.velocity,
                                                           msg.effort))


class PolicyNode(Node):
    """Thin rclpy shell around a Controller."""

    def __init__(self):
        super().__init__("policy_node")
        params = read_parameters(self, DEFAULTS)
        self.controller = make_controller(params["controller"], params["v_des"])
        self.spine_mode = params["spine_mode"]
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.stats_file = params["stats_file"]
        self.pub = self.create_publisher(JointState, I.JOINT_COMMANDS.name,
                                         qos_profile(I.JOINT_COMMANDS.qos))
        self.create_subscription(JointState, I.JOINT_STATES.name, self._on_joints,
                                 qos_profile(I.JOINT_STATES.qos))
        self.create_subscription(Imu, I.IMU.name, self._on_imu, qos_profile(I.IMU.qos))
        self.joints: dict[int, JointState] = {}
        self.imus: dict[int, Imu] = {}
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

    def _on_joints(self, msg: JointState) -> None:
        self.joints[_stamp(msg)] = msg
        self._answer(_stamp(msg))

    def _on_imu(self, msg: Imu) -> None:
        self.imus[_stamp(msg)] = msg
        self._answer(_stamp(msg))

    def _answer(self, stamp: int) -> None:
        if stamp not in self.joints or stamp not in self.imus:
            return
        joints, imu = self.joints.pop(stamp), self.imus.pop(stamp)
        if stamp <= self.last_answered:  # time went back: the sim restarted
            self.controller.reset()
        self.last_answered = stamp
        self._prune(stamp)
        try:
            q = imu.orientation
            obs = assemble(*_ordered(joints), [q.x, q.y, q.z, q.w])
            targets = command(self.controller, obs, stamp_seconds(stamp), self.spine_mode)
        except ValueError as exc:
            self.get_logger().warning(f"cannot answer state {stamp} ns: {exc}",
                                      throttle_duration_sec=1.0)
            return
        out = JointState(name=list(R.MOTOR_JOINTS), position=targets.position.tolist())
        out.header.stamp = joints.header.stamp
        self.pub.publish(out)
        self.answered += 1

    def _prune(self, stamp: int) -> None:
        for store in (self.joints, self.imus):
            for old in [k for k in store if k < stamp]:
                del store[old]

    def finish(self) -> None:
        """At exit: the final log line and the stats file."""
        log_final(self, f"answered {self.answered} states")
        if self.stats_file:
            Path(self.stats_file).write_text(json.dumps({"published": self.answered}))


def main(args: list[str] | None = None) -> int:
    """Entry point `policy_node`."""
    return run_node("policy_node", PolicyNode, args=args)


if __name__ == "__main__":
    sys.exit(main())
