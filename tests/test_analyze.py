"""Bag analysis: the same numbers as in-process, truncated and corrupt bags, missing topics."""

import json

import pytest
from rclpy.serialization import serialize_message

from stoch2_analysis import analyze
from stoch2_analysis.bag_writer import BagWriter
from stoch2_analysis.evaluate import EvalConfig
from stoch2_analysis.summary import summarize
from stoch2_analysis.trace import TraceRecorder
from stoch2_policy import observation
from stoch2_policy.controllers import ScriptedBound, command
from stoch2_sim import interfaces as I
from stoch2_sim.sim_node import imu_msg, joint_state_msg, odom_msg, stamp_msg
from stoch2_sim.simulator import Simulator

SECONDS = 3.0


@pytest.fixture(scope="module")
def run():
    """A short scripted run: its in-process metrics and its states."""
    config = EvalConfig(seconds=SECONDS)
    sim, controller = Simulator(config.sim_config(0)), ScriptedBound()
    states = [sim.state]
    recorder = TraceRecorder()
    recorder.add(sim.state)
    for _ in range(round(SECONDS * 100)):
        s = states[-1]
        states.append(sim.step(command(controller, observation.from_state(s), s.time_s,
                                       "active").position))
        recorder.add(states[-1])
    sim.close()
    return summarize(recorder.trace()), states


def write_bag(path, states, topics=("/joint_states", "/imu/data", "/odom"), chunk=1 << 20):
    builders = {"/joint_states": joint_state_msg, "/imu/data": imu_msg, "/odom": odom_msg}
    with BagWriter(path, chunk_size=chunk) as writer:
        for s in states:
            ns = I.time_to_stamp_ns(s.time_s)
            for topic in topics:
                writer.write(topic, serialize_message(builders[topic](s, stamp_msg(ns))), ns)
    return path


def test_bag_metrics_agree_with_in_process_within_1_percent(run, tmp_path, capsys):
    expected, states = run
    bag = write_bag(tmp_path / "bag", states)
    assert analyze.main([str(bag), "--json", "--out", str(tmp_path / "out")]) == 0
    got = json.loads(capsys.readouterr().out.splitlines()[0])
    for key in ("mean_speed_mps", "distance_m", "cot", "stride_length_m", "froude"):
        assert got[key] == pytest.approx(expected[key], rel=0.01), key
    assert set(got["peak_torque_nm"]) == set(expected["peak_torque_nm"])
    assert (tmp_path / "out" / "report.md").is_file()
    assert (tmp_path / "out" / "cycle_profiles.png").is_file()


def test_missing_topics_are_reported_missing_not_zero(run, tmp_path, capsys):
    _, states = run
    bag = write_bag(tmp_path / "bag", states, topics=("/joint_states",))
    assert analyze.main([str(bag), "--json", "--out", str(tmp_path / "out")]) == 0
    got = json.loads(capsys.readouterr().out.splitlines()[0])
    for key in ("mean_speed_mps", "distance_m", "cot", "stride_length_m"):
        assert got[key] is None, key
    assert got["peak_torque_nm"] is not None  # effort is on /joint_states
    assert "missing" in (tmp_path / "out" / "report.md").read_text()


def test_truncated_bag_is_analysed_with_a_warning(run, tmp_path, capsys):
    _, states = run
    bag = write_bag(tmp_path / "bag", states, chunk=16 * 1024)
    mcap = next(bag.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * 0.6)])  # as a SIGKILLed recorder leaves it
    assert analyze.main([str(bag), "--json", "--out", str(tmp_path / "out")]) == 0
    captured = capsys.readouterr()
    got = json.loads(captured.out.splitlines()[0])
    assert "warning" in captured.err and "truncated" in captured.err
    assert 0 < got["samples"] < len(states) and got["mean_speed_mps"] > 0


def test_corrupt_bag_is_an_error_naming_the_file(tmp_path, capsys):
    bad = tmp_path / "notabag.mcap"
    bad.write_bytes(b"this is not mcap at all" * 50)
    assert analyze.main([str(bad), "--out", str(tmp_path / "out")]) == 2
    assert "notabag.mcap" in capsys.readouterr().err


