"""The released policies: they load, match this stack, and still run (regression).

A run is reproducible to the bit on one machine, not across CPUs: float rounding differs
(with or without AVX-512, say) and a bound is chaotic enough to turn that into another
trial within seconds (docs/study/ablations/README.md, eighth stop). So each check runs the
policy from start seed 0 and, if it falls there, from seed 1: one of the two must stand and
meet the figures.
"""

import json

import pytest

from stoch2_analysis.evaluate import EvalConfig, evaluate
from stoch2_policy.controllers import RELEASED_POLICIES, make_controller, policy_path


def standing_trial(config_of_seed, seeds=(0, 1)) -> dict:
    """The trial of the first start seed the policy stands from (3 s); fails when it falls
    from every one of `seeds`."""
    fell = []
    for seed in seeds:
        result = evaluate(config_of_seed(seed))
        if not result["falls"]:
            return result["per_trial"][0]
        fell.append(seed)
    raise AssertionError(f"fell from start seeds {fell}")


@pytest.mark.parametrize("name", sorted(RELEASED_POLICIES))
def test_released_policy_has_provenance_and_stays_small(name):
    path = policy_path(name)
    assert path.stat().st_size < 1 << 20
    provenance = json.loads(path.with_name(f"{name}.provenance.json").read_text())
    for key in ("commit", "seed", "env_steps", "wall_s", "cores", "train_config"):
        assert key in provenance, key
    assert path.with_name(f"{name}.curve.csv").is_file()
    assert make_controller(name).metadata["spine"] == ("active" if name.startswith("spine")
                                                       else "rigid")


def test_spine_policy_still_runs_forward_fast():
    trial = standing_trial(lambda seed: EvalConfig(controller="spine", spine="active",
                                                   v_des=2.0, seconds=3.0, seed=seed))
    assert trial["mean_speed_mps"] >= 1.5


def test_rigid_policy_still_runs_forward_fast():
    # measured (3 s, seed 0): 1.90 m/s
    trial = standing_trial(lambda seed: EvalConfig(controller="rigid", spine="rigid",
                                                   v_des=2.0, seconds=3.0, seed=seed))
    assert trial["mean_speed_mps"] >= 1.7


@pytest.mark.parametrize(("name", "spine", "fast_at_least"), [("rigid_cmd", "rigid", 1.5),
                                                                ("spine_cmd", "active", 1.15)])
def test_speed_conditioned_policies_follow_the_command(name, spine, fast_at_least):
    # measured at release (3 s, seed 0): rigid_cmd 0.96 / 1.77 m/s, spine_cmd 0.82 / 1.39 m/s
    slow, fast = (standing_trial(lambda seed, v=v: EvalConfig(controller=name, spine=spine,
                                                              v_des=v, seconds=3.0, seed=seed))
                  for v in (1.0, 2.0))
    assert 0.7 <= slow["mean_speed_mps"] <= 1.3
    assert fast["mean_speed_mps"] >= fast_at_least


@pytest.mark.parametrize(("name", "spine", "fast_at_least", "hz_range"), [
    ("spine_rhythm", "active", 1.3, (4.0, 6.0)), ("rigid_rhythm", "rigid", 1.6, (6.3, 8.2))])
def test_rhythm_policies_still_bound_at_their_own_frequency(name, spine, fast_at_least, hz_range):
    # measured at release (3 s, seed 0): spine_rhythm 1.53 m/s at 4.9 Hz, rigid_rhythm
    # 1.86 m/s at 7.2 Hz (the generator's own clock is 5.4 Hz at output 0)
    trial = standing_trial(lambda seed: EvalConfig(controller=name, spine=spine, v_des=2.0,
                                                   seconds=3.0, seed=seed))
    assert trial["mean_speed_mps"] >= fast_at_least
    assert hz_range[0] <= trial["stride_frequency_hz"] <= hz_range[1]
    assert make_controller(name).metadata["prior"] == "rhythm"


@pytest.mark.parametrize(("name", "v_des", "seed", "fast_at_least", "limit_nm"), [
    ("spine_lateral", 2.0, 0, 1.7, 7.0), ("rigid_lateral", 2.0, 2, 1.5, 7.0),
    ("spine16_lateral", 2.0, 0, 1.5, 16.0), ("spine_lateral_v1.5", 1.5, 0, 1.0, 7.0),
    ("rigid_lateral_v1.5", 1.5, 0, 1.4, 7.0)])
def test_lateral_policies_bound_and_hold_their_heading(name, v_des, seed, fast_at_least,
                                                       limit_nm):
    # measured at release (3 s): spine_lateral 1.97 m/s (seed 0), rigid_lateral 1.72 m/s
    # (seed 2; it pitches over in the first second from seeds 0 and 1, docs/study),
    # spine16_lateral 1.78 m/s, spine_lateral_v1.5 1.21 m/s, rigid_lateral_v1.5 1.65 m/s
    # (seed 0); |yaw drift| <= 0.9 deg in all five
    assert EvalConfig.trained(name, v_des=v_des).spine_torque_limit_nm == limit_nm  # its robot
    trial = standing_trial(lambda s: EvalConfig.trained(name, v_des=v_des, seconds=3.0, seed=s),
                           seeds=(seed, seed + 1))
    assert trial["mean_speed_mps"] >= fast_at_least
    assert abs(trial["yaw_drift_deg"]) <= 3.0
    assert make_controller(name).metadata["lateral"]["kp_yaw"] > 0


def test_the_policy_node_warns_of_a_study_policy_and_not_of_a_schedule():
    from stoch2_policy.controllers import RELEASED_SCHEDULES, study_policy_note

    for name in RELEASED_POLICIES:
        note = study_policy_note(name)
        assert note.startswith(f"{name} is one of the study's policies")
        assert all(schedule in note for schedule in RELEASED_SCHEDULES)
    for name in (*RELEASED_SCHEDULES, "scripted", "runs/x/policy.pt", "spine_lateral.pt"):
        assert study_policy_note(name) is None


def test_a_policy_node_started_with_a_study_policy_logs_the_warning(capfd):
    import rclpy

    from stoch2_policy.policy_node import PolicyNode

    rclpy.init(args=["--ros-args", "-p", "controller:=rigid_rhythm", "-p", "spine_mode:=rigid"])
    try:
        PolicyNode().destroy_node()
    finally:
        rclpy.shutdown()
    assert "rigid_rhythm is one of the study's policies" in capfd.readouterr().err
