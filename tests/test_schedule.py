"""Speed schedules: the command picks a fixed-speed policy, the bound carries on, and files
whose policies disagree are refused with the field named."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from stoch2_analysis.evaluate import EvalConfig, evaluate, trained_robot
from stoch2_policy.controllers import RELEASED_SCHEDULES, make_controller, policy_path
from stoch2_policy.schedule import ScheduleError, read_schedule, write_schedule
from stoch2_sim.config import SimConfig
from stoch2_sim.simulator import Simulator


def _schedule(tmp_path, files: dict, name="two.schedule.json"):
    return write_schedule(tmp_path / name, {v: str(policy_path(f)) for v, f in files.items()})


@pytest.fixture
def two(tmp_path):
    return _schedule(tmp_path, {1.5: "spine_lateral_v1.5", 2.0: "spine_lateral"})


def test_the_command_picks_the_nearest_trained_speed(two):
    schedule = read_schedule(two)
    assert schedule.speeds == (1.5, 2.0) and schedule.v_des == 2.0  # starts at the fastest
    for command, used in ((1.5, 1.5), (1.6, 1.5), (1.75, 1.5), (1.8, 2.0), (2.0, 2.0)):
        schedule.set_command(command)
        assert schedule.v_des == used and schedule.metadata["v_des"] == used
        assert schedule.active is schedule.policies[used]
    for bad in (1.4, 2.1, float("nan")):
        with pytest.raises(ValueError, match="range \\[1.5, 2\\]|finite"):
            schedule.set_command(bad)
    assert schedule.v_des == 2.0  # a refused command changes nothing


def test_a_command_range_wider_than_the_trained_speeds_runs_the_nearest_policy(tmp_path):
    files = {v: str(policy_path(f)) for v, f in ((1.5, "spine_lateral_v1.5"),
                                                 (2.0, "spine_lateral"))}
    path = write_schedule(tmp_path / "wide.schedule.json", files, commands=(0.5, 2.5))
    assert json.loads(path.read_text())["commands"] == [0.5, 2.5]
    schedule = read_schedule(path)
    assert schedule.speeds == (1.5, 2.0) and schedule.commands == (0.5, 2.5)
    for command, used in ((0.5, 1.5), (1.0, 1.5), (2.5, 2.0)):
        schedule.set_command(command)
        assert schedule.v_des == used and schedule.active is schedule.policies[used]
    with pytest.raises(ValueError, match="range \\[0.5, 2.5\\]"):
        schedule.set_command(0.4)
    assert read_schedule(_schedule(tmp_path, {1.5: "spine_lateral_v1.5"})).commands == (1.5, 1.5)
    for bad in ([1.6, 2.5], [0.5, 1.9], [0.0, 2.5], [0.5], "0.5-2.5", [0.5, float("nan")]):
        doc = {**json.loads(path.read_text()), "commands": bad}
        path.write_text(json.dumps(doc))
        with pytest.raises(ScheduleError, match="commands is .* needs \\[lo, hi\\] m/s"):
            read_schedule(path)
        with pytest.raises(ScheduleError, match="commands is"):  # nor written
            write_schedule(tmp_path / "no.schedule.json", files, commands=bad)
    assert not (tmp_path / "no.schedule.json").exists()


def test_a_switch_keeps_the_prior_and_crossfades_the_actors(two):
    from stoch2_policy import observation as O
    schedule = read_schedule(two)
    assert schedule.blend_steps == 50  # 0.5 s at 100 Hz
    sim = Simulator(SimConfig(seed=3, start_noise_rad=0.01))
    schedule.reset()
    for _ in range(37):
        sim.step(make_targets(schedule.act(O.from_state(sim.state), sim.state.time_s)))
    prior, phase = schedule.prior, schedule.prior.rhythm.phase_rad
    heading = prior.lateral.heading_ref
    old, new = schedule.policies[2.0], schedule.policies[1.5]
    schedule.set_command(1.5)
    assert schedule.prior is prior and prior.rhythm.phase_rad == phase != 0.0
    obs = O.from_state(sim.state)
    x = torch.as_tensor(O.policy_input(obs, prior.observation(), None), dtype=torch.float32)
    with torch.no_grad():
        a, b = old.actor(x).numpy(), new.actor(x).numpy()
    prior.rhythm.phase_rad, expected = phase, 50 / 51 * a + 1 / 51 * b
    saved = (prior.rhythm.phase_rad, prior.lateral._last, prior.lateral.heading_ref)
    got = schedule.act(obs, sim.state.time_s)
    prior.rhythm.phase_rad, prior.lateral._last, prior.lateral.heading_ref = saved
    reference = new.prior
    reference.rhythm.phase_rad, reference.lateral._last = saved[0], saved[1]
    reference.lateral.heading_ref = saved[2]
    assert np.allclose(got, reference.action(expected, sim.state.time_s, obs))
    assert prior.lateral.heading_ref == heading
    for _ in range(49):
        schedule.act(obs, sim.state.time_s)
    assert schedule._blend_left == 0  # then the new actor alone
    sim.close()


def make_targets(physical):
    from stoch2_policy.action import joint_targets
    return joint_targets(physical, "active").position


def test_a_schedule_at_a_trained_speed_runs_exactly_that_policy(two):
    alone = evaluate(EvalConfig.trained("spine_lateral_v1.5", v_des=1.5, seconds=1.0))
    scheduled = evaluate(EvalConfig.trained(str(two), v_des=1.5, seconds=1.0))
    assert scheduled["mean_speed_mps"] == alone["mean_speed_mps"]
    assert scheduled["cot"] == alone["cot"]
    assert trained_robot(str(two)) == {"spine": "active", "spine_torque_limit_nm": 7.0}


@pytest.mark.parametrize(("files", "message"), [
    ({1.5: "spine_lateral_v1.5", 2.0: "rigid_lateral"}, "differ in spine"),
    ({1.5: "spine_lateral_v1.5", 2.0: "spine16_lateral"}, "spine_torque_limit_nm"),
    ({1.0: "spine_lateral_v1.5"}, "trained at v_des 1.5 m/s, listed under 1"),
    ({2.0: "spine_cmd"}, "speed-conditioned"),
])
def test_policies_that_disagree_are_refused_naming_the_field(tmp_path, files, message):
    path = _schedule(tmp_path, files)
    with pytest.raises(ScheduleError, match=message):
        make_controller(str(path))


@pytest.mark.parametrize(("text", "message"), [
    ("{", "cannot read a schedule"),
    (json.dumps({"format": "stoch2-schedule/9", "policies": {}}), "format 'stoch2-schedule/9'"),
    (json.dumps({"format": "stoch2-schedule/1", "policies": {}}), "policies must map"),
    (json.dumps({"format": "stoch2-schedule/1", "policies": {"fast": "a.pt"}}), "'fast'"),
    (json.dumps({"format": "stoch2-schedule/1", "policies": {"1.0": "missing.pt"}}),
     "policy for 1.0 m/s"),
])
def test_a_bad_schedule_file_is_refused_naming_what(tmp_path, text, message):
    path = tmp_path / "bad.schedule.json"
    path.write_text(text)
    with pytest.raises(ScheduleError, match=message):
        read_schedule(path)


@pytest.mark.parametrize("name", sorted(RELEASED_SCHEDULES))
def test_released_schedules_still_run_every_speed_in_one_run(name):
    """Regression of each entry: one in-process run through every scheduled speed."""
    from stoch2_analysis.endurance import parse_profile, profile_trial
    result = profile_trial(name, parse_profile("0:0.5,1:1.0,2:1.5,3:2.0,4:2.5"), 5.0, seed=0)
    assert not result["fell"]
    speeds = [s["speed_mps"] for s in result["segments"]]
    assert all(np.isfinite(speeds)) and speeds[-1] > speeds[0]
    print(name, [round(v, 2) for v in speeds])


@pytest.mark.parametrize("name", sorted(RELEASED_SCHEDULES))
def test_released_schedules_cover_the_study_speeds(name):
    schedule = make_controller(name)
    assert schedule.commands == (0.5, 2.5)  # spine: 0.75-2.5 trained, below it the 0.75 entry
    assert schedule.speeds == ((0.75, 1.0, 1.5, 2.0, 2.5) if name.startswith("spine")
                               else (0.5, 1.0, 1.5, 2.0, 2.5))
    assert schedule.nearest(0.5) == (0.75 if name.startswith("spine") else 0.5)
    assert schedule.metadata["spine"] == ("active" if name.startswith("spine") else "rigid")
    assert np.isfinite(schedule.metadata["v_des"])
    for speed, policy in schedule.policies.items():  # each entry keeps its provenance
        provenance = json.loads(Path(policy.name).with_suffix(".provenance.json").read_text())
        assert provenance["train_config"]["env"]["v_des"] == speed
        assert Path(policy.name).with_suffix(".curve.csv").is_file()


def _fake_run(folder, released: str):
    """A run folder whose pick is a copy of a released policy."""
    import shutil
    folder.mkdir()
    source = policy_path(released)
    shutil.copyfile(source, folder / "policy_best.pt")
    for ext in ("curve.csv", "curve.png", "provenance.json"):
        shutil.copyfile(source.with_name(f"{released}.{ext}"), folder / ext)
    return folder


def test_release_builds_a_schedule_entry_by_entry_and_refuses_a_misfit(tmp_path, monkeypatch):
    from stoch2_policy import release as rel
    schedule = tmp_path / "spine_speeds.schedule.json"
    monkeypatch.setattr(rel, "policy_path", lambda name: schedule)
    rel.release(_fake_run(tmp_path / "a", "spine_lateral_v1.5"), "spine_speeds", True, 1.5)
    rel.release(_fake_run(tmp_path / "b", "spine_lateral"), "spine_speeds", True, 2.0)
    assert json.loads(schedule.read_text())["policies"] == {
        "1.5": "spine_speeds/v1.5.pt", "2": "spine_speeds/v2.pt"}
    assert (tmp_path / "spine_speeds" / "v2.provenance.json").is_file()
    assert read_schedule(schedule).speeds == (1.5, 2.0)
    before = (tmp_path / "spine_speeds" / "v2.pt").read_bytes()
    with pytest.raises(ScheduleError, match="differ in spine"):
        rel.release(_fake_run(tmp_path / "c", "rigid_lateral"), "spine_speeds", True, 2.0)
    with pytest.raises(ValueError, match="trained at v_des 2.0, not 1"):
        rel.release(tmp_path / "b", "spine_speeds", True, 1.0)
    with pytest.raises(ValueError, match="give the --speed"):
        rel.release(tmp_path / "b", "spine_speeds", True)
    assert (tmp_path / "spine_speeds" / "v2.pt").read_bytes() == before  # nothing written
    assert sorted(p.name for p in tmp_path.glob("*.json")) == ["spine_speeds.schedule.json"]
    doc = json.loads(schedule.read_text())
    schedule.write_text(json.dumps({**doc, "commands": [1.0, 2.0]}))
    rel.release(tmp_path / "a", "spine_speeds", True, 1.5)  # a new entry keeps the range
    assert json.loads(schedule.read_text())["commands"] == [1.0, 2.0]


def test_release_takes_a_named_pick_of_a_run(tmp_path, monkeypatch):
    from stoch2_policy import release as rel
    schedule = tmp_path / "spine_speeds.schedule.json"
    monkeypatch.setattr(rel, "policy_path", lambda name: schedule)
    run = _fake_run(tmp_path / "a", "spine_lateral_v1.5")
    (run / "policy_best.pt").rename(run / "policy_heading.pt")
    from stoch2_policy.policy_file import PolicyFileError
    with pytest.raises(PolicyFileError, match="policy_best.pt: not found"):
        rel.release(run, "spine_speeds", True, 1.5)
    for bad in ("../policy_heading.pt", "policy.pt", "policy_heading"):
        with pytest.raises(ValueError, match="--pick"):
            rel.release(run, "spine_speeds", speed=1.5, pick=bad)
    rel.release(run, "spine_speeds", speed=1.5, pick="policy_heading.pt")
    released = tmp_path / "spine_speeds" / "v1.5.pt"
    assert released.read_bytes() == (run / "policy_heading.pt").read_bytes()
    provenance = json.loads(released.with_suffix(".provenance.json").read_text())
    assert "run" in provenance  # a pick's provenance, with the whole run's under "run"


def test_policy_node_switches_policy_on_a_live_v_des(two):
    import rclpy
    from rclpy.parameter import Parameter

    from stoch2_policy.policy_node import PolicyNode

    rclpy.init(args=["--ros-args", "-p", f"controller:={two}", "-p", "v_des:=1.5"])
    try:
        node = PolicyNode()
        schedule = node.controller
        assert schedule.v_des == 1.5 and schedule.active is schedule.policies[1.5]
        assert node.set_parameters([Parameter("v_des", value=1.9)])[0].successful
        assert schedule.active is schedule.policies[2.0]
        result = node.set_parameters([Parameter("v_des", value=3.0)])[0]
        assert not result.successful and "outside the range [1.5, 2]" in result.reason
        assert schedule.v_des == 2.0
        node.destroy_node()
    finally:
        rclpy.shutdown()


def test_a_command_profile_switches_the_schedule_while_it_runs(two):
    from stoch2_analysis.endurance import parse_profile, profile_table, profile_trial
    profile = parse_profile("0:2.0,1:1.5")
    assert profile == [(0.0, 2.0), (1.0, 1.5)]
    result = profile_trial(str(two), profile, 2.0, seed=0)
    assert [s["v_des"] for s in result["segments"]] == [2.0, 1.5]
    assert not result["fell"] and all(np.isfinite(s["speed_mps"]) for s in result["segments"])
    assert "1 s: 1.5 m/s" in profile_table([result])[0]
    for bad, message in (("1:2.0", "start at 0"), ("0:2.0,0:1.5", "increase"),
                         ("0-2", "TIME:SPEED")):
        with pytest.raises(ValueError, match=message):
            parse_profile(bad)


def test_a_command_before_the_first_step_is_not_a_switch(two):
    """The policy node builds the controller and sets its start-up v_des without a reset:
    that must start the entry at once, as run_trial's reset does."""
    schedule = make_controller(str(two), 1.5)
    assert schedule.active is schedule.policies[1.5] and schedule._blend_left == 0


