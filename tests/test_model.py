"""The robot model: joints, limits, masses, and errors for a bad URDF."""

import numpy as np
import pytest

from stoch2_sim import robot as R
from stoch2_sim.description import repo_urdf_path, urdf_text
from stoch2_sim.simulator import SimConfig, Simulator


@pytest.fixture(scope="module")
def sim():
    s = Simulator()
    yield s
    s.close()


def test_committed_urdf_is_generated_from_robot_constants():
    assert repo_urdf_path().read_text() == urdf_text()


def test_exactly_ten_actuated_joints_with_the_papers_limits(sim):
    p = sim.p
    revolute = {}
    for j in range(p.getNumJoints(sim.body)):
        info = p.getJointInfo(sim.body, j)
        if info[2] == p.JOINT_REVOLUTE and info[10] > 0:  # max effort > 0: a motor
            revolute[info[1].decode()] = (info[8], info[9])
    assert set(revolute) == set(R.MOTOR_JOINTS)
    for name, (lo, hi) in revolute.items():
        limit = {"hip": 0.78, "knee": 1.22, "spine": 0.26}[name.split("_")[1]]
        assert lo == pytest.approx(-limit) and hi == pytest.approx(limit), name


def test_masses_sum_to_the_facts_total(sim):
    assert sim.total_mass_kg() == pytest.approx(5.0, abs=0.05)
    assert sim.total_mass_kg() == pytest.approx(R.TOTAL_MASS_KG)


def test_spine_is_102_mm():
    assert R.SPINE_LENGTH_M == pytest.approx(0.102)


def test_missing_urdf_names_the_path(tmp_path):
    missing = tmp_path / "nope.urdf"
    with pytest.raises(FileNotFoundError, match="nope.urdf"):
        Simulator(SimConfig(urdf=str(missing)))


def test_malformed_urdf_names_the_path(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ValueError, match="bad.urdf"):
        Simulator(SimConfig(urdf=str(bad)))


def test_one_quaternion_rpy_matches_the_batched_one():
    from stoch2_sim.geometry import quat_to_rpy, rpy_of

    q = np.random.default_rng(0).normal(size=(50, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    batched = quat_to_rpy(q)
    for i in range(50):
        assert np.allclose(rpy_of(q[i]), batched[i], atol=1e-12)
