"""A recorded bag as a Trace, so the same metrics run on bags and on in-process runs.

    python -m stoch2_analysis.bag runs/latest/bag
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from stoch2_analysis.recorder import BagError, read_bag
from stoch2_analysis.summary import summarize
from stoch2_analysis.trace import Trace
from stoch2_sim import interfaces as I
from stoch2_sim import robot as R


def _stamp(msg) -> int:
    return I.join_stamp(msg.header.stamp.sec, msg.header.stamp.nanosec)


def _by_stamp(items: list) -> dict[int, object]:
    return {_stamp(msg): msg for _, msg in items}


def _joint_arrays(msgs: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    names = list(msgs[0].name)
    idx = [names.index(n) for n in R.MOTOR_JOINTS]
    return tuple(np.array([np.asarray(getattr(m, f), dtype=float)[idx] for m in msgs])
                 for f in ("position", "velocity", "effort"))


def _xyz(v) -> list[float]:
    return [v.x, v.y, v.z]


def _quat(q) -> list[float]:
    return [q.x, q.y, q.z, q.w]


def _aligned(topic_items: list | None, stamps: list[int], convert) -> np.ndarray | None:
    """Samples of a topic at the joint-state stamps; None when any is missing."""
    if not topic_items:
        return None
    by_stamp = _by_stamp(topic_items)
    if any(s not in by_stamp for s in stamps):
        return None
    return np.array([convert(by_stamp[s]) for s in stamps])


def _common_stamps(topics: dict[str, list], joints: list) -> list[int]:
    """Joint-state stamps that every other state topic present in the bag also has.

    A bag cut short (killed recorder) loses each topic's tail at a different message;
    the trace keeps the stretch all of them cover.
    """
    stamps = [s for s, _ in joints]
    for topic in (I.IMU.name, I.ODOM.name):
        if topics.get(topic):
            have = set(_by_stamp(topics[topic]))
            stamps = [s for s in stamps if s in have]
    return stamps


def trace_from_messages(topics: dict[str, list]) -> Trace:
    """read_bag output -> Trace on the /joint_states stamps (one sample per state)."""
    joints = sorted(_by_stamp(topics.get(I.JOINT_STATES.name, [])).items())
    if not joints:
        raise BagError(f"bag has no {I.JOINT_STATES.name} messages")
    stamps = _common_stamps(topics, joints)
    keep = set(stamps)
    joints = [(s, m) for s, m in joints if s in keep]
    position, velocity, effort = _joint_arrays([m for _, m in joints])
    orientation = _aligned(topics.get(I.IMU.name), stamps, lambda m: _quat(m.orientation))
    odom = topics.get(I.ODOM.name)
    base_position = _aligned(odom, stamps, lambda m: _xyz(m.pose.pose.position))
    base_velocity = _aligned(odom, stamps, lambda m: _xyz(m.twist.twist.linear))
    fell = bool(orientation is not None and base_position is not None and any(
        R.is_fallen(o, p[2]) for o, p in zip(orientation, base_position, strict=True)))
    return Trace(time_s=np.array(stamps) * 1e-9, position=position, velocity=velocity,
                 effort=effort, orientation=orientation, base_position=base_position,
                 base_velocity=base_velocity, settings={"source": "bag"}, fell=fell)


def read_trace(path) -> Trace:
    """A bag directory or MCAP file -> Trace."""
    return trace_from_messages(read_bag(path))


def main(argv: list[str] | None = None) -> int:
    """CLI: print the metrics of a bag as JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bag")
    args = ap.parse_args(argv)
    try:
        trace = read_trace(args.bag)
    except (BagError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(summarize(trace), indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
