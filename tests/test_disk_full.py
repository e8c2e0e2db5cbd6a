"""A bag write that fails (file-size limit, removed folder): one clear error, a readable bag,
and a graph that keeps running. Real processes: the limit applies to the recorder only."""

import resource
import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from stoch2_analysis import bringup
from stoch2_analysis.bag_reader import TruncatedBagWarning, read_bag
from stoch2_analysis.bag_writer import BagWriteError, BagWriter
from stoch2_analysis.evaluate import EvalConfig
from stoch2_sim import interfaces as I
from stoch2_sim import robot as R

LIMIT_BYTES = 48 * 1024  # RLIMIT_FSIZE of the writing process


def _limit_file_size():
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT_BYTES, LIMIT_BYTES))


def _joint_state(k: int) -> bytes:
    msg = JointState(name=list(R.MOTOR_JOINTS), position=[0.001 * k] * 10,
                     velocity=[float(k % 7)] * 10, effort=[0.5] * 10)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 10_000_000, 1_000_000_000)
    return serialize_message(msg)


WRITER_SCRIPT = textwrap.dedent("""
    import signal, sys
    from stoch2_analysis.bag_writer import BagWriter, BagWriteError
    from tests.test_disk_full import _joint_state
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    writer = BagWriter(sys.argv[1], chunk_size=4096, compression="lz4")
    try:
        for k in range(100_000):
            writer.write("/joint_states", _joint_state(k), k)
            if k % 50 == 0:
                writer.flush()
    except BagWriteError as exc:
        print("ERROR", exc)
        writer.write("/joint_states", _joint_state(0), 0)  # dropped, no second error
        writer.finish()
        print("DROPPED", writer.dropped, "KEPT", writer.kept()["/joint_states"])
""")


def test_file_size_limit_closes_a_readable_bag_with_one_error(tmp_path):
    out = tmp_path / "bag"
    run = subprocess.run([sys.executable, "-c", WRITER_SCRIPT, str(out)], capture_output=True,
                         text=True, timeout=120, preexec_fn=_limit_file_size,
                         cwd=Path(__file__).parents[1])
    assert run.returncode == 0, run.stderr
    error = [line for line in run.stdout.splitlines() if line.startswith("ERROR")]
    assert len(error) == 1 and str(out) in error[0] and "File too large (EFBIG)" in error[0]
    kept = int(run.stdout.split("KEPT")[1])
    assert "DROPPED 1" in run.stdout and kept > 100
    assert (out / "bag_0.mcap").stat().st_size <= LIMIT_BYTES
    with pytest.warns(TruncatedBagWarning, match="every written chunk is complete"):
        messages = read_bag(out)["/joint_states"]
    assert len(messages) == kept  # everything before the failure, in order
    assert [m.header.stamp.nanosec for _, m in messages[:3]] == [0, 10_000_000, 20_000_000]
    info = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == kept and "EFBIG" in info["custom_data"]["stoch2_write_error"]


def test_removed_folder_is_one_clear_error(tmp_path):
    out = tmp_path / "bag"
    writer = BagWriter(out)
    writer.write("/joint_states", _joint_state(0), 0)
    writer.flush()
    shutil.rmtree(out)
    writer.write("/joint_states", _joint_state(1), 1)
    with pytest.raises(BagWriteError, match=rf"bag {out}: writing bag_0.mcap failed: .*deleted"):
        writer.flush()
    writer.flush()  # no second error
    writer.finish()
    assert writer.error is not None and not out.exists()


def _graph_params(path, seconds: float) -> str:
    settings = I.SimNodeSettings(mode="lockstep", duration_s=seconds, watchdog_timeout_s=30.0,
                                 wait_subscribers=2, wait_all_topics=True)
    params = {
        "sim_node": {"ros__parameters": I.to_parameters(EvalConfig().sim_config(0), settings)},
        "policy_node": {"ros__parameters": {"controller": "scripted", "spine_mode": "active",
                                            "wait_command_readers": 2}},
        "recorder_node": {"ros__parameters": {"topics": [t.name for t in I.TOPICS],
                                              "flush_period_s": 0.05}},
    }
    path.write_text(yaml.safe_dump(params))
    return str(path)


def test_recorder_hitting_a_file_size_limit_leaves_the_graph_running(tmp_path):
    seconds = 6.0
    config = bringup.BringupConfig(config=_graph_params(tmp_path / "g.yaml", seconds),
                                   out=str(tmp_path / "bag"), duration_s=seconds)
    env, procs, logs = bringup.child_env(), {}, {}
    for name, module in bringup.NODES:
        logs[name] = open(tmp_path / f"{name}.log", "w")  # noqa: SIM115
        procs[name] = subprocess.Popen(
            bringup.node_command(module, config), env=env, stdout=logs[name],
            stderr=subprocess.STDOUT, start_new_session=True,
            preexec_fn=_limit_file_size if name == "recorder" else None)
    try:
        sim_code = procs["sim"].wait(timeout=120)  # runs its whole duration
        time.sleep(0.3)
        recorder_alive = procs["recorder"].poll() is None
    finally:
        codes = {n: bringup._stop(n, p, 5.0) for n, p in procs.items()}
        for f in logs.values():
            f.close()
    text = {n: (tmp_path / f"{n}.log").read_text() for n in procs}
    assert sim_code == 0 and f"{round(seconds / 0.01)} steps" in text["sim"], text["sim"]
    assert codes["policy"] == 0 and recorder_alive, text
    errors = [line for line in text["recorder"].splitlines() if "failed:" in line]
    assert len(errors) == 1, text["recorder"]
    assert str(tmp_path / "bag") in errors[0] and "File too large" in errors[0]
    assert codes["recorder"] == 1 and "not recorded after the failure" in text["recorder"]
    with pytest.warns(TruncatedBagWarning):
        topics = read_bag(tmp_path / "bag")
    assert 0 < len(topics.get("/joint_states", [])) < round(seconds / 0.01), sorted(topics)
