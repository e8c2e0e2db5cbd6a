"""recorder_node: records topics into a rosbag2-layout MCAP bag (stoch2_analysis.bag_writer).

    ros2 run stoch2_analysis recorder_node --ros-args -p out:=runs/latest/bag

Raw subscriptions hand over the serialized CDR bytes, written as they are (no decoding on
the hot path). The subscriptions sit on a second node that no executor spins: DDS queues
what arrives (READER_DEPTH messages a topic) and a timer takes everything every poll_period_s,
stamped with the time DDS received it, so the recorder does not wake and run a callback
for each of the five messages of every control step on the cores the control loop needs
(docs/interfaces.md, "Where a lockstep step goes"). Chunks are flushed every
flush_period_s so that a killed recorder loses at most the last one (and the last take's
worth); SIGINT or SIGTERM finalises the bag (summary + metadata.yaml). A failed
write (no space, a file-size limit, a removed folder) logs one error naming the bag and
the cause; the bag is closed, readable up to the failure, the node keeps running (the
graph goes on) and exits with code 1 when stopped.
"""

from __future__ import annotations

import signal
import sys
import time
from dataclasses import replace

import rclpy
from rclpy.node import Node

from stoch2_analysis.bag_writer import BagWriteError, BagWriter
from stoch2_sim import interfaces as I
from stoch2_sim.ros_node import log_final, qos_profile, read_parameters, run_node

READER_DEPTH = 2000
"""[messages] history of each of the recorder's readers. The contract's depth (100: 1 s at
100 Hz) is what the publishers keep; a reader that takes in batches needs room for its own
delays as well, and a lockstep graph on this machine publishes 500-700 states a second, so a
take 0.2 s late lost the oldest of 100 (seen once in make test). Depth is not part of QoS
matching; the bag records the topic's own profile."""

DEFAULTS = {
    "out": "bag",  # bag directory (must not exist or be empty)
    "topics": [t.name for t in I.TOPICS],  # contract topics, or 'name=pkg/msg/Type'
    "flush_period_s": 1.0,  # [s] wall time between chunk flushes
    "compression": "zstd",  # 'zstd' or 'lz4'
    "poll_period_s": 0.02,  # [s] wall time between takes (< READER_DEPTH / message rate)
}
SPECS = {"poll_period_s": I.ParamSpec("[s] wall time between takes of what the subscriptions "
                                      "queued; keep it under READER_DEPTH / message rate",
                                      1e-3, 1.0)}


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
        params = read_parameters(self, DEFAULTS, SPECS)
        topics = [parse_topic(t) for t in params["topics"]]
        self.writer = BagWriter(params["out"], compression=params["compression"])
        self.readers = Node(f"{self.get_name()}_readers", start_parameter_services=False,
                            enable_rosout=False)  # never spun: polled by self._take
        self.subs = []
        self.held: list = []  # taken but arrived after the take began: the next take's
        for t in topics:
            self.writer.add_topic(t.name, t.msg_type, t.qos)
            self.subs.append((t.name, self.readers.create_subscription(
                I.message_class(t.msg_type), t.name, _never_called,
                qos_profile(replace(t.qos, depth=max(t.qos.depth, READER_DEPTH))), raw=True)))
        self.create_timer(params["poll_period_s"], self._take)
        self.create_timer(params["flush_period_s"], self._flush)
        self.get_logger().info(f"recording {[t.name for t in topics]} to {params['out']}")

    def _take(self, everything: bool = False) -> None:
        """Write what the subscriptions queued before this take began, in arrival order.

        A message that arrives while the topics are taken one after another waits for the
        next take (once: a reception clock ahead of ours cannot hold it longer), so the
        file stays in arrival order across takes too."""
        now_ns = time.time_ns()
        new = []
        for topic, sub in self.subs:
            with sub.handle:
                while (got := sub.handle.take_message(sub.msg_type, sub.raw)) is not None:
                    data, info = got  # no reception time from the RMW: the take's
                    new.append((info.get("received_timestamp") or now_ns, topic, data))
        batch, self.held = self.held, []
        if not everything:
            self.held = [m for m in new if m[0] > now_ns]
            new = [m for m in new if m[0] <= now_ns]
        try:
            self.writer.write_batch(batch + new)
        except BagWriteError as exc:
            self.get_logger().error(str(exc))

    def _flush(self) -> None:
        try:
            self.writer.flush()
        except BagWriteError as exc:
            self.get_logger().error(str(exc))

    def counts(self) -> dict[str, int]:
        """Messages written per topic."""
        return self.writer.counts()

    def finish(self) -> None:
        """At exit: take what is still queued, finalise the bag (idempotent), log it."""
        if rclpy.ok():
            self._take(everything=True)
        self.readers.destroy_node()
        try:
            self.writer.finish()
        except BagWriteError as exc:
            self.get_logger().error(str(exc))
        if self.writer.error is None:
            log_final(self, f"bag finished: {self.counts()}")
        else:
            log_final(self, f"bag incomplete: {self.writer.kept()}; "
                            f"{self.writer.dropped} messages not recorded after the failure")


def _never_called(data: bytes) -> None:
    """The readers' callback slot: their node is never spun (RecorderNode._take polls)."""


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
