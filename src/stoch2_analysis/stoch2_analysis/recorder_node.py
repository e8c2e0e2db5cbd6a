"""recorder_node: records topics into a rosbag2-layout MCAP bag (stoch2_analysis.bag_writer).

    ros2 run stoch2_analysis recorder_node --ros-args -p out:=runs/latest/bag

Raw subscriptions hand over the serialized CDR bytes, written as they are (no decoding on
the hot path). Chunks are flushed every flush_period_s so that a killed recorder loses at
most the last one; SIGINT or SIGTERM finalises the bag (summary + metadata.yaml). A failed
write (no space, a file-size limit, a removed folder) logs one error naming the bag and
the cause; the bag is closed, readable up to the failure, the node keeps running (the
graph goes on) and exits with code 1 when stopped.
"""

from __future__ import annotations

import signal
import sys

from rclpy.node import Node

from stoch2_analysis.bag_writer import BagWriteError, BagWriter
from stoch2_sim import interfaces as I
from stoch2_sim.ros_node import log_final, qos_profile, read_parameters, run_node

DEFAULTS = {
    "out": "bag",  # bag directory (must not exist or be empty)
    "topics": [t.name for t in I.TOPICS],  # contract topics, or 'name=pkg/msg/Type'
    "flush_period_s": 1.0,  # [s] wall time between chunk flushes
    "compression": "zstd",  # 'zstd' or 'lz4'
}


def parse_topic(entry: str) -> I.Topic:
    """'name' of a contract topic, or 'name=pkg/msg/Type' -> its Topic."""
    name, _, msg_type = entry.partition("=")
    if msg_type:
        return I.Topic(name, msg_type, I.STATE_QOS, "?", "recorded as configured")
    if name not in I.TOPIC_BY_NAME:
        raise ValueError(f"topic {name} is not in the contract: give it as {name}=pkg/msg/Type")
    return I.TOPIC_BY_NAME[name]


class RecorderNode(Node):
    """Thin rclpy shell around a BagWriter."""

    def __init__(self):
        super().__init__("recorder_node")
        params = read_parameters(self, DEFAULTS)
        topics = [parse_topic(t) for t in params["topics"]]
        self.writer = BagWriter(params["out"], compression=params["compression"])
        for t in topics:
            self.writer.add_topic(t.name, t.msg_type, t.qos)
            self.create_subscription(I.message_class(t.msg_type), t.name, self._writer_for(t.name),
                                     qos_profile(t.qos), raw=True)
        self.create_timer(params["flush_period_s"], self._flush)
        self.get_logger().info(f"recording {[t.name for t in topics]} to {params['out']}")

    def _writer_for(self, topic: str):
        def on_message(data: bytes) -> None:
            try:
                self.writer.write(topic, data, self.get_clock().now().nanoseconds)
            except BagWriteError as exc:
                self.get_logger().error(str(exc))
        return on_message

    def _flush(self) -> None:
        try:
            self.writer.flush()
        except BagWriteError as exc:
            self.get_logger().error(str(exc))

    def counts(self) -> dict[str, int]:
        """Messages written per topic."""
        return self.writer.counts()

    def finish(self) -> None:
        """At exit: finalise the bag (idempotent) and log what it holds."""
        try:
            self.writer.finish()
        except BagWriteError as exc:
            self.get_logger().error(str(exc))
        if self.writer.error is None:
            log_final(self, f"bag finished: {self.counts()}")
        else:
            log_final(self, f"bag incomplete: {self.writer.kept()}; "
                            f"{self.writer.dropped} messages not recorded after the failure")


def main(args: list[str] | None = None) -> int:
    """Entry point `recorder_node`: record until SIGINT or SIGTERM; 1 if a write failed."""
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a file-size limit: EFBIG, not a kill
    nodes: list[RecorderNode] = []

    def make() -> RecorderNode:
        nodes.append(RecorderNode())
        return nodes[-1]
    code = run_node("recorder_node", make, args=args)
    return code or int(bool(nodes and nodes[0].writer.error))


if __name__ == "__main__":
    sys.exit(main())
