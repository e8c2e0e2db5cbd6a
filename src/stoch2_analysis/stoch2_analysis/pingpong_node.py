"""pingpong_node: a bare rclpy request/response loop between two processes (benchmark).

    python -m stoch2_analysis.pingpong_node echo      # answers /bench/ping on /bench/pong
    python -m stoch2_analysis.pingpong_node ping 3000 # prints round trips per second

The messages are /joint_states-sized JointStates on the contract's QoS, spun by the
stack's executor (ros_node.make_executor), so the figure is the rate limit of any
lockstep loop in this stack.

    python -m stoch2_analysis.pingpong_node graph_echo           # the policy's side
    python -m stoch2_analysis.pingpong_node graph_ping 3000 [R]  # the driver's side

The same loop with a lockstep step's messages and nothing else: the driver's side publishes
the four state messages of the contract (sim_node.new_state_messages, in STATE_TOPICS order,
on /bench-prefixed topics with the contract's QoS), the policy's side answers each pair of
/imu/data and /joint_states with one command, and the next round starts when it arrives.
R (0 by default) is the number of other readers of every topic to wait for (a recorder
started beside them). No physics, no policy arithmetic: the figure is what the contract's
messages alone leave of a lockstep step on this machine.
"""

from __future__ import annotations

import json
import sys
import time

import rclpy
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState

from stoch2_sim import interfaces as I
from stoch2_sim import robot as R
from stoch2_sim.ros_node import make_executor, qos_profile

PING, PONG = "/bench/ping", "/bench/pong"
GRAPH_PREFIX = "/bench"
"""The graph ping-pong's topics are the contract's under this prefix."""


def graph_topic(topic: I.Topic) -> str:
    """A contract topic's name in the graph ping-pong."""
    return GRAPH_PREFIX + topic.name


def _message() -> JointState:
    return JointState(name=list(R.MOTOR_JOINTS), position=[0.1] * 10, velocity=[0.2] * 10,
                      effort=[0.3] * 10)


def echo(node: Node) -> None:
    """Answer every ping until interrupted."""
    qos = qos_profile(I.STATE_QOS)
    pub = node.create_publisher(JointState, PONG, qos)
    node.create_subscription(JointState, PING, pub.publish, qos)
    _spin_forever(node)


def _spin_forever(node: Node) -> None:
    """Spin `node` on the stack's executor until interrupted (an echo's life)."""
    executor = make_executor()
    executor.add_node(node)
    while rclpy.ok():
        executor.spin_once(timeout_sec=0.1)


def _rate(count: int, wall_s: float) -> dict:
    """A ping's result line."""
    return {"round_trips": count, "wall_s": wall_s, "pingpong_per_s": count / wall_s}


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
    return _rate(count, time.perf_counter() - t0)


def graph_echo(node: Node) -> None:
    """The policy's side of the graph ping-pong: one command per (joint states, IMU) pair
    of the same stamp, until interrupted."""
    pub = node.create_publisher(JointState, graph_topic(I.JOINT_COMMANDS),
                                qos_profile(I.JOINT_COMMANDS.qos))
    command = JointState(name=list(R.MOTOR_JOINTS), position=[0.0] * R.NUM_MOTORS)
    latest: dict[str, object] = {}

    def take(key: str):
        def callback(msg) -> None:
            latest[key] = msg.header.stamp
            if latest.get("joints") == latest.get("imu"):
                command.header.stamp = msg.header.stamp
                pub.publish(command)
        return callback

    node.create_subscription(JointState, graph_topic(I.JOINT_STATES), take("joints"),
                             qos_profile(I.JOINT_STATES.qos))
    node.create_subscription(Imu, graph_topic(I.IMU), take("imu"), qos_profile(I.IMU.qos))
    _spin_forever(node)


def graph_ping(node: Node, count: int, other_readers: int = 0) -> dict:
    """The driver's side: `count` rounds of the four state messages, each after the
    previous round's command. Waits for the policy's side and `other_readers` more readers
    of every topic first."""
    from stoch2_sim.sim_node import new_state_messages

    messages = new_state_messages()
    pubs = [(node.create_publisher(I.message_class(t.msg_type), graph_topic(t),
                                   qos_profile(t.qos)), messages[t.name])
            for t in I.STATE_TOPICS]
    got: list[int] = []
    node.create_subscription(JointState, graph_topic(I.JOINT_COMMANDS),
                             lambda m: got.append(1), qos_profile(I.JOINT_COMMANDS.qos))
    executor = make_executor()
    executor.add_node(node)
    policy_reads = {graph_topic(I.IMU), graph_topic(I.JOINT_STATES)}
    while not (all(pub.get_subscription_count()
                   >= other_readers + (pub.topic_name in policy_reads) for pub, _ in pubs)
               and node.count_publishers(graph_topic(I.JOINT_COMMANDS)) > 0
               and node.count_subscribers(graph_topic(I.JOINT_COMMANDS)) >= 1 + other_readers):
        executor.spin_once(timeout_sec=0.05)
    time.sleep(0.5)
    t0 = time.perf_counter()
    for k in range(count):
        stamp_ns = (k + 1) * 10_000_000
        for _, msg in pubs:
            stamp = msg.clock if hasattr(msg, "clock") else msg.header.stamp
            stamp.sec, stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        for pub, msg in pubs:
            pub.publish(msg)
        while len(got) <= k:
            executor.spin_once(timeout_sec=1.0)
    return _rate(count, time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> int:
    """Entry point: `echo`, `ping N`, `graph_echo` or `graph_ping N [READERS]`."""
    args = sys.argv[1:] if argv is None else argv
    rclpy.init()
    node = Node(f"pingpong_{args[0]}")
    count = int(args[1]) if len(args) > 1 else 2000
    try:
        if args[0] == "echo":
            echo(node)
        elif args[0] == "graph_echo":
            graph_echo(node)
        elif args[0] == "graph_ping":
            readers = int(args[2]) if len(args) > 2 else 0
            print(json.dumps(graph_ping(node, count, readers)), flush=True)
        else:
            print(json.dumps(ping(node, count)), flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
