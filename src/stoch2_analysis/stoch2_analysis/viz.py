"""Foxglove-ready bags: /tf and /robot_description derived from joint states and odometry.

    python -m stoch2_analysis.viz runs/latest/bag               # adds them in place
    python -m stoch2_analysis.viz BAG --out runs/latest/viz_bag  # or into a copy
    python -m stoch2_analysis.viz --layout config/foxglove_layout.json  # writes the layout

Foxglove's 3D panel draws a robot from /robot_description (std_msgs/msg/String, the URDF)
and /tf (tf2_msgs/msg/TFMessage). A driver logs /joint_states with /odom, or only /imu/data
on hardware; for every /joint_states message this adds one TFMessage with odom -> base_link
(the odometry pose, or without odometry the IMU attitude with the lowest foot on the
ground), base_link -> the URDF root and imu_link, and every joint of the URDF tree, the
passive five-bar joints closed by the forward kinematics (robot_tf). The other topics are
copied byte for byte into a finished, indexed MCAP file; run again, it replaces what it
added. It runs after recording rather than in the recorder, which stays a listener that
writes bytes as they come, and works the same on any bag, hardware logs included.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import warnings
from array import array
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from stoch2_analysis.bag_reader import BagError, Decoders, McapFile, bag_files
from stoch2_analysis.bag_writer import BagWriter, message_definition
from stoch2_analysis.robot_tf import Transforms, joint_angles, link_transforms, parse_urdf
from stoch2_policy.kinematics import feet_in_base_frame
from stoch2_sim import interfaces as I
from stoch2_sim import robot as R
from stoch2_sim.description import urdf_path
from stoch2_sim.geometry import quat_to_matrix

TF_TOPIC, TF_TYPE = "/tf", "tf2_msgs/msg/TFMessage"
DESCRIPTION_TOPIC, DESCRIPTION_TYPE = "/robot_description", "std_msgs/msg/String"
DERIVED = (TF_TOPIC, DESCRIPTION_TOPIC)
KNOWN_DEFINITIONS = {TF_TYPE: "geometry_msgs/TransformStamped[] transforms\n"}
"""tf2_msgs/msg/TFMessage.msg: tf2_msgs has no Python wheel, so its one line is here."""
TF_QOS = I.QosSpec()  # reliable, volatile, depth 100, as a tf broadcaster offers
DESCRIPTION_QOS = I.QosSpec(depth=1, durability="transient_local")  # latched
MAX_POSE_GAP_NS = 50_000_000  # [ns] a joint state takes the base pose nearest in stamp
LAYOUT_FILE = Path("config/foxglove_layout.json")
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


@dataclass
class States:
    """What the tf is made of, from one MCAP file, in its message order."""

    joint_stamps: np.ndarray  # (T,) [ns] header stamps of /joint_states
    position: np.ndarray  # (T, 10) [rad] robot.MOTOR_JOINTS order
    pose_stamps: np.ndarray  # (N,) [ns] of /odom, or of /imu/data without odometry
    pose_position: np.ndarray | None  # (N, 3) [m] odom -> base_link; None: IMU only
    pose_orientation: np.ndarray  # (N, 4) (x, y, z, w)


def _stamp(msg) -> int:
    return I.join_stamp(msg.header.stamp.sec, msg.header.stamp.nanosec)


def _motor_order(names: tuple[str, ...], where: str) -> list[int]:
    missing = [n for n in R.MOTOR_JOINTS if n not in names]
    if missing:
        raise BagError(f"{where}: /joint_states lacks the joints {missing}")
    return [names.index(n) for n in R.MOTOR_JOINTS]


def read_states(mcap_file: McapFile) -> States:
    """/joint_states positions and the base poses (/odom, else /imu/data) of one file."""
    topics = (I.JOINT_STATES.name, I.ODOM.name, I.IMU.name)
    stamps = {t: array("q") for t in topics}  # compact: 8 bytes a value, for long bags
    values = {t: array("d") for t in topics}
    decoders, order = Decoders(), {}
    for channel, message in mcap_file.messages(topics):
        msg = decoders.for_channel(mcap_file, channel)(message.data)
        stamps[channel.topic].append(_stamp(msg))
        if channel.topic == I.JOINT_STATES.name:
            names = tuple(msg.name)
            if names not in order:
                order[names] = _motor_order(names, mcap_file.name)
            values[channel.topic].extend(np.asarray(msg.position, float)[order[names]])
        elif channel.topic == I.ODOM.name:
            p, q = msg.pose.pose.position, msg.pose.pose.orientation
            values[channel.topic].extend((p.x, p.y, p.z, q.x, q.y, q.z, q.w))
        else:
            q = msg.orientation
            values[channel.topic].extend((q.x, q.y, q.z, q.w))
    if not stamps[I.JOINT_STATES.name]:
        raise BagError(f"{mcap_file.name}: no {I.JOINT_STATES.name} messages")
    pose_topic = I.ODOM.name if stamps[I.ODOM.name] else I.IMU.name
    if not stamps[pose_topic]:
        raise BagError(f"{mcap_file.name}: neither {I.ODOM.name} nor {I.IMU.name}: "
                       "the base cannot be placed")
    poses = np.frombuffer(values[pose_topic]).reshape(len(stamps[pose_topic]), -1)
    odom = pose_topic == I.ODOM.name
    return States(np.frombuffer(stamps[I.JOINT_STATES.name], dtype=np.int64),
                  np.frombuffer(values[I.JOINT_STATES.name]).reshape(-1, R.NUM_MOTORS),
                  np.frombuffer(stamps[pose_topic], dtype=np.int64),
                  poses[:, :3] if odom else None, poses[:, 3:] if odom else poses)


def nearest(source_stamps: np.ndarray, stamps: np.ndarray,
            max_gap_ns: int = MAX_POSE_GAP_NS) -> tuple[np.ndarray, np.ndarray]:
    """Index of the source sample nearest in stamp to each stamp, and whether it is close."""
    order = np.argsort(source_stamps, kind="stable")
    sorted_stamps = source_stamps[order]
    right = np.clip(np.searchsorted(sorted_stamps, stamps), 0, len(order) - 1)
    left = np.clip(right - 1, 0, len(order) - 1)
    pick = np.where(np.abs(sorted_stamps[left] - stamps) <= np.abs(sorted_stamps[right]
                                                                    - stamps), left, right)
    return order[pick], np.abs(sorted_stamps[pick] - stamps) <= max_gap_ns


def base_pose(states: States) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """odom -> base_link translation (T, 3), rotation (T, 4) and which joint states have one.

    Without odometry the base sits above the origin with the IMU attitude, at the height
    that puts its lowest foot on the ground.
    """
    idx, close = nearest(states.pose_stamps, states.joint_stamps)
    rotation = states.pose_orientation[idx]
    if states.pose_position is not None:
        return states.pose_position[idx], rotation, close
    feet = np.einsum("tij,tkj->tki", quat_to_matrix(rotation),
                     feet_in_base_frame(states.position))
    height = R.FOOT_RADIUS_M - feet[..., 2].min(axis=1)
    translation = np.stack([np.zeros_like(height), np.zeros_like(height), height], axis=1)
    return translation, rotation, close


def robot_transforms(position: np.ndarray, translation: np.ndarray, rotation: np.ndarray,
                     urdf: str) -> list[Transforms]:
    """Every transform of the tree for T samples: odom -> base_link -> URDF root -> links."""
    root, joints = parse_urdf(urdf)
    zeros, identity = np.zeros((len(position), 3)), np.tile(IDENTITY, (len(position), 1))
    out = [Transforms(I.ODOM_FRAME, I.BASE_FRAME, translation, rotation),
           Transforms(I.BASE_FRAME, I.IMU_FRAME, zeros, identity)]
    if root != I.BASE_FRAME:
        out.append(Transforms(I.BASE_FRAME, root, zeros, identity))
    return out + link_transforms(joints, joint_angles(position))


class TransformBlocks:
    """The transforms of joint state k, worked out a block of samples at a time (long bags)."""

    def __init__(self, states: States, urdf: str, block: int = 4096):
        self.states, self.urdf, self.block = states, urdf, block
        self.translation, self.rotation, self.has_pose = base_pose(states)
        self._start, self._transforms = -1, []

    def __call__(self, k: int) -> tuple[list[Transforms], int]:
        """(transforms of k's block, k's row in them)."""
        start = k - k % self.block
        if start != self._start:
            rows = slice(start, start + self.block)
            self._start = start
            self._transforms = robot_transforms(self.states.position[rows],
                                                self.translation[rows], self.rotation[rows],
                                                self.urdf)
        return self._transforms, k - start


class Encoder:
    """CDR bytes of TFMessage and String, with rosbags, from the definitions in the bag."""

    def __init__(self):
        self.definitions = {t: message_definition(t, KNOWN_DEFINITIONS)
                            for t in (TF_TYPE, DESCRIPTION_TYPE)}
        self.store = get_typestore(Stores.EMPTY)
        for name, text in self.definitions.items():
            self.store.register(get_types_from_msg(text, name))
        self.types = self.store.types

    def description(self, urdf: str) -> bytes:
        """std_msgs/msg/String holding the URDF."""
        return bytes(self.store.serialize_cdr(self.types[DESCRIPTION_TYPE](data=urdf),
                                              DESCRIPTION_TYPE))

    def tf(self, transforms: list[Transforms], k: int, stamp_ns: int) -> bytes:
        """TFMessage of sample k, every transform stamped stamp_ns."""
        t = self.types
        sec, nanosec = I.split_stamp(stamp_ns)
        items = [t["geometry_msgs/msg/TransformStamped"](
            header=t["std_msgs/msg/Header"](
                stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
                frame_id=tr.parent),
            child_frame_id=tr.child,
            transform=t["geometry_msgs/msg/Transform"](
                translation=t["geometry_msgs/msg/Vector3"](*map(float, tr.translation[k])),
                rotation=t["geometry_msgs/msg/Quaternion"](*map(float, tr.rotation[k]))))
            for tr in transforms]
        return bytes(self.store.serialize_cdr(t[TF_TYPE](transforms=items), TF_TYPE))


def _copy(src: McapFile, writer: BagWriter, blocks: TransformBlocks, urdf: str) -> int:
    """Every message of src but the derived topics, with a TFMessage after each joint state."""
    encoder = Encoder()
    writer.add_topic(DESCRIPTION_TOPIC, DESCRIPTION_TYPE, DESCRIPTION_QOS,
                     encoder.definitions[DESCRIPTION_TYPE])
    writer.add_topic(TF_TOPIC, TF_TYPE, TF_QOS, encoder.definitions[TF_TYPE])
    k = written = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a cut file warned when its states were read
        for channel, message in src.messages():
            if channel.topic in DERIVED:
                continue
            if written == 0:
                writer.write(DESCRIPTION_TOPIC, encoder.description(urdf), message.log_time)
            if channel.topic not in writer.topics:
                schema = src.schemas[channel.schema_id]
                writer.add_channel(channel.topic, schema.name, schema.data.decode(),
                                   channel.metadata.get("offered_qos_profiles", ""))
            writer.write(channel.topic, message.data, message.log_time, message.publish_time)
            written += 1
            if channel.topic == I.JOINT_STATES.name:
                if blocks.has_pose[k]:
                    stamp = int(blocks.states.joint_stamps[k])
                    writer.write(TF_TOPIC, encoder.tf(*blocks(k), stamp), message.log_time)
                k += 1
    return written


def add_visualisation(bag: Path, out: Path | None = None, urdf: str | None = None) -> dict:
    """Rewrite a bag (or write `out`) with /tf and /robot_description; what it wrote."""
    files = bag_files(bag)
    if len(files) != 1:
        raise BagError(f"{bag}: viz handles one MCAP file per bag, this one has {len(files)}")
    urdf = urdf if urdf is not None else urdf_path().read_text()
    src = McapFile(files[0])
    try:
        states = read_states(src)
        blocks = TransformBlocks(states, urdf)
        target = _target(Path(bag), files[0], out)
        writer = BagWriter(target["writer_out"], file_name=target["file_name"])
        with writer:
            copied = _copy(src, writer, blocks, urdf)
    finally:
        src.close()
    _move_into_place(target)
    if out is not None and Path(bag).is_dir():
        for extra in Path(bag).iterdir():  # the run's settings file and the like
            if extra.is_file() and extra.suffix != ".mcap" and extra.name != "metadata.yaml":
                shutil.copy(extra, Path(out) / extra.name)
    return {"bag": str(out or bag), "copied": copied, "tf": writer.counts()[TF_TOPIC],
            "joint_states": len(states.joint_stamps),
            "base_from": I.ODOM.name if states.pose_position is not None else I.IMU.name,
            "frames": len(blocks(0)[0])}


def _target(bag: Path, mcap: Path, out: Path | None) -> dict:
    """Where the writer goes: `out`, or a folder beside the bag that replaces it after."""
    if out is not None:
        return {"writer_out": out, "file_name": f"{out.name}_0.mcap", "replace": None}
    tmp = bag.parent / f".{bag.name}.viz-tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    return {"writer_out": tmp, "file_name": mcap.name,
            "replace": (tmp, mcap, bag if bag.is_dir() else None)}


def _move_into_place(target: dict) -> None:
    if target["replace"] is None:
        return
    tmp, mcap, folder = target["replace"]
    os.replace(tmp / mcap.name, mcap)
    if folder is not None:
        os.replace(tmp / "metadata.yaml", folder / "metadata.yaml")
    shutil.rmtree(tmp)


def _plot(title: str, paths: list[tuple[str, str]]) -> dict:
    """A Foxglove Plot panel of message paths (label, path) against the log time."""
    return {"paths": [{"value": path, "enabled": True, "timestampMethod": "receiveTime",
                       "label": label} for label, path in paths],
            "showXAxisLabels": True, "showYAxisLabels": True, "showLegend": True,
            "legendDisplay": "floating", "showPlotValuesInLegend": False, "isSynced": True,
            "xAxisVal": "timestamp", "sidebarDimension": 240, "foxglovePanelTitle": title}


def _joint_paths(field: str, names: tuple[str, ...]) -> list[tuple[str, str]]:
    return [(n.removesuffix("_joint"), f"{I.JOINT_STATES.name}.{field}[{R.MOTOR_JOINTS.index(n)}]")
            for n in names]


def foxglove_layout() -> dict:
    """The shipped Foxglove layout: the robot in 3D, joint angles and torques, speed."""
    shown = ("fl_hip_joint", "fl_knee_joint", "bl_hip_joint", "bl_knee_joint",
             "front_spine_joint", "back_spine_joint")
    three_d = {
        "cameraState": {"distance": 1.4, "perspective": True, "phi": 65, "thetaOffset": 30,
                        "target": [0, 0, 0], "targetOffset": [0, 0, 0],
                        "targetOrientation": [0, 0, 0, 1], "fovy": 45, "near": 0.01,
                        "far": 500},
        "followMode": "follow-position", "followTf": I.BASE_FRAME,
        "scene": {"transforms": {"showLabel": False, "axisScale": 0.3}},
        "transforms": {}, "topics": {DESCRIPTION_TOPIC: {"visible": True},
                                     TF_TOPIC: {"visible": True}},
        "layers": {"grid": {"layerId": "foxglove.Grid", "instanceId": "grid", "visible": True,
                            "frameLocked": False, "label": "Ground (odom)",
                            "frameId": I.ODOM_FRAME, "size": 20, "divisions": 80,
                            "lineWidth": 1, "color": "#248eff", "position": [0, 0, 0],
                            "rotation": [0, 0, 0], "order": 1}},
        "foxglovePanelTitle": "Stoch 2 (URDF from /robot_description, poses from /tf)"}
    config = {
        "3D!robot": three_d,
        "Plot!angles": _plot("Joint angles [rad]", _joint_paths("position", shown)),
        "Plot!torques": _plot("Joint torques [N m]", _joint_paths("effort", shown)),
        "Plot!speed": _plot("Forward speed [m/s] and base height [m]", [
            ("forward speed", f"{I.ODOM.name}.twist.twist.linear.x"),
            ("base height", f"{I.ODOM.name}.pose.pose.position.z")]),
    }
    layout = {"first": "3D!robot", "second": {
        "first": "Plot!angles", "second": {"first": "Plot!torques", "second": "Plot!speed",
                                           "direction": "column"},
        "direction": "column", "splitPercentage": 34}, "direction": "row",
        "splitPercentage": 55}
    return {"configById": config, "globalVariables": {}, "userNodes": {},
            "playbackConfig": {"speed": 1, "messageOrder": "receiveTime"}, "layout": layout}


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bag", nargs="?", type=Path, help="bag directory or MCAP file")
    ap.add_argument("--out", type=Path, help="write a copy here instead of in place")
    ap.add_argument("--urdf", type=Path, help="robot description (default: stoch2's)")
    ap.add_argument("--layout", type=Path, help="write the Foxglove layout JSON here")
    a = ap.parse_args(argv)
    if a.layout is not None:
        a.layout.write_text(json.dumps(foxglove_layout(), indent=2) + "\n")
        print(f"wrote {a.layout}")
    if a.bag is None:
        return 0 if a.layout is not None else ap.error("give a bag or --layout")
    try:
        result = add_visualisation(a.bag, a.out, a.urdf.read_text() if a.urdf else None)
    except (BagError, OSError) as exc:
        print(f"viz: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
