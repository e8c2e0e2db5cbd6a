"""Reading rosbag2-layout MCAP bags through the mcap library (no rclpy).

A finished file is read through its summary (mcap's SeekingReader) and then chunk by
chunk through its chunk index, only the chunks holding the topics asked for; a file
without a summary (a killed recorder, a failed write) is streamed record by record and
read up to its last complete chunk, with a TruncatedBagWarning. Messages decode with
rosbags' CDR deserializer against the definitions the bag itself carries (three times
faster than mcap_ros2's). Written here, because the libraries do not do them: the bag
directory layout (metadata.yaml), telling a finished file from a cut one, the note on what
it lost, and the chunk loop (mcap's SeekingReader in file order reads every chunk before
it yields the first message).
"""

from __future__ import annotations

import os
import struct
import warnings
from collections.abc import Callable, Iterable, Iterator
from functools import partial
from pathlib import Path
from typing import BinaryIO

import yaml
from mcap.data_stream import ReadDataStream
from mcap.exceptions import EndOfFile, McapError
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import Channel, Chunk, Message, Schema, Statistics
from mcap.stream_reader import StreamReader, breakup_chunk
from rosbags.typesys import Stores, TypesysError, get_types_from_msg, get_typestore
from zstandard import ZstdError

from stoch2_analysis.bag_writer import METADATA_FILE, BagError

MAGIC = b"\x89MCAP0\r\n"
_RECORD_HEADER = struct.Struct("<BQ")  # opcode, record length
_CHUNK_TIMES = struct.Struct("<QQ")  # a chunk's first fields: message start and end time
CORRUPT = (McapError, ValueError, struct.error, RuntimeError, ZstdError)
"""What the mcap library and its decompressors raise on damaged data."""


class TruncatedBagWarning(UserWarning):
    """A bag file that ends early (killed recorder); the complete part was read."""


class McapFile:
    """One MCAP file or binary stream: its channels and its messages, read once each."""

    def __init__(self, source: str | Path | BinaryIO, name: str | None = None):
        self._owned = isinstance(source, str | Path)
        self.stream: BinaryIO = open(source, "rb") if self._owned else source  # noqa: SIM115
        self.name = name or str(getattr(self.stream, "name", source if self._owned
                                        else "<stream>"))
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self._reader = SeekingReader(self.stream) if self._finished() else None
        if self._reader is not None:
            summary = self._call(self._reader.get_summary)
            if summary is not None:
                self.schemas, self.channels = dict(summary.schemas), dict(summary.channels)

    def _finished(self) -> bool:
        """True when the file ends in the MCAP magic (its summary and footer were written)."""
        self.stream.seek(0)
        head = self.stream.read(len(MAGIC))
        if head != MAGIC:
            raise BagError(f"{self.name}: not an MCAP file (bad magic {head[:8]!r})")
        size = self.stream.seek(0, os.SEEK_END)
        self.stream.seek(max(size - len(MAGIC), len(MAGIC)))
        tail = self.stream.read(len(MAGIC))
        self.stream.seek(0)
        return tail == MAGIC

    def _call(self, fn, *args):
        try:
            return fn(*args)
        except CORRUPT as exc:
            raise BagError(f"{self.name}: corrupt MCAP data ({exc})") from exc

    def statistics(self) -> Statistics | None:
        """The summary's message counts (None for a file without a summary)."""
        summary = self._reader.get_summary() if self._reader is not None else None
        return summary.statistics if summary is not None else None

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[tuple[Channel, Message]]:
        """(channel, message) of the chosen topics in file order (the recorder's arrival order)."""
        wanted = None if topics is None else set(topics)
        summary = self._reader.get_summary() if self._reader is not None else None
        if summary is not None and summary.chunk_indexes:
            yield from self._indexed_messages(summary, wanted)
        else:
            yield from self._stream_messages(wanted)

    def _indexed_messages(self, summary, wanted: set[str] | None):
        """Chunk by chunk through the chunk index, skipping chunks without a wanted topic.

        (mcap's SeekingReader in file order reads every chunk before the first message.)
        """
        ids = None if wanted is None else {i for i, c in self.channels.items() if c.topic in wanted}
        for index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
            if ids is not None and index.message_index_offsets and not (
                    ids & index.message_index_offsets.keys()):
                continue
            self.stream.seek(index.chunk_start_offset + _RECORD_HEADER.size)
            records = self._call(lambda: breakup_chunk(Chunk.read(ReadDataStream(self.stream))))
            for record in records:
                if isinstance(record, Message) and (ids is None or record.channel_id in ids):
                    yield self.channels[record.channel_id], record

    def _stream_messages(self, wanted: set[str] | None) -> Iterator[tuple[Channel, Message]]:
        """Record by record from the start; stops with a warning at an incomplete record."""
        self.stream.seek(0)
        records = StreamReader(self.stream, skip_magic=False).records
        complete = len(MAGIC)  # end of the last whole record read
        while True:
            try:
                record = next(records)
            except StopIteration:
                return
            except EndOfFile:
                self._warn_truncated(complete)
                return
            except CORRUPT as exc:
                raise BagError(f"{self.name}: corrupt MCAP data ({exc})") from exc
            complete = self.stream.tell()
            if isinstance(record, Schema):
                self.schemas[record.id] = record
            elif isinstance(record, Channel):
                self.channels[record.id] = record
            elif isinstance(record, Message):
                channel = self.channels.get(record.channel_id)
                if channel is None:
                    raise BagError(f"{self.name}: corrupt MCAP data (a message on channel "
                                   f"{record.channel_id}, which is not defined before it)")
                if wanted is None or channel.topic in wanted:
                    yield channel, record

    def _warn_truncated(self, complete: int) -> None:
        size = self.stream.seek(0, os.SEEK_END)
        self.stream.seek(complete)
        head = self.stream.read(_RECORD_HEADER.size + _CHUNK_TIMES.size)
        warnings.warn(f"{self.name}: truncated (killed recorder or failed write): "
                      f"{_lost_note(head, size - complete)}", TruncatedBagWarning, stacklevel=4)

    def close(self) -> None:
        """Close the file if this object opened it."""
        if self._owned:
            self.stream.close()