def test_the_controllers_module_loads_no_torch_until_a_policy_or_schedule_is_made():
    import subprocess
    import sys
    code = ("import sys, stoch2_policy.controllers as c; from stoch2_policy import schedule; "
            "assert schedule.SUFFIX == c.SCHEDULE_SUFFIX; c.make_controller('scripted')")
    probe = subprocess.run([sys.executable, "-c", code + "; print('torch' in sys.modules)"],
                           capture_output=True, text=True, check=True)
    assert probe.stdout.strip() == "True"  # schedule.py itself needs torch
    code = "import sys, stoch2_policy.controllers as c; c.make_controller('scripted')"
    probe = subprocess.run([sys.executable, "-c", code + "; print('torch' in sys.modules)"],
                           capture_output=True, text=True, check=True)
    assert probe.stdout.strip() == "False"


def _after_steps(schedule, steps: int):
    """Run `schedule` `steps` control steps from seed 3; the observation then, the prior's
    inputs for it, and the actor input as a tensor."""
    from stoch2_policy import observation as O
    sim = Simulator(SimConfig(seed=3, start_noise_rad=0.01))
    schedule.reset()
    for _ in range(steps):
        sim.step(make_targets(schedule.act(O.from_state(sim.state), sim.state.time_s)))
    obs = O.from_state(sim.state)
    extra = schedule.prior.observation(obs)
    return obs, extra, torch.as_tensor(O.policy_input(obs, extra, None), dtype=torch.float32)


