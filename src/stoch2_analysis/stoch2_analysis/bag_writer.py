"""Writing bags in the rosbag2 MCAP layout through the mcap library (no rclpy).

A bag is a directory holding metadata.yaml and <name>_0.mcap (profile 'ros2', ros2msg
schemas with their dependencies, 'cdr' messages, zstd chunks, offered_qos_profiles in
the channel metadata), as `ros2 bag record -s mcap` writes it. BagWriter takes serialized
CDR bytes (a raw subscription's payload). Written here, because the library does not do
them: the ros2msg schema text (a .msg file and its dependencies) and metadata.yaml.
Reading is stoch2_analysis.bag_reader.
"""

from __future__ import annotations

import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import yaml
from mcap.writer import CompressionType, Writer
from mcap_ros2 import __version__ as MCAP_ROS2_VERSION

from stoch2_sim import interfaces as I

SEPARATOR = "=" * 80
PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
              "int32", "uint32", "int64", "uint64", "string", "wstring"}
METADATA_FILE = "metadata.yaml"
BAG_VERSION = 9  # rosbag2 metadata version of ROS 2 Jazzy


class BagError(ValueError):
    """A bag that cannot be written or read, naming the file and the reason."""


# --- message definitions ---------------------------------------------------------------
def _msg_file(pkg: str, name: str) -> Path:
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    for prefix in [*prefixes, sys.prefix]:
        path = Path(prefix) / "share" / pkg / "msg" / f"{name}.msg"
        if path.is_file():
            return path
    raise BagError(f"message definition {pkg}/msg/{name}: no {name}.msg under "
                   f"share/{pkg}/msg in AMENT_PREFIX_PATH or {sys.prefix}")


def _dependencies(pkg: str, text: str) -> list[tuple[str, str]]:
    """(pkg, Type) of the non-primitive field types of one .msg text, in order."""
    out = []
    for line in text.splitlines():
        tokens = line.split("#", 1)[0].split()
        if len(tokens) < 2 or "=" in tokens[0]:
            continue
        base = re.sub(r"(\[.*\]|<=\d+)$", "", tokens[0]).split("<=")[0]
        if base in PRIMITIVES:
            continue
        parts = base.split("/")
        out.append((parts[0], parts[-1]) if len(parts) > 1 else (pkg, base))
    return out


def message_definition(msg_type: str) -> str:
    """Concatenated ros2msg definition of 'pkg/msg/Type' and its dependencies (rosbag2)."""
    pkg, _, name = msg_type.split("/")
    texts, seen, todo = [], {(pkg, name)}, [(pkg, name)]
    while todo:
        dep_pkg, dep = todo.pop(0)
        text = _msg_file(dep_pkg, dep).read_text()
        texts.append(text if not texts else f"{SEPARATOR}\nMSG: {dep_pkg}/{dep}\n{text}")
        for item in _dependencies(dep_pkg, text):
            if item not in seen:
                seen.add(item)
                todo.append(item)
    return "\n".join(t.rstrip("\n") for t in texts) + "\n"


# --- writing ---------------------------------------------------------------------------
@dataclass
class _TopicInfo:
    msg_type: str
    qos: I.QosSpec
    channel_id: int
    count: int = 0


class BagWriter:
    """Writes serialized messages into a rosbag2-layout MCAP bag (a directory or a stream).

    With a directory path, finish() also writes metadata.yaml; with a binary stream only
    the MCAP data goes there (the stream is not closed).
    """

    def __init__(self, out: str | Path | BinaryIO, chunk_size: int = 1 << 20,
                 compression: str = "zstd"):
        self.path: Path | None = None
        if isinstance(out, str | Path):
            self.path = Path(out)
            if self.path.exists() and any(self.path.iterdir()):
                raise BagError(f"bag directory {self.path} exists and is not empty")
            self.path.mkdir(parents=True, exist_ok=True)
            self.file_name = f"{self.path.name}_0.mcap"
            self._stream: BinaryIO = open(self.path / self.file_name, "wb")  # noqa: SIM115
        else:
            self.file_name = None
            self._stream = out
        kinds = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}
        if compression not in kinds:
            raise BagError(f"compression must be 'zstd' or 'lz4', got {compression!r}")
        self._mcap = Writer(self._stream, chunk_size=chunk_size, compression=kinds[compression])
        self._mcap.start(profile="ros2", library=f"stoch2_analysis mcap-ros2-support/"
                                                 f"{MCAP_ROS2_VERSION}")
        self.compression = compression
        self.topics: dict[str, _TopicInfo] = {}
        self._schemas: dict[str, int] = {}
        self.first_ns: int | None = None  # [ns] earliest log time
        self.last_ns: int | None = None  # [ns] latest log time
        self.finished = False

    def add_topic(self, topic: str, msg_type: str, qos: I.QosSpec = I.STATE_QOS) -> None:
        """Register a topic (a channel with its schema and offered QoS); idempotent."""
        if topic in self.topics:
            return
        if msg_type not in self._schemas:
            self._schemas[msg_type] = self._mcap.register_schema(
                msg_type, "ros2msg", message_definition(msg_type).encode())
        metadata = {"offered_qos_profiles": I.qos_yaml(qos)}
        cid = self._mcap.register_channel(topic, "cdr", self._schemas[msg_type], metadata)
        self.topics[topic] = _TopicInfo(msg_type, qos, cid)

    def write(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Append one serialized (CDR) message; contract topics register themselves."""
        if self.finished:
            raise BagError("bag writer: write() after finish()")
        if topic not in self.topics:
            if topic not in I.TOPIC_BY_NAME:
                raise BagError(f"bag writer: topic {topic} is not registered (add_topic)")
            spec = I.TOPIC_BY_NAME[topic]
            self.add_topic(topic, spec.msg_type, spec.qos)
        info = self.topics[topic]
        info.count += 1
        self.first_ns = min(self.first_ns if self.first_ns is not None else log_time_ns,
                            log_time_ns)
        self.last_ns = max(self.last_ns or 0, log_time_ns)
        self._mcap.add_message(info.channel_id, log_time_ns, bytes(data), log_time_ns,
                               sequence=info.count)

    def flush(self) -> None:
        """Close the chunk in progress and flush it to the file (what a kill keeps)."""
        if not self.finished:
            self._mcap.flush()

    def finish(self) -> None:
        """Write the summary (and metadata.yaml for a directory); idempotent."""
        if self.finished:
            return
        self.finished = True
        self._mcap.finish()
        if self.path is not None:
            self._stream.close()
            (self.path / METADATA_FILE).write_text(yaml.safe_dump(self.metadata(),
                                                                  sort_keys=False))
        else:
            self._stream.flush()

    def metadata(self) -> dict:
        """rosbag2 metadata.yaml contents."""
        start = self.first_ns or 0
        duration = (self.last_ns or start) - start
        total = sum(t.count for t in self.topics.values())
        name = self.file_name or "stream.mcap"
        topics = [{"topic_metadata": {"name": k, "type": t.msg_type, "serialization_format": "cdr",
                                      "offered_qos_profiles": I.qos_yaml(t.qos),
                                      "type_description_hash": ""},
                   "message_count": t.count} for k, t in self.topics.items()]
        return {"rosbag2_bagfile_information": {
            "version": BAG_VERSION, "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": total, "topics_with_message_count": topics,
            "compression_format": "", "compression_mode": "",
            "relative_file_paths": [name],
            "files": [{"path": name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": total}],
            "custom_data": {}, "ros_distro": "jazzy"}}

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.finish()
