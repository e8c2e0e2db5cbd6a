"""replay_node: republish a bag's topics with the recorded timing, like `ros2 bag play`.

    python -m stoch2_analysis.replay_node --ros-args -p bag:=runs/latest/bag -p rate:=1.0

Messages go out byte for byte as recorded (no decode), on the contract's QoS; the bag's
/clock goes out too, so nodes with use_sim_time follow the log.
"""

from __future__ import annotations

import sys
import time

import rclpy
from rclpy.node import Node

from stoch2_analysis.bag_reader import read_raw
from stoch2_analysis.replay import ReplayConfig, schedule
from stoch2_sim import interfaces as I
from stoch2_sim.ros_node import log_final, qos_profile, read_parameters, run_node, signals_as_flag

DEFAULTS = {"bag": "", "rate": 1.0, "start_offset_s": 0.0, "loop": False, "topics": [""],
            "wait_subscribers_s": 2.0}
SPECS = {  # all read at start: read-only
    "bag": I.ParamSpec("bag directory or MCAP file to play"),
    "rate": I.ParamSpec("playback speed over the recorded timing", 1e-3, 1e3),
    "start_offset_s": I.ParamSpec("[s] skip this much of the bag's start", 0.0, 1e6),
    "loop": I.ParamSpec("play the bag again and again"),
    "topics": I.ParamSpec("topics to play ('' entries ignored; none: all)"),
    "wait_subscribers_s": I.ParamSpec("[s] wall wait for subscribers before playing", 0.0, 600.0),
}


class ReplayNode(Node):
    """Publishers for the bag's topics and the playback loop."""

    def __init__(self):
        super().__init__("replay_node")
        p = read_parameters(self, DEFAULTS, SPECS)
        self.config = ReplayConfig(bag=p["bag"], rate=p["rate"],
                                   start_offset_s=p["start_offset_s"], loop=p["loop"],
                                   topics=tuple(t for t in p["topics"] if t))
        types, self.messages = read_raw(self.config.bag)
        self.pubs = {topic: self.create_publisher(
            I.message_class(kind), topic,
            qos_profile(I.TOPIC_BY_NAME[topic].qos if topic in I.TOPIC_BY_NAME
                        else I.STATE_QOS)) for topic, kind in types.items()}
        self.wait_s = p["wait_subscribers_s"]
        self.published = 0

    def _wait_for_subscribers(self, stop) -> None:
        deadline = time.monotonic() + self.wait_s
        while not stop() and time.monotonic() < deadline and not all(
                pub.get_subscription_count() for pub in self.pubs.values()):
            rclpy.spin_once(self, timeout_sec=0.05)

    def play(self, stop=lambda: False) -> None:
        """Publish every scheduled message at its time (wall clock, scaled by the rate),
        until stop() is true (checked between messages and every 0.05 s of a wait)."""
        self._wait_for_subscribers(stop)
        start, last = time.monotonic(), 0.0
        for at, topic, data in schedule(self.messages, self.config):
            if at < last:  # a new loop pass
                start = time.monotonic()
            last = at
            while not stop() and (delay := start + at - time.monotonic()) > 0:
                time.sleep(min(delay, 0.05))
            if stop():
                return
            self.pubs[topic].publish(data)
            self.published += 1

    def finish(self) -> None:
        """At exit: how much went out."""
        log_final(self, f"published {self.published} messages")


def _play(node: ReplayNode) -> None:
    """Play; Ctrl-C (or SIGTERM) stops it between messages, never inside rclpy."""
    with signals_as_flag() as caught:
        node.play(stop=lambda: bool(caught))
        if not caught:
            time.sleep(0.5)  # let reliable deliveries finish before the publishers go


def main(argv: list[str] | None = None) -> int:
    """Entry point: play, then exit (or loop until Ctrl-C)."""
    return run_node("replay_node", ReplayNode, _play, argv)


if __name__ == "__main__":
    sys.exit(main())
