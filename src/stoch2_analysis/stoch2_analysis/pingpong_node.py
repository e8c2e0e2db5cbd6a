"""pingpong_node: a bare rclpy request/response loop between two processes (benchmark).

    python -m stoch2_analysis.pingpong_node echo      # answers /bench/ping on /bench/pong
    python -m stoch2_analysis.pingpong_node ping 3000 # prints round trips per second

The messages are /joint_states-sized JointStates on the contract's QoS, spun by the
stack's executor (ros_node.make_executor), so the figure is the rate limit of any
lockstep loop in this stack.
"""

from __future__ import annotations

import json
import sys
import time

import rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState

from stoch2_sim import interfaces as I
from stoch2_sim import robot as R
from stoch2_sim.ros_node import make_executor, qos_profile

PING, PONG = "/bench/ping", "/bench/pong"


def _message() -> JointState:
    return JointState(name=list(R.MOTOR_JOINTS), position=[0.1] * 10, velocity=[0.2] * 10,
                      effort=[0.3] * 10)


def echo(node: Node) -> None:
    """Answer every ping until interrupted."""
    qos = qos_profile(I.STATE_QOS)
    pub = node.create_publisher(JointState, PONG, qos)
    node.create_subscription(JointState, PING, pub.publish, qos)
    executor = make_executor()
    executor.add_node(node)
    while rclpy.ok():
        executor.spin_once(timeout_sec=0.1)


def ping(node: Node, count: int) -> dict:
    """Send `count` pings one after another, each after the previous pong."""
    qos = qos_profile(I.STATE_QOS)
    pub = node.create_publisher(JointState, PING, qos)
    got: list[int] = []
    node.create_subscription(JointState, PONG, lambda m: got.append(1), qos)
    executor = make_executor()
    executor.add_node(node)
    while pub.get_subscription_count() == 0 or node.count_publishers(PONG) == 0:
        executor.spin_once(timeout_sec=0.05)
    time.sleep(0.5)
    msg = _message()
    t0 = time.perf_counter()
    for k in range(count):
        pub.publish(msg)
        while len(got) <= k:
            executor.spin_once(timeout_sec=1.0)
    wall = time.perf_counter() - t0
    return {"round_trips": count, "wall_s": wall, "pingpong_per_s": count / wall}


def main(argv: list[str] | None = None) -> int:
    """Entry point: `echo` or `ping N`."""
    args = sys.argv[1:] if argv is None else argv
    rclpy.init()
    node = Node(f"pingpong_{args[0]}")
    try:
        if args[0] == "echo":
            echo(node)
        else:
            print(json.dumps(ping(node, int(args[1]) if len(args) > 1 else 2000)), flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
