"""The topic contract's pure cores: command checking, watchdog, parameters, time."""

import numpy as np
import pytest

from stoch2_sim import interfaces as I
from stoch2_sim import robot as R
from stoch2_sim.simulator import SimConfig

NAMES = list(R.MOTOR_JOINTS)
STAMP = 120_000_000  # [ns] newest state


def check(names=None, positions=None, velocities=(), stamp=STAMP, checker=None):
    checker = checker or I.CommandChecker()
    names = NAMES if names is None else names
    positions = np.zeros(len(names)) if positions is None else positions
    return checker.check(names, positions, velocities, stamp, STAMP)


def reason(result) -> str:
    assert isinstance(result, I.Rejected), result
    return result.reason


def test_good_command_is_returned_in_motor_order():
    names = NAMES[::-1]
    positions = np.linspace(-0.2, 0.2, 10)
    result = check(names, positions, positions * 2)
    assert isinstance(result, I.Checked) and result.clamped == 0
    expected = {n: p for n, p in zip(names, positions, strict=True)}
    assert result.position.tolist() == [expected[n] for n in NAMES]
    assert result.velocity.tolist() == [2 * expected[n] for n in NAMES]


def test_empty_velocity_means_zero_velocity_targets():
    assert check().velocity is None


@pytest.mark.parametrize("bad, want", [(np.nan, "nan"), (np.inf, "inf"), (-np.inf, "inf")])
def test_nan_and_inf_positions_are_rejected(bad, want):
    positions = np.zeros(10)
    positions[3] = bad
    assert reason(check(positions=positions)) == want


def test_nan_velocity_is_rejected():
    velocity = np.zeros(10)
    velocity[0] = np.nan
    assert reason(check(velocities=velocity)) == "nan"


def test_unknown_missing_and_duplicate_names_are_rejected():
    assert reason(check(NAMES[:9] + ["tail_joint"])) == "unknown_joint"
    assert reason(check(NAMES[:9])) == "missing_joint"
    assert reason(check(NAMES[:9] + [NAMES[0]])) == "duplicate_joint"


def test_wrong_lengths_are_rejected():
    assert reason(check(positions=np.zeros(9))) == "wrong_length"
    assert reason(check(positions=np.zeros(11))) == "wrong_length"
    assert reason(check(velocities=np.zeros(3))) == "wrong_length"


def test_stale_and_future_stamps_are_rejected():
    assert reason(check(stamp=STAMP - 10_000_000)) == "stale_stamp"
    assert reason(check(stamp=STAMP + 10_000_000)) == "future_stamp"


def test_max_age_accepts_recent_answers_only():
    lenient = I.CommandChecker(I.CheckerConfig(max_age_ns=20_000_000))
    assert isinstance(check(stamp=STAMP - 20_000_000, checker=lenient), I.Checked)
    assert reason(check(stamp=STAMP - 30_000_000, checker=lenient)) == "stale_stamp"


def test_out_of_limit_targets_are_clamped_and_counted():
    checker = I.CommandChecker()
    positions = np.zeros(10)
    positions[R.HIP_INDEX["fl"]] = 2.0
    positions[R.SPINE_INDEX[1]] = -1.0
    result = check(positions=positions, checker=checker)
    assert isinstance(result, I.Checked) and result.clamped == 2
    assert result.position[R.HIP_INDEX["fl"]] == R.HIP_LIMIT_RAD
    assert result.position[R.SPINE_INDEX[1]] == -R.SPINE_LIMIT_RAD
    assert checker.counts == {"accepted": 1, "clamped": 1}


def test_every_reason_is_counted():
    checker = I.CommandChecker()
    check(positions=[np.nan] * 10, checker=checker)
    check(positions=[np.nan] * 10, checker=checker)
    check(NAMES[:9], checker=checker)
    check(stamp=0, checker=checker)
    check(checker=checker)
    assert checker.counts == {"nan": 2, "missing_joint": 1, "stale_stamp": 1, "accepted": 1}
    assert set(checker.counts) - {"accepted"} <= set(I.REJECT_REASONS)


def test_watchdog_is_disarmed_until_the_first_command():
    dog = I.Watchdog(I.WatchdogConfig(timeout_s=0.5))
    assert not dog.poll(100.0) and not dog.tripped


def test_watchdog_trips_once_and_releases_on_a_command():
    dog = I.Watchdog(I.WatchdogConfig(timeout_s=0.5))
    dog.feed(10.0)
    assert not dog.poll(10.5)
    assert dog.poll(10.6) and dog.tripped
    assert not dog.poll(11.0) and dog.tripped  # reported once per trip
    dog.feed(11.1)
    assert not dog.tripped
    assert dog.poll(12.0) and dog.trips == 2


def test_watchdog_hold_keeps_last_targets_damp_tracks_measured():
    last, measured = np.full(10, 0.1), np.full(10, -0.3)
    hold = I.Watchdog(I.WatchdogConfig(action="hold"))
    damp = I.Watchdog(I.WatchdogConfig(action="damp"))
    assert hold.targets(last, measured).tolist() == last.tolist()
    assert damp.targets(last, measured).tolist() == measured.tolist()