def _interpolated(tmp_path, entries, name="mixed.schedule.json"):
    folder = policy_path("spine").parent / "spine_speeds"
    files = {1.0: str(folder / "v1.pt"), 2.0: str(folder / "v2.pt")}
    return write_schedule(tmp_path / name, files, interpolated=entries)


def test_an_interpolated_entry_blends_its_two_policies_outputs(tmp_path):
    from stoch2_policy.schedule import Interpolated
    path = _interpolated(tmp_path, {1.5: Interpolated(1.0, 2.0, 0.3)})
    assert json.loads(path.read_text())["interpolated"] == {
        "1.5": {"between": [1.0, 2.0], "weight": 0.3}}
    schedule = read_schedule(path)
    assert schedule.speeds == (1.0, 1.5, 2.0) and tuple(schedule.policies) == (1.0, 2.0)
    assert schedule.commands == (1.0, 2.0)
    for command, used in ((1.2, 1.0), (1.3, 1.5), (1.75, 1.5), (1.8, 2.0)):
        schedule.set_command(command)
        assert schedule.v_des == used
    schedule.set_command(1.5)
    assert schedule.active == Interpolated(1.0, 2.0, 0.3)
    assert schedule.metadata["schedule"]["1.5"] == "0.7 x v1.pt + 0.3 x v2.pt"
    obs, extra, x = _after_steps(schedule, 20)
    with torch.no_grad():
        low, high = (schedule.policies[v].actor(x).numpy() for v in (1.0, 2.0))
    with torch.no_grad():
        got = schedule._output(schedule.active, obs, extra)
    assert np.allclose(got, 0.7 * low + 0.3 * high, atol=1e-7) and not np.allclose(low, high)


