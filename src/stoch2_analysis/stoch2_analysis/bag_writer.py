"""Writing bags in the rosbag2 MCAP layout through the mcap library (no rclpy).

A bag is a directory holding metadata.yaml and <name>_0.mcap (profile 'ros2', ros2msg
schemas with their dependencies, 'cdr' messages, zstd chunks, offered_qos_profiles in
the channel metadata), as `ros2 bag record -s mcap` writes it. BagWriter takes serialized
CDR bytes (a raw subscription's payload). Written here, because the library does not do
them: the ros2msg schema text (a .msg file and its dependencies) and metadata.yaml.
Reading is stoch2_analysis.bag_reader.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import yaml
from mcap import __version__ as MCAP_VERSION
from mcap.writer import CompressionType, Writer

from stoch2_sim import interfaces as I

SEPARATOR = "=" * 80
PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
              "int32", "uint32", "int64", "uint64", "string", "wstring"}
METADATA_FILE = "metadata.yaml"
BAG_VERSION = 9  # rosbag2 metadata version of ROS 2 Jazzy


class BagError(ValueError):
    """A bag that cannot be written or read, naming the file and the reason."""


class BagWriteError(BagError):
    """Writing a bag failed (no space, a file-size limit, a removed folder); it was closed."""


# --- message definitions ---------------------------------------------------------------
def _msg_text(pkg: str, name: str, known: dict[str, str]) -> str:
    if f"{pkg}/msg/{name}" in known:
        return known[f"{pkg}/msg/{name}"]
    return _msg_file(pkg, name).read_text()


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


def message_definition(msg_type: str, known: dict[str, str] | None = None) -> str:
    """Concatenated ros2msg definition of 'pkg/msg/Type' and its dependencies (rosbag2).

    known: .msg texts by 'pkg/msg/Type' for packages that are not installed.
    """
    pkg, _, name = msg_type.split("/")
    texts, seen, todo = [], {(pkg, name)}, [(pkg, name)]
    while todo:
        dep_pkg, dep = todo.pop(0)
        text = _msg_text(dep_pkg, dep, known or {})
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
    qos_yaml: str  # offered_qos_profiles
    channel_id: int
    count: int = 0


class _File:
    """An unbuffered bag file that writes every byte or raises, and knows its length."""

    def __init__(self, path: Path):
        self.raw = open(path, "wb", buffering=0)  # noqa: SIM115
        self.position = 0  # [bytes] written so far

    def write(self, data) -> int:
        view = memoryview(data).cast("B")
        size = view.nbytes
        while view:
            view = view[self.raw.write(view):]
        self.position += size
        return size

    def tell(self) -> int:
        return self.position

    def flush(self) -> None:
        """Nothing is buffered here."""

    def removed(self) -> bool:
        """True when the file was deleted (its folder removed) while open."""
        return os.fstat(self.raw.fileno()).st_nlink == 0

    def cut(self, length: int) -> None:
        """Drop everything after `length` bytes and close."""
        try:
            os.ftruncate(self.raw.fileno(), length)
        finally:
            self.raw.close()


class BagWriter:
    """Writes serialized messages into a rosbag2-layout MCAP bag (a directory or a stream).

    With a directory path, finish() also writes metadata.yaml (the MCAP file is
    <dir>_0.mcap unless file_name says otherwise); with a binary stream only the MCAP data
    goes there (the stream is not closed). The first failed write (no space,
    a file-size limit, a removed folder) raises BagWriteError once: the file is cut back to
    its last whole record and closed, so it reads back up to there, and later messages are
    dropped (counted in `dropped`).
    """

    def __init__(self, out: str | Path | BinaryIO, chunk_size: int = 1 << 20,
                 compression: str = "zstd", file_name: str | None = None):
        kinds = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}
        if compression not in kinds:
            raise BagError(f"compression must be 'zstd' or 'lz4', got {compression!r}")
        self.path: Path | None = None
        self.file_name: str | None = None
        self._file: _File | None = None
        self._stream = (out if not isinstance(out, str | Path)
                        else self._open(Path(out), file_name))
        self._mcap = Writer(self._stream, chunk_size=chunk_size, compression=kinds[compression])
        self.compression = compression
        self.topics: dict[str, _TopicInfo] = {}
        self._schemas: dict[tuple[str, str], int] = {}
        self.first_ns: int | None = None  # [ns] earliest log time
        self.last_ns: int | None = None  # [ns] latest log time
        self.finished = False
        self.error: str | None = None  # what made writing fail
        self.dropped = 0  # messages given after a failure
        self._durable = (0, {})  # (file length, counts per topic) at the last whole record
        self._guarded(self._mcap.start, profile="ros2",
                      library=f"stoch2_analysis mcap/{MCAP_VERSION}")

    def _open(self, path: Path, file_name: str | None) -> _File:
        self.path = path
        if path.exists() and any(path.iterdir()):
            raise BagError(f"bag directory {path} exists and is not empty")
        self.file_name = file_name or f"{path.name}_0.mcap"
        try:
            path.mkdir(parents=True, exist_ok=True)
            self._file = _File(path / self.file_name)
        except OSError as exc:
            raise BagError(f"bag {path}: cannot create it: {exc.strerror or exc}") from exc
        return self._file

    def add_topic(self, topic: str, msg_type: str, qos: I.QosSpec = I.STATE_QOS,
                  definition: str | None = None) -> None:
        """Register a topic (a channel with its schema and offered QoS); idempotent.

        definition: the ros2msg text when msg_type's .msg files are not installed.
        """
        if topic not in self.topics:
            self.add_channel(topic, msg_type, definition or message_definition(msg_type),
                             I.qos_yaml(qos))

    def add_channel(self, topic: str, msg_type: str, definition: str, qos_yaml: str) -> None:
        """Register a topic from its schema text and offered_qos_profiles (copying a bag)."""
        if topic in self.topics:
            return
        key = (msg_type, definition)
        if key not in self._schemas:
            self._schemas[key] = self._guarded(self._mcap.register_schema, msg_type,
                                               "ros2msg", definition.encode())
        cid = self._guarded(self._mcap.register_channel, topic, "cdr", self._schemas[key],
                            {"offered_qos_profiles": qos_yaml})
        self.topics[topic] = _TopicInfo(msg_type, qos_yaml, cid)

    def write(self, topic: str, data: bytes, log_time_ns: int,
              publish_time_ns: int | None = None) -> None:
        """Append one serialized (CDR) message; contract topics register themselves."""
        if self.finished:
            raise BagError("bag writer: write() after finish()")
        if self.error is not None:
            self.dropped += 1
            return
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
        publish = log_time_ns if publish_time_ns is None else publish_time_ns
        self._guarded(self._mcap.add_message, info.channel_id, log_time_ns, bytes(data),
                      publish, sequence=info.count)

    def write_batch(self, messages) -> None:
        """Append (log_time_ns, topic, data) messages taken together from several topics, in
        log-time order (each topic's own order kept for equal times). After a failed write
        the rest count as dropped, and the BagWriteError is raised once, at the end."""
        failure = None
        for log_time_ns, topic, data in sorted(messages, key=lambda m: m[0]):
            try:
                self.write(topic, data, log_time_ns)
            except BagWriteError as exc:
                failure = exc
        if failure is not None:
            raise failure

    def flush(self) -> None:
        """Close the chunk in progress and write it to the file (what a kill keeps)."""
        if self.finished or self.error is not None:
            return
        self._guarded(self._mcap.flush)
        if self._file is not None and self._file.removed():
            gone = FileNotFoundError(errno.ENOENT, "the file was deleted (folder removed?)")
            raise self._failure(gone, what=self.file_name) from gone

    def _guarded(self, call, *args, **kwargs):
        """Run one mcap writer call; a failed write closes the bag (BagWriteError)."""
        before = self._file.position if self._file is not None else 0
        try:
            result = call(*args, **kwargs)
        except OSError as exc:
            raise self._failure(exc, what=self.file_name) from exc
        if self._file is not None and self._file.position != before:
            self._durable = (self._file.position, self.counts())
        return result

    def _failure(self, exc: OSError, what: str | None, cut: bool = True) -> BagWriteError:
        """Cut the file back to its last whole record, close it, write metadata.yaml."""
        cause = exc.strerror or str(exc)
        if exc.errno in errno.errorcode:
            cause += f" ({errno.errorcode[exc.errno]})"
        length, counts = self._durable if cut else (0, self.counts())
        self.error = (f"bag {self.path or '<stream>'}: writing {what or 'the stream'} failed: "
                      f"{cause}; the bag is closed with the {sum(counts.values())} messages "
                      "written before, and records nothing more")
        if self._file is not None and cut:
            with contextlib.suppress(OSError):
                self._file.cut(length)
            with contextlib.suppress(OSError):
                self._write_metadata(counts)
        return BagWriteError(self.error)

    def counts(self) -> dict[str, int]:
        """Messages written per topic (what the bag holds once finished)."""
        return {k: t.count for k, t in self.topics.items()}

    def kept(self) -> dict[str, int]:
        """Messages per topic the file holds: all, or after a failure those before it."""
        return self.counts() if self.error is None else dict(self._durable[1])

    def finish(self) -> None:
        """Write the summary (and metadata.yaml for a directory); idempotent."""
        if self.finished:
            return
        self.finished = True
        if self.error is not None:
            return
        self._guarded(self._mcap.finish)
        self._stream.flush()
        if self._file is None:
            return
        self._file.raw.close()
        try:
            self._write_metadata(self.counts())
        except OSError as exc:  # the MCAP file is whole: keep it
            raise self._failure(exc, what=METADATA_FILE, cut=False) from exc

    def _write_metadata(self, counts: dict[str, int]) -> None:
        (self.path / METADATA_FILE).write_text(yaml.safe_dump(self.metadata(counts),
                                                              sort_keys=False))

    def metadata(self, counts: dict[str, int] | None = None) -> dict:
        """rosbag2 metadata.yaml contents (counts: messages per topic, default all)."""
        counts = self.counts() if counts is None else counts
        start = self.first_ns or 0
        duration = (self.last_ns or start) - start
        total = sum(counts.values())
        name = self.file_name or "stream.mcap"
        topics = [{"topic_metadata": {"name": k, "type": t.msg_type, "serialization_format": "cdr",
                                      "offered_qos_profiles": t.qos_yaml,
                                      "type_description_hash": ""},
                   "message_count": counts.get(k, 0)} for k, t in self.topics.items()]
        custom = {"stoch2_write_error": self.error} if self.error else {}
        return {"rosbag2_bagfile_information": {
            "version": BAG_VERSION, "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": total, "topics_with_message_count": topics,
            "compression_format": "", "compression_mode": "",
            "relative_file_paths": [name],
            "files": [{"path": name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": total}],
            "custom_data": custom, "ros_distro": "jazzy"}}

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.finish()