def _lost_note(head: bytes, lost: int) -> str:
    """What the `lost` bytes after the last whole record were, from their first bytes."""
    if not lost:
        return "no summary section (never finished), every written chunk is complete"
    if lost < _RECORD_HEADER.size:
        return f"lost {lost} bytes of a record header at the end"
    opcode, length = _RECORD_HEADER.unpack_from(head)
    kept = lost - _RECORD_HEADER.size
    if opcode == Opcode.CHUNK and kept >= _CHUNK_TIMES.size:
        t0, t1 = _CHUNK_TIMES.unpack_from(head, _RECORD_HEADER.size)
        return (f"lost the last chunk ({kept} of its {length} bytes were written; messages "
                f"logged {t0 * 1e-9:.3f} s to {t1 * 1e-9:.3f} s)")
    return f"lost the last record (opcode {opcode:#x}, {kept} of {length} bytes written)"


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


def _files(source: str | Path | BinaryIO) -> Iterator[McapFile]:
    sources = [source] if not isinstance(source, str | Path) else bag_files(source)
    for item in sources:
        mcap_file = McapFile(item)
        try:
            yield mcap_file
        finally:
            mcap_file.close()


class Decoders:
    """CDR decoders per schema, built from the ros2msg text in the bag (rosbags)."""

    def __init__(self):
        self._cache: dict[tuple[str, bytes], Callable[[bytes], object]] = {}

    def for_channel(self, mcap_file: McapFile, channel: Channel) -> Callable[[bytes], object]:
        """The decoder of one channel's messages; a BagError if it is not ROS 2 CDR."""
        schema = mcap_file.schemas.get(channel.schema_id)
        if channel.message_encoding != "cdr" or schema is None or schema.encoding != "ros2msg":
            raise BagError(f"{mcap_file.name}: topic {channel.topic} is not ROS 2 CDR")
        key = (schema.name, schema.data)
        if key not in self._cache:
            store = get_typestore(Stores.EMPTY)
            try:
                store.register(get_types_from_msg(schema.data.decode(), schema.name))
            except (TypesysError, UnicodeDecodeError) as exc:
                raise BagError(f"{mcap_file.name}: topic {channel.topic}: bad message "
                               f"definition of {schema.name} ({exc})") from exc
            self._cache[key] = partial(store.deserialize_cdr, typename=schema.name)
        return self._cache[key]


def read_bag(source: str | Path | BinaryIO,
             topics: Iterable[str] | None = None) -> dict[str, list]:
    """A bag directory, MCAP file or stream -> {topic: [(log_time_ns, message), ...]}.

    Every channel of the bag is a key (an empty list when it has no messages); with
    `topics`, only those are decoded and returned.
    """
    wanted = None if topics is None else set(topics)
    decoders, out = Decoders(), {}
    for mcap_file in _files(source):
        _add_channels(out, mcap_file, wanted)  # those in the summary (in their order)
        by_channel: dict[int, Callable[[bytes], object]] = {}
        for channel, message in mcap_file.messages(wanted):
            if channel.id not in by_channel:
                by_channel[channel.id] = decoders.for_channel(mcap_file, channel)
            out.setdefault(channel.topic, []).append(
                (message.log_time, by_channel[channel.id](message.data)))
        _add_channels(out, mcap_file, wanted)  # those seen while streaming a cut file
    return out


def _add_channels(out: dict[str, list], mcap_file: McapFile, wanted: set[str] | None) -> None:
    for channel in mcap_file.channels.values():
        if wanted is None or channel.topic in wanted:
            out.setdefault(channel.topic, [])


def read_raw(source: str | Path) -> tuple[dict[str, str], list[tuple[int, str, bytes]]]:
    """A bag -> ({topic: message type}, [(log_time_ns, topic, CDR bytes)] in log-time order).

    No decoding: what a replay republishes byte for byte.
    """
    types: dict[str, str] = {}
    messages: list[tuple[int, str, bytes]] = []
    for mcap_file in _files(source):
        messages.extend((m.log_time, c.topic, bytes(m.data)) for c, m in mcap_file.messages())
        types.update(topic_types(mcap_file))
    messages.sort(key=lambda m: m[0])
    return types, messages


def topic_types(mcap_file: McapFile) -> dict[str, str]:
    """{topic: message type} of the channels read so far (all of them once read through)."""
    return {c.topic: mcap_file.schemas[c.schema_id].name for c in mcap_file.channels.values()}


def message_counts(source: str | Path) -> dict[str, int]:
    """Messages per topic: from the summary's statistics, else counted by streaming."""
    counts: dict[str, int] = {}
    for mcap_file in _files(source):
        stats = mcap_file.statistics()
        if stats is not None:
            for cid, n in stats.channel_message_counts.items():
                topic = mcap_file.channels[cid].topic
                counts[topic] = counts.get(topic, 0) + n
        else:
            for channel, _ in mcap_file.messages():
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
        for channel in mcap_file.channels.values():
            counts.setdefault(channel.topic, 0)
    return counts