def test_study_runs_several_seeds_per_model_in_parallel_graphs_and_rebuilds(tmp_path):
    """Two policies of one model in two graphs at once, the 60 s falls of an endurance
    file beside the study's, the bags kept, and the same table again from the bags alone."""
    import re

    from stoch2_analysis.study import StudyConfig, rebuild, run_study

    long_runs = tmp_path / "endurance.json"  # 60 s runs of one of the policies, one fell
    long_runs.write_text(json.dumps([{"controller": "scripted", "v_des": 1.0, "seconds": 60.0,
                                      "seconds_run": t, "fell": t < 60} for t in (60.0, 12.0)]))
    config = StudyConfig(speeds=(1.0,), trials=1, seconds=1.0, models=("active",),
                         policies={"active": ("scripted", "spine_rhythm")}, tiles=False,
                         workers=2, endurance=str(long_runs))
    results = run_study(config, tmp_path)
    entry = results["active"][1.0]
    assert [t["policy"] for t in entry["trials"]] == ["scripted", "spine_rhythm"]
    assert entry["controller"] == "scripted, spine_rhythm"
    for label in ("scripted", "spine_rhythm"):
        assert (tmp_path / "active" / "v1" / label / "trial0" / "bag" / "metadata.yaml").is_file()
    table = (tmp_path / "table.md").read_text()
    assert "falls in 1 s | falls in 60 s |" in table
    assert re.search(r"\| active \| 1 \| scripted, spine_rhythm \| [0-2]/2 \| 1/2 \|", table)
    assert (tmp_path / "against_speed.png").is_file()
    again = rebuild(config, tmp_path)  # the same numbers from the kept bags alone
    assert sorted((t["policy"], t["cot"]) for t in again["active"][1.0]["trials"]) == sorted(
        (t["policy"], t["cot"]) for t in entry["trials"])
    assert (tmp_path / "table.md").read_text() == table
    with pytest.raises(ValueError, match="no study bags"):
        rebuild(config, tmp_path / "empty")


def test_a_study_run_again_takes_its_finished_trials_and_a_failed_trial_stops_no_other(
        tmp_path):
    import shutil

    from stoch2_analysis.study import DONE_FILE, StudyConfig, TrialsFailedError, run_study
    from stoch2_policy.controllers import policy_path

    policy = tmp_path / "p.pt"  # first a rigid policy on the active spine: its node refuses
    shutil.copy(policy_path("rigid_rhythm"), policy)
    config = StudyConfig(speeds=(1.0,), trials=1, seconds=1.0, models=("active",),
                         policies={"active": ("scripted", str(policy))}, tiles=False,
                         workers=2)
    out = tmp_path / "study"
    with pytest.raises(TrialsFailedError, match=r"1 of 2 trials failed(.|\n)*v1/p/trial0"):
        run_study(config, out)
    good, bad = (out / "active" / "v1" / name / "trial0" for name in ("scripted", "p"))
    assert (good / DONE_FILE).is_file() and not (bad / DONE_FILE).exists()
    stamp = (good / "bag" / "metadata.yaml").stat().st_mtime_ns
    shutil.copy(policy_path("spine_rhythm"), policy)  # mended: only that trial runs again
    trials = run_study(config, out)["active"][1.0]["trials"]
    assert (good / "bag" / "metadata.yaml").stat().st_mtime_ns == stamp
    assert trials[0] == json.loads((good / DONE_FILE).read_text())["metrics"]
    assert [t["policy"] for t in trials] == ["scripted", "p"] and (bad / DONE_FILE).is_file()
    longer = StudyConfig(**{**config.__dict__, "seconds": 1.5})  # another length: run anew
    run_study(longer, out)
    assert (good / "bag" / "metadata.yaml").stat().st_mtime_ns != stamp


