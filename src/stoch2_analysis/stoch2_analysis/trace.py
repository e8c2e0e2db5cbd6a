"""A run's time series, the common input of every metric: from the simulator or a bag.

    python -m stoch2_analysis.trace runs/latest/bag   # the bag's metrics as JSON
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field

import numpy as np

from stoch2_analysis.bag_reader import BagError, read_bag
from stoch2_sim import interfaces as I
from stoch2_sim import robot as R

TRACE_TOPICS = (I.JOINT_STATES.name, I.IMU.name, I.ODOM.name)
"""The topics a Trace is made of (the others in a bag are not decoded for it)."""


@dataclass
class Trace:
    """Control-rate samples of one run; joint arrays follow robot.MOTOR_JOINTS.

    Any field can be None when its source (a topic) is missing.
    """

    time_s: np.ndarray  # (T,)
    position: np.ndarray | None = None  # (T, 10) [rad]
    velocity: np.ndarray | None = None  # (T, 10) [rad/s]
    effort: np.ndarray | None = None  # (T, 10) [N m]
    orientation: np.ndarray | None = None  # (T, 4) (x, y, z, w)
    base_position: np.ndarray | None = None  # (T, 3) [m] world (odom)
    base_velocity: np.ndarray | None = None  # (T, 3) [m/s] body frame
    foot_contacts: np.ndarray | None = None  # (T, 4) bool, robot.LEGS order
    settings: dict = field(default_factory=dict)
    fell: bool = False


class TraceRecorder:
    """Collects simulator states into a Trace."""

    def __init__(self):
        self._rows: dict[str, list] = {k: [] for k in (
            "time_s", "position", "velocity", "effort", "orientation", "base_position",
            "base_velocity", "foot_contacts")}

    def add(self, state) -> None:
        """Append one SimState."""
        r = self._rows
        r["time_s"].append(state.time_s)
        r["position"].append(state.position)
        r["velocity"].append(state.velocity)
        r["effort"].append(state.effort)
        r["orientation"].append(state.imu_orientation)
        r["base_position"].append(state.base_position)
        r["base_velocity"].append(state.base_linear_velocity)
        r["foot_contacts"].append(state.foot_contacts)

    def trace(self, settings: dict | None = None, fell: bool = False) -> Trace:
        """The samples so far as arrays."""
        arrays = {k: np.asarray(v) for k, v in self._rows.items()}
        return Trace(**arrays, settings=dict(settings or {}), fell=fell)


# --- from a bag ---------------------------------------------------------------------
def _stamp(msg) -> int:
    return I.join_stamp(msg.header.stamp.sec, msg.header.stamp.nanosec)


def _by_stamp(items: list) -> dict[int, object]:
    return {_stamp(msg): msg for _, msg in items}


def _joint_arrays(msgs: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    names = list(msgs[0].name)
    idx = [names.index(n) for n in R.MOTOR_JOINTS]
    return tuple(np.array([getattr(m, f) for m in msgs], dtype=float)[:, idx]
                 for f in ("position", "velocity", "effort"))


def _xyz(v) -> list[float]:
    return [v.x, v.y, v.z]


def _quat(q) -> list[float]:
    return [q.x, q.y, q.z, q.w]


def _aligned(by_stamp: dict[int, object] | None, stamps: list[int],
             convert) -> np.ndarray | None:
    """Samples of a topic at the joint-state stamps; None when any is missing."""
    if not by_stamp or any(s not in by_stamp for s in stamps):
        return None
    return np.array([convert(by_stamp[s]) for s in stamps])


def _common_stamps(others: list[dict[int, object]], joints: list) -> list[int]:
    """Joint-state stamps that every other state topic present in the bag also has.

    A bag cut short (killed recorder) loses each topic's tail at a different message;
    the trace keeps the stretch all of them cover.
    """
    stamps = [s for s, _ in joints]
    for by_stamp in others:
        if by_stamp:
            stamps = [s for s in stamps if s in by_stamp]
    return stamps


def trace_from_messages(topics: dict[str, list]) -> Trace:
    """read_bag output -> Trace on the /joint_states stamps (one sample per state)."""
    joints = sorted(_by_stamp(topics.get(I.JOINT_STATES.name, [])).items())
    if not joints:
        raise BagError(f"bag has no {I.JOINT_STATES.name} messages")
    imu, odom = (_by_stamp(topics.get(t) or []) for t in (I.IMU.name, I.ODOM.name))
    stamps = _common_stamps([imu, odom], joints)
    keep = set(stamps)
    joints = [(s, m) for s, m in joints if s in keep]
    position, velocity, effort = _joint_arrays([m for _, m in joints])
    orientation = _aligned(imu, stamps, lambda m: _quat(m.orientation))
    base_position = _aligned(odom, stamps, lambda m: _xyz(m.pose.pose.position))
    base_velocity = _aligned(odom, stamps, lambda m: _xyz(m.twist.twist.linear))
    fell = bool(orientation is not None and base_position is not None and any(
        R.is_fallen(o, p[2]) for o, p in zip(orientation, base_position, strict=True)))
    return Trace(time_s=np.array(stamps) * 1e-9, position=position, velocity=velocity,
                 effort=effort, orientation=orientation, base_position=base_position,
                 base_velocity=base_velocity, settings={"source": "bag"}, fell=fell)


def read_trace(path) -> Trace:
    """A bag directory or MCAP file -> Trace (reads only the state topics)."""
    return trace_from_messages(read_bag(path, topics=TRACE_TOPICS))


def main(argv: list[str] | None = None) -> int:
    """CLI: print the metrics of a bag as JSON."""
    from stoch2_analysis.summary import summarize  # summary imports this module

    ap = argparse.ArgumentParser(description="Print the metrics of a bag as JSON.")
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