@pytest.mark.parametrize("entry, message", [
    ({"between": [1.0, 2.0], "weight": 1.5}, "weight is 1.5, needs 0 <= weight <= 1"),
    ({"between": [1.0, 1.5], "weight": 0.5}, "between \\[1.0, 1.5\\] must name two trained"),
    ({"between": [1.0, 2.0]}, "needs \\{\"between\""),
    ("v1.pt", "needs \\{\"between\""),
])
def test_a_bad_interpolated_entry_is_refused_naming_it(tmp_path, entry, message):
    from stoch2_policy.schedule import Interpolated
    path = _interpolated(tmp_path, {1.5: Interpolated(1.0, 2.0, 0.3)})
    doc = json.loads(path.read_text())
    doc["interpolated"] = {"1.5": entry}
    path.write_text(json.dumps(doc))
    with pytest.raises(ScheduleError, match=f"{path}: interpolated entry .*1.5.*{message}"):
        read_schedule(path)


def test_an_interpolated_entry_must_lie_between_and_not_on_a_trained_speed(tmp_path):
    from stoch2_policy.schedule import Interpolated
    with pytest.raises(ScheduleError, match="interpolated entry 2.5 m/s is not between 1 and 2"):
        _interpolated(tmp_path, {2.5: Interpolated(1.0, 2.0, 0.3)})
    with pytest.raises(ScheduleError, match="interpolated entry 2 m/s is also a trained speed"):
        _interpolated(tmp_path, {2.0: Interpolated(1.0, 2.0, 0.3)})
    assert not (tmp_path / "mixed.schedule.json").exists()  # nothing half-written