def test_a_study_file_names_what_is_wrong(tmp_path):
    from stoch2_analysis.study import load_study_file

    path = tmp_path / "study.yaml"
    path.write_text("models: {active: [spine_rhythm, spine]}\nspeeds: [1.5]\ntrials: 2\n")
    config, out = load_study_file(path)
    assert config.policies == {"active": ("spine_rhythm", "spine")} and config.speeds == (1.5,)
    assert config.models == ("active",) and out is None
    path.write_text("models: {active: {2.0: [spine], 1.5: [spine_rhythm]}, "
                    "rigid: {2.0: [rigid], 1.0: [rigid_cmd]}}\n")
    config, _ = load_study_file(path)  # per speed: the speeds both models have
    assert config.speeds == (2.0,) and config.policies["active"][1.5] == ("spine_rhythm",)
    from stoch2_analysis.study import controllers_for

    assert controllers_for("rigid", 2.0, config) == ["rigid"]
    from stoch2_analysis.study import seed_of

    assert seed_of("active", 1.5, "spine_rhythm", config, "x") == "seed0"  # one lineage
    assert seed_of("active", 1.5, "other", config, "other") == "other"
    with pytest.raises(ValueError, match="no policies for 1.5 m/s"):
        controllers_for("rigid", 1.5, config)
    for text, match in (("model: {}\n", "unknown key 'model'"),
                        ("models: {active: {2.0: []}}\n", "'active' at 2.0 needs a list"),
                        ("models: {limp: [spine]}\n", "model 'limp'"),
                        ("models: {rigid: []}\n", "needs a list of policies"),
                        ("models: {rigid: [nope.pt]}\n", "policy 'nope.pt' of 'rigid' not found")):
        path.write_text(text)
        with pytest.raises(ValueError, match=match):
            load_study_file(path)


def test_gait_gif_and_tiles_are_written(tmp_path):
    import imageio.v2 as imageio

    from stoch2_analysis.render import TILES, render_gif

    config = EvalConfig(controller="scripted", seconds=0.5)
    gif = render_gif(config, tmp_path / "g.gif", fps=20, width=64, height=48,
                     tiles=tmp_path / "t.png", tile_start_s=0.1)
    assert len(imageio.mimread(gif)) == 10  # 0.5 s at 20 frames/s
    strip = imageio.imread(tmp_path / "t.png")
    assert strip.shape[0] == 160 and strip.shape[1] == TILES * 200 + (TILES - 1) * 4
    assert strip.std() > 0  # not a blank image


def _trial(speed, cot, stride, peak, rms=3.0, fell=False):
    return {"mean_speed_mps": speed, "cot": cot, "stride_length_m": stride,
            "peak_leg_torque_nm": peak, "rms_leg_torque_nm": rms, "p95_leg_torque_nm": rms,
            "fell": fell}


def test_study_comparison_against_the_claims_by_hand():
    from stoch2_analysis.study import compare, comparison_rows

    results = {
        "active": {1.5: {"trials": [_trial(1.4, 0.5, 0.30, 5.0), _trial(1.6, 0.5, 0.30, 5.0)]},
                   2.5: {"trials": [_trial(2.3, 1.0, 0.40, 5.0, fell=True)]}},
        "rigid": {1.5: {"trials": [_trial(1.5, 1.0, 0.10, 7.0),
                                   _trial(0.2, 9.0, 0.05, 7.0, fell=True)]},  # left out
                  2.5: {"trials": [_trial(1.8, 3.0, 0.20, 7.0)]}},
    }
    ours = compare(results)
    assert ours["cot_ratio_rigid_to_spine"] == pytest.approx((2.0 + 3.0) / 2)
    assert ours["stride_gain_at_1.5_percent"] == pytest.approx(200.0)
    assert ours["peak_torque_change_percent"] == pytest.approx(100 * (5 / 7 - 1))
    assert ours["top_speed_spine_mps"] == pytest.approx(1.5)  # 2.5's trial fell
    assert ours["top_speed_rigid_mps"] == pytest.approx(1.8)  # 1.5 had a fall
    assert "| cot_ratio_rigid_to_spine | 2 | 2.50 |" in comparison_rows(ours)


def test_a_baseline_controller_overrides_both_models_policies():
    from stoch2_analysis.study import StudyConfig, controllers_for

    config = StudyConfig(overrides={"active": "scripted", "rigid": "scripted"})
    assert controllers_for("active", 1.0, config) == ["scripted"]
    assert controllers_for("rigid", 2.0, config) == ["scripted"]
