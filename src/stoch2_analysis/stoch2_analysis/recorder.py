"""Bags in the rosbag2 MCAP layout, written and read without rclpy.

A bag is a directory holding metadata.yaml and <name>_0.mcap (profile 'ros2', ros2msg
schemas with their dependencies, 'cdr' messages, zstd chunks, offered_qos_profiles in
the channel metadata), as `ros2 bag record -s mcap` writes it. BagWriter takes serialized
CDR bytes (a raw subscription's payload); read_bag decodes with mcap_ros2 and keeps
everything but the last chunk of a file cut short by a killed recorder.
"""

from __future__ import annotations

import io
import os
import re
import struct
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import yaml
from mcap.exceptions import EndOfFile, McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer
from mcap_ros2 import __version__ as MCAP_ROS2_VERSION
from mcap_ros2.decoder import DecoderFactory

from stoch2_sim import interfaces as I

MAGIC = b"\x89MCAP0\r\n"
SEPARATOR = "=" * 80
PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
              "int32", "uint32", "int64", "uint64", "string", "wstring"}
METADATA_FILE = "metadata.yaml"
BAG_VERSION = 9  # rosbag2 metadata version of ROS 2 Jazzy


class BagError(ValueError):
    """A bag that cannot be written or read, naming the file and the reason."""


class TruncatedBagWarning(UserWarning):
    """A bag file that ends early (killed recorder); the complete part was read."""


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


# --- reading ---------------------------------------------------------------------------
def _complete_prefix(data: bytes, name: str) -> tuple[int, str | None]:
    """Length of the data that holds whole records, and a note on what was cut off."""
    if len(data) < len(MAGIC) or data[:len(MAGIC)] != MAGIC:
        raise BagError(f"{name}: not an MCAP file (bad magic {data[:8]!r})")
    pos = len(MAGIC)
    while pos + 9 <= len(data):
        opcode, length = struct.unpack_from("<BQ", data, pos)
        end = pos + 9 + length
        if end > len(data):
            return pos, _lost_note(data, pos, opcode, length)
        if opcode == Opcode.FOOTER:
            return end, None
        pos = end
    if pos == len(data):
        return pos, "no summary section (never finished), every written chunk is complete"
    return pos, f"lost {len(data) - pos} bytes of a record header at the end"


def _lost_note(data: bytes, pos: int, opcode: int, length: int) -> str:
    kept = len(data) - pos - 9
    if opcode == Opcode.CHUNK and kept >= 16:
        t0, t1 = struct.unpack_from("<QQ", data, pos + 9)
        return (f"lost the last chunk ({kept} of its {length} bytes were written; messages "
                f"logged {t0 * 1e-9:.3f} s to {t1 * 1e-9:.3f} s)")
    return f"lost the last record (opcode {opcode:#x}, {kept} of {length} bytes written)"


def _records(data: bytes, name: str):
    end, note = _complete_prefix(data, name)
    if note is not None:
        warnings.warn(f"{name}: truncated (killed recorder?): {note}", TruncatedBagWarning,
                      stacklevel=3)
    reader = StreamReader(io.BytesIO(data[len(MAGIC):end]), skip_magic=True)
    try:
        yield from reader.records
    except EndOfFile:
        return
    except McapError as exc:
        raise BagError(f"{name}: corrupt MCAP data ({exc})") from exc


def read_mcap(source: str | Path | BinaryIO, name: str | None = None) -> dict[str, list]:
    """One MCAP file or stream -> {topic: [(log_time_ns, decoded message), ...]}."""
    if isinstance(source, str | Path):
        name = name or str(source)
        data = Path(source).read_bytes()
    else:
        name = name or getattr(source, "name", "<stream>")
        data = source.read()
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    factory, out = DecoderFactory(), {}
    for record in _records(data, name):
        if isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
            out.setdefault(record.topic, [])
        elif isinstance(record, Message):
            channel = channels[record.channel_id]
            decode = factory.decoder_for(channel.message_encoding,
                                         schemas.get(channel.schema_id))
            if decode is None:
                raise BagError(f"{name}: topic {channel.topic} is not ROS 2 CDR")
            out[channel.topic].append((record.log_time, decode(record.data)))
    return out


def read_raw(source: str | Path) -> tuple[dict[str, str], list[tuple[int, str, bytes]]]:
    """A bag -> ({topic: message type}, [(log_time_ns, topic, CDR bytes)] in log-time order).

    No decoding: what a replay republishes byte for byte.
    """
    types: dict[str, str] = {}
    messages: list[tuple[int, str, bytes]] = []
    for f in bag_files(source):
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        for record in _records(Path(f).read_bytes(), str(f)):
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
                types[record.topic] = schemas[record.schema_id].name
            elif isinstance(record, Message):
                messages.append((record.log_time, channels[record.channel_id].topic,
                                 bytes(record.data)))
    messages.sort(key=lambda m: m[0])
    return types, messages


def bag_files(path: str | Path) -> list[Path]:
    """The MCAP files of a bag directory (from metadata.yaml, else *.mcap) or a file itself."""
    path = Path(path)
    if path.is_file():
        return [path]
    if not path.is_dir():
        raise BagError(f"{path}: no such bag")
    meta = path / METADATA_FILE
    if meta.is_file():
        info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
        return [path / p for p in info["relative_file_paths"]]
    files = sorted(path.glob("*.mcap"))
    if not files:
        raise BagError(f"{path}: neither {METADATA_FILE} nor an .mcap file")
    return files


def read_bag(source: str | Path | BinaryIO) -> dict[str, list]:
    """A bag directory, MCAP file or stream -> {topic: [(log_time_ns, message), ...]}."""
    if not isinstance(source, str | Path):
        return read_mcap(source)
    out: dict[str, list] = {}
    for f in bag_files(source):
        for topic, items in read_mcap(f).items():
            out.setdefault(topic, []).extend(items)
    return out
