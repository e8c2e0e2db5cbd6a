"""Five-bar kinematics against hand-known points, round trips, clamps, and the simulator."""

import numpy as np
import pytest

from stoch2_policy import kinematics as K
from stoch2_policy.action import joint_targets
from stoch2_sim import robot as R
from stoch2_sim.simulator import SimConfig, Simulator


def _grid(n=50):
    r, a = np.meshgrid(np.linspace(*R.FOOT_R_RANGE_M, n), np.linspace(*R.FOOT_ALPHA_RANGE_RAD, n))
    return r, a


def test_motor_zero_puts_the_foot_where_the_facts_say():
    # facts: at zero motor angles the foot is about (-0.028, -0.225) m from H
    foot = K.fk_xy(0.0, 0.0)
    assert foot == pytest.approx([-0.028, -0.225], abs=0.002)


def test_fk_of_ik_within_0_1_mm_over_the_workspace():
    r, a = _grid()
    target = K.polar_to_xy(r, a)
    hip, knee = K.ik_xy(target)
    err = np.linalg.norm(K.fk_xy(hip, knee) - target, axis=-1)
    assert err.max() < 1e-4
    assert np.all(np.abs(hip) <= R.HIP_LIMIT_RAD) and np.all(np.abs(knee) <= R.KNEE_LIMIT_RAD)


def test_ik_is_vectorised_over_batches_and_legs():
    r, a = _grid(7)
    batched = K.ik_polar(r, a)
    single = K.ik_polar(r[3, 4], a[3, 4])
    assert batched.hip.shape == (7, 7)
    assert batched.hip[3, 4] == pytest.approx(single.hip)


def test_unreachable_targets_are_clamped_and_flagged_never_nan():
    out = K.ik_polar(np.array([0.0, 0.5, 0.2]), np.array([0.0, 3.0, 0.0]))
    assert np.all(np.isfinite(out.hip)) and np.all(np.isfinite(out.knee))
    assert out.clamped.tolist() == [True, True, False]


def test_nan_target_is_a_value_error():
    with pytest.raises(ValueError, match="finite"):
        K.ik_polar(np.nan, 0.0)


def test_passive_joint_limits_leave_margin_over_the_workspace():
    r, a = _grid()
    lh, lk = K.passive_angles(*K.ik_xy(K.polar_to_xy(r, a)))
    (hip_lo, hip_hi), (knee_lo, knee_hi) = R.LOWER_HIP_LIMITS_RAD, R.LOWER_KNEE_LIMITS_RAD
    assert lh.min() - hip_lo > 0.3 and hip_hi - lh.max() > 0.3
    assert lk.min() - knee_lo > 0.3 and knee_hi - lk.max() > 0.3


def test_workspace_keeps_the_upper_link_ends_apart():
    # the facts: >= 0.124 m between the upper-link ends prevented folding
    r, a = _grid()
    links = K.fk_links(*K.ik_xy(K.polar_to_xy(r, a)))
    assert np.linalg.norm(links["J"] - links["Kj"], axis=-1).min() >= 0.124


@pytest.mark.parametrize("r, alpha", [(0.2, 0.0), (0.2, 0.3), (0.17, -0.3), (0.23, 0.1)])
def test_a_leg_holding_a_static_target_puts_its_foot_within_5_mm(r, alpha):
    sim = Simulator(SimConfig(start_height_m=0.6))
    sim.p.createConstraint(sim.body, -1, -1, -1, sim.p.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                           [0, 0, 0.6])
    for _ in range(100):
        sim.step(joint_targets(np.array([r, alpha, r, alpha, 0.0])).position)
    err = np.linalg.norm(sim.feet_in_hip_frames() - K.polar_to_xy(r, alpha), axis=1)
    sim.close()
    assert err.max() < 0.005


def test_one_target_ik_matches_the_batched_ik():
    rng = np.random.default_rng(3)
    r = rng.uniform(0.10, 0.30, 300)  # inside and outside the workspace box
    a = rng.uniform(-0.8, 0.8, 300)
    batched = K.ik_polar(r, a)
    for i in range(300):
        hip, knee, clamped = K.ik_polar_one(r[i], a[i])
        assert abs(hip - batched.hip[i]) < 1e-12 and abs(knee - batched.knee[i]) < 1e-12
        assert clamped == batched.clamped[i]
    with pytest.raises(ValueError, match="finite"):
        K.ik_polar_one(float("nan"), 0.0)
