"""The policy node's reading of /joint_states: bad messages are named, never a crash."""

import pytest
from sensor_msgs.msg import JointState

from stoch2_policy.policy_node import _ordered
from stoch2_sim import robot as R


def _msg(names, n=None):
    n = len(names) if n is None else n
    return JointState(name=list(names), position=[0.1] * n, velocity=[0.2] * n,
                      effort=[0.3] * n)


def test_reordered_joints_come_back_in_motor_order():
    names = list(reversed(R.MOTOR_JOINTS))
    msg = _msg(names)
    msg.position = [float(i) for i in range(len(names))]
    position, _, _ = _ordered(msg)
    assert list(position) == [float(names.index(n)) for n in R.MOTOR_JOINTS]


@pytest.mark.parametrize(("names", "n", "match"), [
    (list(reversed(R.MOTOR_JOINTS)), 4, "position has 4 values for 10 names"),
    (list(R.MOTOR_JOINTS), 9, "position has 9 values for 10 names"),
    (list(R.MOTOR_JOINTS[:-1]) + ["tail_joint"], None, "lacks joint 'back_spine_joint'"),
])
def test_short_arrays_and_unknown_joints_are_named(names, n, match):
    with pytest.raises(ValueError, match=match):
        _ordered(_msg(names, n))
