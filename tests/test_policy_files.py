"""Policy files: safe loading, clear errors, the recorded layout, Ctrl-C during training."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import torch

from stoch2_policy import action as A
from stoch2_policy.controllers import RELEASED_POLICIES, policy_path
from stoch2_policy.env import EnvConfig, Stoch2BoundEnv
from stoch2_policy.policy_file import (
    FORMAT,
    FORMAT_V1,
    PolicyFileError,
    export_policy,
    load_policy,
    read_policy,
    warm_start,
)
from stoch2_policy.ppo import ActorCritic


@pytest.fixture
def good(tmp_path):
    path = tmp_path / "good.pt"
    export_policy(ActorCritic(34, 5), path, {"spine": "active"})
    return path


def test_round_trip(good):
    actor, meta = read_policy(good)
    assert meta["obs_dim"] == 34 and meta["spine"] == "active"
    assert actor(torch.zeros(34)).shape == (5,)


def test_truncated_file_names_the_file(good, tmp_path):
    bad = tmp_path / "truncated.pt"
    bad.write_bytes(good.read_bytes()[:300])
    with pytest.raises(PolicyFileError, match="truncated.pt"):
        read_policy(bad)


def test_corrupt_file_names_the_file(tmp_path):
    bad = tmp_path / "garbage.pt"
    bad.write_bytes(os.urandom(2000))
    with pytest.raises(PolicyFileError, match="garbage.pt.*cannot be read"):
        read_policy(bad)


def test_pickled_code_is_refused(tmp_path):
    bad = tmp_path / "code.pt"
    torch.save({"format": FORMAT, "payload": np.dtype}, bad)  # not a plain tensor/container
    with pytest.raises(PolicyFileError, match="code.pt"):
        read_policy(bad)


def test_wrong_dimensions_are_named(good, tmp_path):
    blob = torch.load(good, weights_only=True)
    meta = json.loads(blob["metadata"])
    meta["obs_dim"] = 30
    blob["metadata"] = json.dumps(meta)
    bad = tmp_path / "dims.pt"
    torch.save(blob, bad)
    with pytest.raises(PolicyFileError, match="dims.pt: obs_dim is 30"):
        read_policy(bad)


def test_wrong_joint_order_is_named(good, tmp_path):
    blob = torch.load(good, weights_only=True)
    meta = json.loads(blob["metadata"])
    meta["joint_order"] = list(reversed(meta["joint_order"]))
    blob["metadata"] = json.dumps(meta)
    bad = tmp_path / "order.pt"
    torch.save(blob, bad)
    with pytest.raises(PolicyFileError, match="order.pt: joint_order"):
        read_policy(bad)


def _edited(src, dst, edit):
    """A copy of policy file `src` at `dst` with edit(metadata) applied."""
    blob = torch.load(src, weights_only=True)
    meta = json.loads(blob["metadata"])
    edit(meta)
    blob["metadata"] = json.dumps(meta)
    torch.save(blob, dst)
    return dst


def _set(key, index, value):
    def edit(meta):
        meta[key][index] = value
    return edit


def test_new_files_record_the_whole_layout(good):
    assert torch.load(good, weights_only=True)["format"] == FORMAT == "stoch2-policy/2"
    _, meta = read_policy(good)
    assert meta["obs_names"][10] == "dq.fl_hip_joint" and meta["obs_scales"][10] == 10.0
    assert meta["obs_names"][20] == "tau.fl_hip_joint" and meta["obs_scales"][20] == 7.0
    assert meta["obs_names"][30] == "quat.x" and meta["obs_scales"][30] == 1.0
    assert meta["action_names"] == list(A.ACTION_NAMES)
    # r in [0.150, 0.235] m, alpha in [-0.40, 0.40] rad, spine beta in [-0.26, 0.26] rad
    assert meta["action_low"] == pytest.approx([0.150, -0.40, 0.150, -0.40, -0.26])
    assert meta["action_high"] == pytest.approx([0.235, 0.40, 0.235, 0.40, 0.26])
    assert (meta["prior"], meta["residual_scale"], meta["generator"]) == ("scripted", 0.5, None)


def test_rhythm_file_records_its_generator_and_frequency_range(rhythm_policy):
    _, meta = read_policy(rhythm_policy)
    assert meta["obs_dim"] == 36 and meta["obs_names"][34:] == ["phase.sin", "phase.cos"]
    assert meta["action_names"][5:] == ["rhythm.frequency_hz", "rhythm.stride_scale"]
    assert meta["action_low"][5:] == [2.7, 0.5] and meta["action_high"][5:] == [10.8, 2.0]
    assert meta["generator"]["kind"] == "bound_rhythm/1"
    assert meta["generator"]["control_dt_s"] == 0.01 and meta["prior"] == "rhythm"


@pytest.mark.parametrize("edit, message", [
    (_set("obs_names", 30, "foo"), r"obs_names\[30\] is 'foo', this stack needs 'quat.x'"),
    (_set("obs_scales", 12, 5.0), r"obs_scales\[12\] is 5.0, this stack needs 10.0"),
    (_set("action_names", 4, "beta_deg"), r"action_names\[4\] is 'beta_deg'"),
    (_set("action_high", 0, 0.3), r"action_high\[0\] is 0.3, this stack needs 0.235"),
    (lambda meta: meta.pop("obs_scales"), "obs_scales is missing"),
    (lambda meta: meta.update(prior="cpg"), "prior is 'cpg'"),
])
def test_a_layout_this_stack_does_not_know_is_refused_naming_the_field(good, tmp_path, edit,
                                                                       message):
    bad = _edited(good, tmp_path / "layout.pt", edit)
    with pytest.raises(PolicyFileError, match="layout.pt: " + message):
        read_policy(bad)


@pytest.mark.parametrize("edit, message", [
    (_set("action_high", 5, 12.0), r"action_high\[5\] is 12.0, this stack needs 10.8"),
    (_set("obs_names", 34, "phase.cos"), r"obs_names\[34\] is 'phase.cos'"),
    (lambda meta: meta["generator"].update(kind="hopf"), "generator.kind is 'hopf'"),
    (lambda meta: meta.update(generator=None), "generator.kind is None"),
])
def test_a_rhythm_layout_this_stack_does_not_know_is_refused(rhythm_policy, tmp_path, edit,
                                                             message):
    bad = _edited(rhythm_policy, tmp_path / "rhythm_bad.pt", edit)
    with pytest.raises(PolicyFileError, match="rhythm_bad.pt: " + message):
        read_policy(bad)


@pytest.mark.parametrize("change, message", [
    (lambda blob: blob.pop("metadata"), "metadata missing or not JSON"),
    (lambda blob: blob.update(metadata="[1, 2]"), "metadata is not an object"),
    (lambda blob: blob.update(metadata=json.dumps({**json.loads(blob["metadata"]),
                                                   "hidden": [128, -1]})), "hidden is"),
    (lambda blob: blob.pop("state_dict"), "weights do not match"),
])
def test_broken_metadata_or_weights_are_named(good, tmp_path, change, message):
    blob = torch.load(good, weights_only=True)
    change(blob)
    torch.save(blob, tmp_path / "broken.pt")
    with pytest.raises(PolicyFileError, match="broken.pt: " + message):
        read_policy(tmp_path / "broken.pt")


def test_unknown_format_is_named(good, tmp_path):
    blob = torch.load(good, weights_only=True)
    torch.save({**blob, "format": "stoch2-policy/9"}, tmp_path / "future.pt")
    with pytest.raises(PolicyFileError, match="future.pt: format 'stoch2-policy/9'"):
        read_policy(tmp_path / "future.pt")


V1_RELEASES = ("spine", "rigid", "spine_cmd", "rigid_cmd")
RHYTHM_RELEASES = ("spine_rhythm", "rigid_rhythm", "spine_lateral", "rigid_lateral",
                   "spine16_lateral",
                   "spine_lateral_v1.5", "rigid_lateral_v1.5")


def test_every_released_file_has_its_layout_checked():
    assert set(V1_RELEASES) | set(RHYTHM_RELEASES) == set(RELEASED_POLICIES)


@pytest.mark.parametrize("name", V1_RELEASES)
def test_released_v1_files_load_as_the_layout_they_were_trained_with(name):
    controller = load_policy(policy_path(name))
    meta = controller.metadata
    assert meta["format"] == FORMAT_V1 and controller.prior.kind == "scripted"
    assert meta["obs_scales"][10] == 10.0 and meta["action_dim"] == 5


@pytest.mark.parametrize("name", RHYTHM_RELEASES)
def test_released_rhythm_files_say_their_layout(name):
    meta = load_policy(policy_path(name)).metadata
    assert meta["format"] != FORMAT_V1 and meta["prior"] == "rhythm"
    assert meta["obs_dim"] == 36 and meta["action_dim"] == 7
    assert meta["obs_names"][34:] == ["phase.sin", "phase.cos"]


def test_a_v1_file_with_other_observation_names_is_refused(tmp_path):
    bad = _edited(policy_path("spine"), tmp_path / "old.pt", _set("obs_names", 0, "q.hip"))
    with pytest.raises(PolicyFileError, match=r"old.pt: obs_names\[0\] is 'q.hip'"):
        read_policy(bad)


@pytest.mark.parametrize("model, settings, message", [
    ((34, 5), {"env_config": {"prior": "rhythm"}}, "obs_dim is 34, env_config .* gives 36"),
    ((36, 5), {"env_config": {"prior": "rhythm"}}, "action_dim is 5, env_config .* gives 7"),
    ((34, 5), {"env_config": {"gait_hz": 3}}, "env_config.gait_hz is not an EnvConfig field"),
    ((34, 5), {"gait": {"frequency_hz": 3.0}}, "metadata gait is"),
    ((34, 5), {"env_config": {"prior": "none"}, "residual_scale": 0.5}, "residual_scale"),
])
def test_export_refuses_a_model_or_metadata_its_env_config_does_not_fit(tmp_path, model,
                                                                       settings, message):
    with pytest.raises(ValueError, match=message):
        export_policy(ActorCritic(*model), tmp_path / "x.pt", settings)
    assert not (tmp_path / "x.pt").exists()


def test_warm_start_refuses_a_file_with_other_outputs(good):
    with pytest.raises(PolicyFileError, match="has 5 outputs, this run 7"):
        warm_start(ActorCritic(36, 7), good, None)


def test_rhythm_controller_advances_its_phase_per_act_and_reset_restarts_it(rhythm_policy):
    controller = load_policy(rhythm_policy)
    rng = np.random.default_rng(0)
    observations = rng.normal(0.0, 0.3, (40, 34)).astype(np.float32)

    def run():
        controller.reset()
        actions, hz = [], []
        for k, obs in enumerate(observations):
            actions.append(controller.act(obs, 0.01 * k))
            hz.append(controller.prior.frequency_hz)
        return np.array(actions), np.array(hz)

    first, hz = run()
    assert controller.prior.rhythm.phase_rad > 0.0 and np.ptp(hz) > 0.1  # f really varies
    # phi after 40 steps = sum of 2 pi f_k dt, wrapped
    assert controller.prior.rhythm.phase_rad == pytest.approx(
        (2 * np.pi * 0.01 * hz.sum()) % (2 * np.pi), abs=1e-9)
    again, _ = run()
    assert np.array_equal(first, again)


def test_env_and_in_process_controller_run_a_rhythm_policy_identically(rhythm_policy):
    from stoch2_analysis.evaluate import run_trial

    actor, _ = read_policy(rhythm_policy)
    env = Stoch2BoundEnv(**{**EnvConfig(prior="rhythm").__dict__})
    obs, _ = env.reset(seed=3)
    sim_config = env._sim.config
    x = [env._sim.state.base_position.copy()]
    for _ in range(150):
        with torch.no_grad():
            out = actor(torch.as_tensor(obs)).numpy()
        obs, *_ = env.step(out)
        x.append(env._sim.state.base_position.copy())
    env.close()
    ref = run_trial(sim_config, load_policy(rhythm_policy), 1.5)
    assert ref.base_position.shape == (151, 3)
    assert np.abs(np.array(x) - ref.base_position).max() <= 1e-9


def test_policy_node_refuses_a_file_whose_layout_it_does_not_know(good, tmp_path, capsys):
    from stoch2_policy import policy_node

    bad = _edited(good, tmp_path / "node_bad.pt", _set("obs_names", 30, "foo"))
    assert policy_node.main(["--ros-args", "-p", f"controller:={bad}"]) == 2
    assert "obs_names[30] is 'foo', this stack needs 'quat.x'" in capsys.readouterr().err


@pytest.mark.parametrize("envs", [1, 2])
def test_ctrl_c_during_training_leaves_a_usable_checkpoint(tmp_path, envs):
    cmd = [sys.executable, "-m", "stoch2_policy.train", "--steps", "100000", "--envs",
           str(envs), "--steps-per-env", "128", "--eval-every", "1000", "--out", str(tmp_path)]
    # its own process group, signalled as a whole like a terminal's Ctrl-C (workers too)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    ckpt = tmp_path / "checkpoint.pt"
    deadline = time.time() + 60
    while not ckpt.exists() and time.time() < deadline:
        time.sleep(0.2)
    assert ckpt.exists()
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err.decode()[-500:]
    state = torch.load(ckpt, weights_only=True)
    assert state["env_steps"] >= 128
    read_policy(tmp_path / "policy.pt")


def test_a_start_up_wait_takes_ctrl_c_as_a_flag_and_raises_outside_rclpy():
    import threading

    from stoch2_sim.ros_node import wait_until

    assert wait_until(lambda: True, 0.0) and not wait_until(lambda: False, 0.1)
    before = signal.getsignal(signal.SIGINT)
    polls = []

    def ready():
        polls.append(time.monotonic())
        return False

    threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT)).start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        wait_until(ready, 30.0)
    assert time.monotonic() - start < 5.0 and len(polls) > 2  # polled, then stopped by it
    assert signal.getsignal(signal.SIGINT) is before  # the handler it replaced is back


def test_the_policy_node_waits_for_its_command_readers_then_says_it_answers_anyway():
    cmd = [sys.executable, "-m", "stoch2_policy.policy_node", "--ros-args", "-p",
           "driver_node:=''", "-p", "wait_command_readers:=2", "-p", "wait_command_readers_s:=1.0"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        out, seen = "", time.time() + 60
        while "answering anyway" not in out and time.time() < seen and proc.poll() is None:
            out += proc.stdout.readline()
        assert "/joint_commands has 0 readers after 1.0 s, not 2: answering anyway" in out, out
        assert proc.poll() is None  # and it runs on
    finally:
        proc.send_signal(signal.SIGINT)  # right after the warning: the start-up's last gap
        try:
            proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:  # a hung node must not answer later tests' states
            proc.kill()
            proc.communicate()
            raise
    assert proc.returncode == 0


def test_ctrl_c_while_the_policy_node_waits_for_its_driver_exits_cleanly():
    import select

    cmd = [sys.executable, "-m", "stoch2_policy.policy_node", "--ros-args",
           "-p", "driver_node:=no_such_driver", "-p", "driver_wait_s:=60.0"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen, deadline = "", time.time() + 60
    while "controller scripted" not in seen and time.time() < deadline:  # built, now waiting
        if select.select([proc.stderr], [], [], 0.5)[0]:
            seen += proc.stderr.readline()
    assert "controller scripted" in seen, seen
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, seen + err
    assert "interrupted while starting" in err and "Traceback" not in seen + err


def _spin_with_a_signal(monkeypatch, sig: int, during: str) -> tuple[object, list]:
    """policy_node._spin on a stand-in node whose start-up step `during` sends `sig` to this
    process, with handlers that fail the test if the signal reaches them; returns the node
    and the caught lists the spin was handed."""
    from stoch2_policy import policy_node as P

    class Node:
        rt_priority = 0
        steps: list = []

        def check_driver(self):
            self.steps.append("check_driver")
            if during == "check_driver":
                os.kill(os.getpid(), sig)

        def wait_for_command_readers(self):
            self.steps.append("wait_for_command_readers")
            if during == "wait_for_command_readers":  # after the wait's own handlers went
                os.kill(os.getpid(), sig)

    def unexpected(signum, frame):
        raise AssertionError("the signal reached the handler from before the node's spin")

    seen: list = []
    monkeypatch.setattr(P, "spin_until_signal",
                        lambda node, caught=None: seen.append(list(caught or [])))
    before = {s: signal.signal(s, unexpected) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        node = Node()
        P._spin(node)
    finally:
        for s, handler in before.items():
            signal.signal(s, handler)
    return node, seen


def test_a_signal_between_the_policy_nodes_start_up_steps_ends_its_spin_without_raising(
        monkeypatch):
    """A Ctrl-C right after the readers' wait (the gap where "answering anyway" is logged)
    is a flag the spin sees at once, not a KeyboardInterrupt thrown into rclpy's executor
    set-up (once a node so interrupted ran on instead of stopping)."""
    node, seen = _spin_with_a_signal(monkeypatch, signal.SIGINT, "wait_for_command_readers")
    assert node.steps == ["check_driver", "wait_for_command_readers"]
    assert seen == [[signal.SIGINT]]


def test_a_signal_during_the_driver_check_skips_the_readers_wait(monkeypatch):
    node, seen = _spin_with_a_signal(monkeypatch, signal.SIGTERM, "check_driver")
    assert node.steps == ["check_driver"] and seen == [[signal.SIGTERM]]