def test_parameters_round_trip_and_reject_unknown_keys():
    config = SimConfig(seed=3, start_noise_rad=0.01, spine_mode="rigid")
    settings = I.SimNodeSettings(mode="realtime", watchdog_action="damp")
    assert I.from_parameters(I.to_parameters(config, settings)) == (config, settings)
    assert set(I.parameter_defaults()) == set(I.to_parameters(SimConfig()))
    with pytest.raises(ValueError, match="unknown sim_node parameters"):
        I.from_parameters({"kp": 1.0, "not_a_field": 2})
    with pytest.raises(ValueError, match="mode"):
        I.from_parameters({"mode": "fast"})
    with pytest.raises(ValueError, match="watchdog_action"):
        I.from_parameters({"watchdog_action": "panic"})


def test_simulator_time_is_the_seconds_of_its_stamp():
    # controllers fed message stamps see exactly the time an in-process run sees
    from stoch2_sim.config import stamp_seconds
    from stoch2_sim.simulator import Simulator

    sim = Simulator()
    for _ in range(30):
        state = sim.step(np.zeros(10))
        assert stamp_seconds(I.time_to_stamp_ns(state.time_s)) == state.time_s
    sim.close()


def test_policy_node_does_not_load_the_simulator():
    import subprocess
    import sys

    code = ("import sys, stoch2_policy.policy_node, stoch2_analysis.recorder_node; "
            "print('pybullet' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_stamps_split_and_join():
    assert I.split_stamp(5_010_000_000) == (5, 10_000_000)
    assert I.join_stamp(5, 10_000_000) == 5_010_000_000
    assert I.time_to_stamp_ns(0.30000000000000004) == 300_000_000


def test_contract_names_types_and_message_classes():
    assert [t.name for t in I.TOPICS] == ["/joint_states", "/imu/data", "/joint_commands",
                                          "/odom", "/clock"]
    for topic in I.TOPICS:
        cls = I.message_class(topic.msg_type)
        assert cls.__name__ == topic.msg_type.split("/")[-1]
        assert topic.qos.reliability == "reliable" and topic.qos.history == "keep_last"
    assert I.state_rate_hz() == 100.0


def test_wall_grid_runs_each_slot_once_and_counts_the_slots_a_stall_covers():
    grid = I.WallGrid(t0_s=100.0, period_s=0.01)
    assert grid.take(100.005) is None  # slot 1 is due at 100.01
    assert grid.take(100.0101) == (1, 0)
    assert grid.take(100.0150) is None  # slot 1 already ran
    assert grid.take(100.0200) == (2, 0)  # exactly on time (float: 0.02/0.01 = 1.9999...)
    # a stall from 100.021 to 100.257: slots 3 .. 25 are due; 25 runs, 3 .. 24 (22) missed
    assert grid.take(100.257) == (25, 22)
    assert grid.time_of(grid.next_slot) == pytest.approx(100.26)


def test_loop_stats_keep_their_timings_bounded_and_count_every_one(monkeypatch):
    ring = I.RecentValues(4)
    for v in range(10):
        ring.append(float(v))
    assert (ring.count, len(ring)) == (10, 4) and sorted(ring.values()) == [6.0, 7.0, 8.0, 9.0]
    monkeypatch.setattr(I, "KEEP_TIMINGS", 50)  # a driver's hour, shortened
    stats = I.LoopStats(period_s=0.01)
    for k in range(200):  # 200 states answered: the latest 50 kept, every one counted
        stats.published(k, 1.0 + 0.01 * k)
        stats.commanded(k, 1.0 + 0.01 * k + (0.009 if k >= 150 else 0.001))
        stats.stepped(1.0 + 0.01 * k, late_s=0.0)
    summary = stats.summary()
    assert len(stats.latencies_s) == 50 and len(stats.late_s) == 50
    assert summary["commands_timed"] == 200 and summary["steps"] == 200
    assert summary["latency_ms_p50"] == pytest.approx(9.0)  # the latest 50, not all 200


def test_loop_stats_count_late_and_missed_slots_against_the_grid():
    stats = I.LoopStats(period_s=0.01)
    for k in range(1, 8):  # 7 steps: 6 on time (late 1 ms), one 6 ms late
        stats.stepped(100.0 + 0.01 * k, late_s=0.006 if k == 4 else 0.001)
    stats.stepped(100.2, late_s=0.002, missed=12, work_s=0.015)  # after a stall, an overrun
    summary = stats.summary()
    # 8 run + 12 missed = 20 slots; on time: 7 of them (k = 4 and the 12 missed are not)
    assert summary["on_time_fraction"] == pytest.approx(7 / 20)
    assert (summary["missed_slots"], summary["late_steps"], summary["overruns"]) == (12, 1, 1)
