"""The MCAP bag writer and reader (no DDS): round trips, truncation, bad files, layout."""

import io

import pytest
import yaml
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from stoch2_analysis.bag_reader import BagError, TruncatedBagWarning, read_bag
from stoch2_analysis.bag_writer import BagWriter, message_definition
from stoch2_analysis.trace import trace_from_messages
from stoch2_sim import robot as R


def joint_state(k: int) -> bytes:
    msg = JointState(name=list(R.MOTOR_JOINTS), position=[0.01 * k] * 10,
                     velocity=[1.0] * 10, effort=[0.5] * 10)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 10_000_000, 1_000_000_000)
    return serialize_message(msg)


def odom(k: int) -> bytes:
    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 10_000_000, 1_000_000_000)
    msg.pose.pose.position.x = 0.001 * k
    msg.pose.pose.orientation.w = 1.0
    return serialize_message(msg)


def write(out, n: int = 300, chunk_size: int = 4096, compression: str = "zstd") -> BagWriter:
    with BagWriter(out, chunk_size=chunk_size, compression=compression) as writer:
        for k in range(n):
            writer.write("/joint_states", joint_state(k), 1_000 + k)
            writer.write("/odom", odom(k), 1_000 + k)
    return writer


@pytest.mark.parametrize("compression", ["zstd", "lz4"])
def test_round_trip_through_bytesio(compression):
    buf = io.BytesIO()
    writer = write(buf, compression=compression)
    writer.finish()  # idempotent
    buf.seek(0)
    topics = read_bag(buf)
    assert {k: len(v) for k, v in topics.items()} == {"/joint_states": 300, "/odom": 300}
    t, msg = topics["/joint_states"][7]
    assert t == 1_007 and list(msg.name) == list(R.MOTOR_JOINTS)
    assert msg.position[0] == pytest.approx(0.07)
    assert topics["/odom"][5][1].pose.pose.position.x == pytest.approx(0.005)
    trace = trace_from_messages(topics)
    assert trace.position.shape == (300, 10) and trace.base_position[5, 0] == pytest.approx(0.005)


def test_profile_schemas_encoding_and_qos_metadata():
    buf = io.BytesIO()
    write(buf, n=5)
    buf.seek(0)
    reader = make_reader(buf)
    assert reader.get_header().profile == "ros2"
    summary = reader.get_summary()
    schemas = {s.name: s for s in summary.schemas.values()}
    assert set(schemas) == {"sensor_msgs/msg/JointState", "nav_msgs/msg/Odometry"}
    assert all(s.encoding == "ros2msg" for s in schemas.values())
    odom_def = schemas["nav_msgs/msg/Odometry"].data.decode()
    assert "=" * 80 + "\nMSG: geometry_msgs/PoseWithCovariance\n" in odom_def
    assert "MSG: builtin_interfaces/Time" in odom_def
    for channel in summary.channels.values():
        assert channel.message_encoding == "cdr"
        qos = yaml.safe_load(channel.metadata["offered_qos_profiles"])
        assert qos[0]["reliability"] == "reliable" and qos[0]["depth"] == 100
    assert {c.compression for c in summary.chunk_indexes} == {"zstd"}


