"""Foxglove-ready bags: /tf and /robot_description read back by an independent reader
(rosbags), feet from the transforms against the simulator's, the tree core by hand."""

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader

from stoch2_analysis import viz
from stoch2_analysis.bag_reader import read_raw
from stoch2_analysis.bag_writer import BagWriter
from stoch2_analysis.evaluate import EvalConfig
from stoch2_analysis.robot_tf import (
    UrdfJoint,
    joint_angles,
    link_transforms,
    parse_urdf,
    quat_multiply,
    rpy_to_quat,
)
from stoch2_policy import observation
from stoch2_policy.controllers import ScriptedBound, command
from stoch2_sim import interfaces as I
from stoch2_sim import robot as R
from stoch2_sim.description import urdf_path
from stoch2_sim.geometry import quat_to_matrix
from stoch2_sim.sim_node import imu_msg, joint_state_msg, odom_msg, stamp_msg
from stoch2_sim.simulator import Simulator

SECONDS = 10.0
BUILDERS = {"/joint_states": joint_state_msg, "/imu/data": imu_msg, "/odom": odom_msg}


@pytest.fixture(scope="module")
def bound(tmp_path_factory):
    """A 10 s scripted bound in the simulator, logged as a driver would, and its feet."""
    sim = Simulator(EvalConfig(seconds=SECONDS).sim_config(0))
    controller, state = ScriptedBound(), sim.state
    folder = tmp_path_factory.mktemp("viz")
    feet = {}
    with BagWriter(folder / "bag") as writer:
        for k in range(round(SECONDS / 0.01) + 1):
            if k:
                state = sim.step(command(controller, observation.from_state(state),
                                         state.time_s, "active").position)
            ns = I.time_to_stamp_ns(state.time_s)
            feet[ns] = sim.foot_positions_world()
            for topic, build in BUILDERS.items():
                writer.write(topic, serialize_message(build(state, stamp_msg(ns))), ns)
    sim.close()
    shutil.copytree(folder / "bag", folder / "original")
    assert viz.main([str(folder / "bag")]) == 0
    return {"bag": folder / "bag", "original": folder / "original", "feet": feet,
            "folder": folder}