DOCS = Path(__file__).parents[1] / "docs" / "study"
V2_LONG = DOCS / "ablations" / "long_episodes" / "picks" / "spine_v2.0_long_seed0.pt"
V2_RATES = DOCS / "policies" / "rates" / "spine7_v2.0.pt"  # takes the body rates


def _ensemble(tmp_path, members, name="ens.schedule.json"):
    folder = policy_path("spine").parent / "spine_speeds"
    files = {1.0: str(folder / "v1.pt"), 2.0: tuple(str(m) for m in members)}
    return write_schedule(tmp_path / name, files)


def test_an_ensemble_entry_is_the_mean_of_its_members_outputs(tmp_path):
    from stoch2_policy.schedule import Ensemble, read_entries
    v2 = policy_path("spine").parent / "spine_speeds" / "v2.pt"
    path = _ensemble(tmp_path, [v2, V2_LONG])
    assert json.loads(path.read_text())["policies"]["2"] == [str(v2), str(V2_LONG)]
    assert read_entries(path)[0][2.0] == (str(v2), str(V2_LONG))  # round trip
    schedule = read_schedule(path)
    entry = schedule.policies[2.0]
    assert isinstance(entry, Ensemble) and len(entry.members) == 2
    assert schedule.metadata["schedule"]["2"] == "mean of v2.pt, spine_v2.0_long_seed0.pt"
    assert schedule.active is entry  # the fastest, as for a single policy
    obs, extra, x = _after_steps(schedule, 20)
    with torch.no_grad():
        a, b = (m.actor(x).numpy() for m in entry.members)
        got = schedule._output(entry, obs, extra)
    assert got.dtype == np.float32 and not np.allclose(a, b)
    assert np.allclose(got, (a.astype(np.float64) + b) / 2.0, atol=1e-7)
    one = read_schedule(_ensemble(tmp_path, [v2], "one.schedule.json"))  # a list of one
    with torch.no_grad():
        assert np.array_equal(one._output(one.policies[2.0], obs, extra), a)