def test_truncated_file_keeps_all_but_the_last_chunk_and_warns():
    buf = io.BytesIO()
    write(buf)
    data = buf.getvalue()
    chunks = sorted(make_reader(io.BytesIO(data)).get_summary().chunk_indexes,
                    key=lambda c: c.chunk_start_offset)
    assert len(chunks) > 3
    last = chunks[-1]
    cut = data[:last.chunk_start_offset + last.chunk_length // 2]
    with pytest.warns(TruncatedBagWarning, match=r"truncated.*lost the last chunk \(\d+ of"):
        topics = read_bag(io.BytesIO(cut))
    records = StreamReader(io.BytesIO(data), emit_chunks=True).records
    last_chunk = [r for r in records if isinstance(r, Chunk)][-1]
    in_last = sum(isinstance(r, Message) for r in breakup_chunk(last_chunk))
    assert in_last > 0
    assert sum(len(v) for v in topics.values()) == 600 - in_last
    assert max(t for v in topics.values() for t, _ in v) <= last.message_start_time


def test_killed_recorder_file_without_summary_reads_back(tmp_path):
    writer = BagWriter(tmp_path / "bag", chunk_size=1 << 20)
    for k in range(50):
        writer.write("/joint_states", joint_state(k), k)
    writer.flush()  # what the recorder node does every second
    for k in range(50, 60):
        writer.write("/joint_states", joint_state(k), k)  # never flushed: lost
    with pytest.warns(TruncatedBagWarning):
        topics = read_bag(tmp_path / "bag")  # no metadata.yaml yet: the .mcap is found
    assert len(topics["/joint_states"]) == 50
    writer.finish()


def test_non_mcap_file_error_names_the_file(tmp_path):
    bad = tmp_path / "notes.mcap"
    bad.write_text("hello, I am not a bag\n")
    with pytest.raises(BagError, match="notes.mcap: not an MCAP file"):
        read_bag(bad)
    with pytest.raises(BagError, match="no such bag"):
        read_bag(tmp_path / "missing")


def test_bag_directory_layout_and_metadata(tmp_path):
    out = tmp_path / "demo_bag"
    write(out, n=20)
    assert sorted(p.name for p in out.iterdir()) == ["demo_bag_0.mcap", "metadata.yaml"]
    info = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["storage_identifier"] == "mcap" and info["message_count"] == 40
    assert info["relative_file_paths"] == ["demo_bag_0.mcap"]
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert topics["/odom"]["message_count"] == 20
    assert topics["/odom"]["topic_metadata"]["type"] == "nav_msgs/msg/Odometry"
    assert topics["/odom"]["topic_metadata"]["serialization_format"] == "cdr"
    assert info["duration"]["nanoseconds"] == 19
    assert len(read_bag(out)["/joint_states"]) == 20
    with pytest.raises(BagError, match="not empty"):
        BagWriter(out)


def test_unregistered_topic_and_write_after_finish_are_errors():
    writer = BagWriter(io.BytesIO())
    with pytest.raises(BagError, match="not registered"):
        writer.write("/chatter", b"", 0)
    writer.add_topic("/chatter", "std_msgs/msg/String")
    writer.write("/chatter", serialize_message(__import__("std_msgs.msg").msg.String()), 0)
    writer.finish()
    with pytest.raises(BagError, match="after finish"):
        writer.write("/chatter", b"", 1)


def test_message_definition_lists_each_dependency_once():
    text = message_definition("sensor_msgs/msg/Imu")
    assert text.count("MSG: std_msgs/Header") == 1
    assert text.count("MSG: geometry_msgs/Vector3") == 1
    assert text.startswith("# This is a message to hold data from an IMU")


def test_damaged_chunk_of_a_finished_file_is_an_error_naming_the_file(tmp_path):
    out = tmp_path / "bag"
    write(out)
    path = out / "bag_0.mcap"
    data = bytearray(path.read_bytes())
    first = min(make_reader(io.BytesIO(bytes(data))).get_summary().chunk_indexes,
                key=lambda c: c.chunk_start_offset)
    start = first.chunk_start_offset + 80  # inside the compressed records
    data[start:start + 64] = b"\xff" * 64
    path.write_bytes(bytes(data))
    with pytest.raises(BagError, match=r"bag_0\.mcap: corrupt MCAP data"):
        read_bag(out)


def test_reads_only_the_topics_asked_for_and_lists_every_channel():
    buf = io.BytesIO()
    write(buf, n=10)
    buf.seek(0)
    assert {k: len(v) for k, v in read_bag(buf, topics=["/odom"]).items()} == {"/odom": 10}
    buf.seek(0)
    assert list(read_bag(buf)) == ["/joint_states", "/odom"]  # in registration order


def test_demo_bag_gives_the_summary_the_hand_written_reader_gave():
    """tests/data/demo_bag: `make demo`'s bag (spine policy, 10 s, lockstep) recorded before
    the reader moved onto the mcap library; demo_bag_summary.json is what the old reader
    and summarize() made of it. The numbers must not move by a bit."""
    import json
    from pathlib import Path

    from stoch2_analysis.summary import summarize
    from stoch2_analysis.trace import read_trace

    data = Path(__file__).parent / "data"
    expected = json.loads((data / "demo_bag_summary.json").read_text())
    got = json.loads(json.dumps(summarize(read_trace(data / "demo_bag"))))
    assert {k: got[k] for k in expected} == expected  # (metrics added since come on top)


def test_a_batch_taken_from_several_topics_is_written_in_arrival_order():
    buf = io.BytesIO()
    with BagWriter(buf) as writer:  # one take: each topic's queue in turn, arrivals interleaved
        writer.write_batch([(1_000, "/joint_states", joint_state(0)),
                            (3_000, "/joint_states", joint_state(1)),
                            (2_000, "/odom", odom(0)),
                            (3_000, "/odom", odom(1)),
                            (500, "/odom", odom(2))])
    buf.seek(0)
    reader = make_reader(buf)
    order = [(m.log_time, c.topic) for _, c, m in reader.iter_messages(log_time_order=False)]
    assert order == [(500, "/odom"), (1_000, "/joint_states"), (2_000, "/odom"),
                     (3_000, "/joint_states"), (3_000, "/odom")]  # equal times: taken order
    assert writer.counts() == {"/joint_states": 2, "/odom": 3}
