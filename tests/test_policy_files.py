"""Policy files: safe loading, clear errors, Ctrl-C during training, released policy."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import torch

from stoch2_policy.policy_file import FORMAT, PolicyFileError, export_policy, read_policy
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