@pytest.mark.parametrize("members, message", [
    ([], "policies entry '2' is \\[\\], needs a file or a non-empty list"),
    (["v2.pt", "v2.pt"], "ensemble '2' lists a file twice"),
    (["v2.pt", 3], "needs a file or a non-empty list of files"),
    (["v2.pt", "v1.pt"], "v1.pt was trained at v_des 1 m/s, listed under 2.0"),
    (["v2.pt", str(V2_RATES)], "ensemble 2 m/s: .*spine7_v2.0.pt differs from its first "
                               "member in obs_names"),
])
def test_a_bad_ensemble_is_refused_naming_it(tmp_path, members, message):
    folder = policy_path("spine").parent / "spine_speeds"
    path = tmp_path / "bad.schedule.json"
    files = [str(folder / m) if isinstance(m, str) and m.startswith("v") else m
             for m in members]
    path.write_text(json.dumps({"format": "stoch2-schedule/1", "policies": {
        "1": str(folder / "v1.pt"), "2": files}}))
    with pytest.raises(ScheduleError, match=f"{path}: .*{message}"):
        read_schedule(path)


def test_the_schedule_choice_refuses_an_ensemble_as_one_file(tmp_path):
    from stoch2_analysis.schedule_choice import schedule_entries
    v2 = policy_path("spine").parent / "spine_speeds" / "v2.pt"
    path = _ensemble(tmp_path, [v2, V2_LONG])
    with pytest.raises(ValueError, match="at 2 m/s runs an ensemble \\(mean of v2.pt"):
        schedule_entries(str(path), [2.0], [str(v2)])


def test_release_keeps_an_ensemble_entry_when_it_rewrites_the_schedule(tmp_path, monkeypatch):
    import shutil

    from stoch2_policy import release as rel
    from stoch2_policy.schedule import Ensemble
    schedule = tmp_path / "spine_speeds.schedule.json"
    monkeypatch.setattr(rel, "policy_path", lambda name: schedule)
    rel.release(_fake_run(tmp_path / "a", "spine_lateral_v1.5"), "spine_speeds", True, 1.5)
    rel.release(_fake_run(tmp_path / "b", "spine_lateral"), "spine_speeds", True, 2.0)
    shutil.copyfile(tmp_path / "spine_speeds" / "v2.pt", tmp_path / "spine_speeds" / "v2b.pt")
    doc = json.loads(schedule.read_text())
    ensemble = ["spine_speeds/v2.pt", "spine_speeds/v2b.pt"]
    schedule.write_text(json.dumps({**doc, "policies": {**doc["policies"], "2": ensemble}}))
    rel.release(tmp_path / "a", "spine_speeds", True, 1.5)
    assert json.loads(schedule.read_text())["policies"] == {"1.5": "spine_speeds/v1.5.pt",
                                                            "2": ensemble}
    assert isinstance(read_schedule(schedule).policies[2.0], Ensemble)