def _read_with_rosbags(bag: Path) -> dict[str, list]:
    with AnyReader([bag]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        out = {topic: [] for topic in types}
        for connection, _, raw in reader.messages():
            out[connection.topic].append(reader.deserialize(raw, connection.msgtype))
    return {"types": types, **out}


def _pose_in(frame: str, tf: dict[str, tuple], root: str) -> tuple[np.ndarray, np.ndarray]:
    """Position and rotation matrix of `frame` in `root`, walking up the transforms."""
    position, rotation = np.zeros(3), np.eye(3)
    while frame != root:
        parent, t, q = tf[frame]
        matrix = quat_to_matrix(np.array(q))
        position, rotation = matrix @ position + np.array(t), matrix @ rotation
        frame = parent
    return position, rotation


def _transforms(msg) -> dict:
    """A TFMessage as {child: (parent, translation, rotation xyzw)}."""
    return {t.child_frame_id: (t.header.frame_id,
                               (t.transform.translation.x, t.transform.translation.y,
                                t.transform.translation.z),
                               (t.transform.rotation.x, t.transform.rotation.y,
                                t.transform.rotation.z, t.transform.rotation.w))
            for t in msg.transforms}


def test_rosbags_finds_tf_and_description_and_feet_match_the_simulator(bound):
    got = _read_with_rosbags(bound["bag"])
    assert got["types"]["/tf"] == "tf2_msgs/msg/TFMessage"
    assert got["types"]["/robot_description"] == "std_msgs/msg/String"
    assert [m.data for m in got["/robot_description"]] == [urdf_path().read_text()]
    assert len(got["/tf"]) == len(bound["feet"]) == len(got["/joint_states"])
    links = {joint.child for joint in parse_urdf(urdf_path().read_text())[1]}
    worst = 0.0
    for msg in got["/tf"]:
        tf = _transforms(msg)
        assert set(tf) == links | {"base_link", "imu_link", "spine_link"}
        stamp = I.join_stamp(msg.transforms[0].header.stamp.sec,
                             msg.transforms[0].header.stamp.nanosec)
        feet = np.array([_pose_in(f"{leg}_foot_link", tf, "odom")[0] for leg in R.LEGS])
        worst = max(worst, float(np.linalg.norm(feet - bound["feet"][stamp], axis=1).max()))
    assert worst < 1e-3, f"feet from /tf are {worst * 1e3:.3f} mm off the simulator's"


def test_other_topics_are_copied_byte_for_byte_and_a_second_run_replaces(bound):
    types, before = read_raw(bound["original"])
    assert viz.main([str(bound["bag"])]) == 0  # again: replaces /tf, /robot_description
    types_after, after = read_raw(bound["bag"])
    assert types_after == {**types, "/robot_description": "std_msgs/msg/String",
                           "/tf": "tf2_msgs/msg/TFMessage"}
    assert [m for m in after if m[1] not in viz.DERIVED] == before
    assert sum(m[1] == "/robot_description" for m in after) == 1
    assert sum(m[1] == "/tf" for m in after) == len(bound["feet"])


def test_imu_only_bag_stands_the_robot_on_its_lowest_foot(bound, tmp_path):
    _, messages = read_raw(bound["original"])
    with BagWriter(tmp_path / "hw") as writer:
        for log_time, topic, data in messages[:600]:
            if topic != "/odom":
                writer.write(topic, data, log_time)
    result = viz.add_visualisation(tmp_path / "hw", out=tmp_path / "hw_viz")
    assert result["base_from"] == "/imu/data" and result["tf"] == 200
    got = _read_with_rosbags(tmp_path / "hw_viz")
    imu = got["/imu/data"]
    for msg, imu_msg_ in zip(got["/tf"], imu, strict=True):
        tf = _transforms(msg)
        _, rotation = _pose_in("base_link", tf, "odom")
        q = imu_msg_.orientation
        assert np.allclose(rotation, quat_to_matrix(np.array([q.x, q.y, q.z, q.w])))
        lowest = min(_pose_in(f"{leg}_foot_link", tf, "odom")[0][2] for leg in R.LEGS)
        assert lowest == pytest.approx(R.FOOT_RADIUS_M, abs=1e-6)  # the URDF has 6 digits


def test_bag_without_joint_states_or_base_is_a_clear_error(tmp_path, capsys):
    with BagWriter(tmp_path / "b") as writer:
        writer.write("/clock", b"\x00\x01\x00\x00" + bytes(8), 1)
    assert viz.main([str(tmp_path / "b")]) == 2
    assert "no /joint_states messages" in capsys.readouterr().err


def test_tree_transforms_by_hand():
    urdf = """<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>
      <joint name="j2" type="fixed"><parent link="b"/><child link="c"/>
        <origin xyz="0 2 0" rpy="0 0 1.5707963267948966"/></joint></robot>"""
    root, joints = parse_urdf(urdf)
    assert root == "a" and [j.name for j in joints] == ["j1", "j2"]
    j1, j2 = link_transforms(joints, {"j1": np.array([math.pi / 2])})
    # j1: b sits at (1, 0, 0) in a, turned 90 deg about z: b's x axis is a's y axis
    assert np.allclose(j1.translation, [[1, 0, 0]])
    assert np.allclose(quat_to_matrix(j1.rotation[0]) @ [1, 0, 0], [0, 1, 0])
    # c's origin (0, 2, 0) in b is (1, 0, 0) + Rz(90)(0, 2, 0) = (-1, 0, 0) in a
    assert np.allclose(j1.translation[0] + quat_to_matrix(j1.rotation[0]) @ j2.translation[0],
                       [-1, 0, 0])
    # c turned a further 90 deg: c's x axis is a's -x axis
    c_in_a = quat_multiply(j1.rotation[0], j2.rotation[0])
    assert np.allclose(quat_to_matrix(c_in_a) @ [1, 0, 0], [-1, 0, 0])
    assert np.allclose(rpy_to_quat((math.pi, 0, 0)), [1, 0, 0, 0])


def test_tree_errors_name_the_joint():
    with pytest.raises(ValueError, match="joint j: type 'prismatic'"):
        parse_urdf('<robot><link name="a"/><link name="b"/><joint name="j" type="prismatic">'
                   '<parent link="a"/><child link="b"/></joint></robot>')
    with pytest.raises(ValueError, match="no angle for the movable joint j"):
        link_transforms([UrdfJoint("j", "revolute", "a", "b", (0, 0, 0), (0, 0, 0), (0, 0, 1))],
                        {"other": np.zeros(1)})
    with pytest.raises(ValueError, match=r"shape \(T, 10\)"):
        joint_angles(np.zeros(10))


def test_passive_joints_are_zero_at_the_zero_pose_and_close_the_loop():
    angles = joint_angles(np.zeros((1, R.NUM_MOTORS)))
    for leg in R.LEGS:  # the URDF's zero pose is the closed leg
        assert angles[f"{leg}_lower_hip_joint"][0] == pytest.approx(0.0, abs=1e-9)
        assert angles[f"{leg}_lower_knee_joint"][0] == pytest.approx(0.0, abs=1e-9)


def test_shipped_foxglove_layout_is_the_generated_one():
    shipped = json.loads((Path(__file__).parents[1] / viz.LAYOUT_FILE).read_text())
    assert shipped == viz.foxglove_layout()
    panels = shipped["configById"]
    assert panels["3D!robot"]["topics"]["/robot_description"]["visible"] is True
    paths = [p["value"] for p in panels["Plot!torques"]["paths"]]
    assert f"/joint_states.effort[{R.MOTOR_JOINTS.index('fl_knee_joint')}]" in paths


def test_transforms_worked_out_in_blocks_are_those_worked_out_at_once():
    rng = np.random.default_rng(0)
    n = 10
    states = viz.States(np.arange(n) * 10_000_000, rng.uniform(-0.2, 0.2, (n, R.NUM_MOTORS)),
                        np.arange(n) * 10_000_000, rng.normal(size=(n, 3)),
                        np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)))
    urdf = urdf_path().read_text()
    small, whole = viz.TransformBlocks(states, urdf, block=3), viz.TransformBlocks(states, urdf)
    for k in (0, 2, 3, 7, 9):
        (a, i), (b, j) = small(k), whole(k)
        assert [(t.parent, t.child) for t in a] == [(t.parent, t.child) for t in b]
        assert all(np.allclose(ta.rotation[i], tb.rotation[j])
                   and np.allclose(ta.translation[i], tb.translation[j])
                   for ta, tb in zip(a, b, strict=True))


def test_nearest_pose_by_hand():
    source = np.array([20, 0, 10])  # out of order on purpose
    idx, close = viz.nearest(source, np.array([4, 6, 100]), max_gap_ns=5)
    assert idx.tolist() == [1, 2, 0]  # 4 -> 0, 6 -> 10, 100 -> 20
    assert close.tolist() == [True, True, False]  # 100 is 80 ns from the nearest
