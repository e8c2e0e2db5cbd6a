"""Sweeps on a local Ray: a grid runs, writes its table, skips finished runs, resumes a
killed one; bad sweep files, too many cores and an unreachable cluster are clear errors."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from stoch2_policy.sweep import load_sweep, main, run_status
from stoch2_policy.train_config import SettingError

# Under pytest-xdist these tests share one worker: the first local Ray of a fresh machine
# writes the per-user authentication token (sweep.ray_home), which two heads starting at
# once could race for.
pytestmark = pytest.mark.xdist_group("ray")

TINY = {"envs": 1, "eval_every": 1, "check_seconds": 0.5, "ppo.steps_per_env": 128,
        "ppo.epochs": 1}


def _sweep_file(tmp_path: Path, settings: dict, grid: dict, name="sweep.yaml") -> Path:
    import yaml

    path = tmp_path / name
    path.write_text(yaml.safe_dump({"settings": settings, "grid": grid}))
    return path


def _tx_packets() -> int | None:
    """Packets sent on the default route's interface (None without one)."""
    route = Path("/proc/net/route").read_text().splitlines()[1:]
    iface = next((line.split()[0] for line in route if line.split()[1] == "00000000"), None)
    if iface is None:
        return None
    for line in Path("/proc/net/dev").read_text().splitlines():
        name, _, counters = line.partition(":")
        if name.strip() == iface:
            return int(counters.split()[9])
    return None


def _listening_ips() -> list[str]:
    """Addresses this process and its children (Ray's head and workers) listen on."""
    import psutil

    me = psutil.Process()
    pids = {me.pid} | {c.pid for c in me.children(recursive=True)}
    return [c.laddr.ip for c in psutil.net_connections(kind="inet")
            if c.status == psutil.CONN_LISTEN and c.pid in pids]


def test_sweep_runs_the_grid_writes_its_table_and_skips_finished_runs(tmp_path, capsys,
                                                                      monkeypatch):
    import stoch2_policy.sweep as sweep

    listening, start = [], sweep.start_ray

    def start_and_look(*args):  # every socket the local Ray listens on, once it is up
        context = start(*args)
        listening.extend(_listening_ips())
        return context

    monkeypatch.setattr(sweep, "start_ray", start_and_look)
    path = _sweep_file(tmp_path, {**TINY, "steps": 256}, {"seed": [1, 2]})
    out = tmp_path / "out"
    before = _tx_packets()
    assert main([str(path), "--out", str(out)]) == 0
    after = _tx_packets()
    if before is not None:  # Ray's start-up probes nothing off this machine
        assert after - before == 0
    assert listening and all(ip in ("127.0.0.1", "::ffff:127.0.0.1") for ip in listening), \
        listening  # GCS, raylet and workers on loopback only
    with (out / "sweep.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["run"] for r in rows] == ["seed-1", "seed-2"]
    assert all(r["status"] == "finished" and r["env_steps"] == "256" for r in rows)
    assert [json.loads(r["settings"])["seed"] for r in rows] == [1, 2]
    for name in ("seed-1", "seed-2"):
        provenance = json.loads((out / name / "provenance.json").read_text())
        assert provenance["env_steps"] == 256 and (out / name / "policy.pt").is_file()
    assert (out / "curves.png").stat().st_size > 0 and "seed-2" in (out / "sweep.md").read_text()
    capsys.readouterr()
    assert main([str(path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert printed.count("finished, skipped") == 2 and "Ray ready" not in printed


def _curve_updates(folder: Path) -> list[int]:
    with (folder / "curve.csv").open() as f:
        return [int(r["update"]) for r in csv.DictReader(f)]


def _trainers_of(folder: Path) -> list[int]:
    """Pids of live training processes writing to `folder`."""
    return [p.pid for p in psutil.process_iter(["cmdline"])
            if {"stoch2_policy.train", str(folder)} <= set(p.info["cmdline"] or ())]


UPDATES = 40  # enough that the run cannot end in the seconds its trainer takes to stop


def test_a_killed_sweep_resumes_its_run_from_the_checkpoint(tmp_path, capsys):
    path = _sweep_file(tmp_path, {**TINY, "steps": 128 * UPDATES, "eval_every": 4},
                       {"seed": [3]})
    out, folder = tmp_path / "out", tmp_path / "out" / "seed-3"
    proc = subprocess.Popen([sys.executable, "-m", "stoch2_policy.sweep", str(path), "--out",
                             str(out)], start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and not (
            (folder / "checkpoint.pt").is_file() and len(_curve_updates(folder)) >= 3):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    # the trainer gets SIGTERM when its Ray worker dies (which can take Ray a few seconds
    # after its driver is killed), saves its checkpoint and stops: no orphan is left
    killed = time.time()
    while _trainers_of(folder) and time.time() < killed + 60:
        time.sleep(0.2)
    assert not _trainers_of(folder), "the killed sweep's trainer is still running"
    stopped_s, done_before = time.time() - killed, len(_curve_updates(folder))
    assert run_status(folder, 128 * UPDATES) == "interrupted", (stopped_s, done_before)
    assert 3 <= done_before < UPDATES
    capsys.readouterr()
    assert main([str(path), "--out", str(out)]) == 0
    assert "seed-3: resuming" in capsys.readouterr().out
    assert _curve_updates(folder) == list(range(1, UPDATES + 1))  # continued, none repeated
    provenance = json.loads((folder / "provenance.json").read_text())
    assert provenance["env_steps"] == 128 * UPDATES and not provenance["interrupted"]


@pytest.mark.parametrize("grid, settings, match", [
    ({"seed": [1], "spin": ["active"]}, {}, r"unknown setting 'spin'"),
    ({"seed": []}, {}, r"grid setting 'seed' needs a non-empty list"),
    ({"seed": [1]}, {"ppo.lr": "fast"}, r"setting 'ppo.lr': 'fast' is not a valid float"),
])
def test_a_bad_sweep_file_names_the_setting_and_writes_nothing(tmp_path, capsys, grid,
                                                                settings, match):
    path = _sweep_file(tmp_path, settings, grid)
    with pytest.raises(SettingError, match=match):
        load_sweep(path)
    assert main([str(path), "--out", str(tmp_path / "out")]) == 2
    assert "error:" in capsys.readouterr().err and not (tmp_path / "out").exists()


def test_an_unknown_file_key_is_named(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("grids: {seed: [1]}\n")
    with pytest.raises(SettingError, match=r"unknown key 'grids'"):
        load_sweep(path)


def test_more_cores_than_ray_has_is_refused_before_anything_runs(tmp_path, capsys):
    path = _sweep_file(tmp_path, {**TINY, "steps": 256}, {"envs": [1, 8]})
    assert main([str(path), "--out", str(tmp_path / "out"), "--cpus", "2"]) == 2
    err = capsys.readouterr().err
    assert "run envs-8: envs=8 asks for more CPUs than this machine's Ray has (2)" in err
    assert not (tmp_path / "out").exists()


def test_an_unreachable_cluster_address_is_named(tmp_path, capsys):
    import socket

    with socket.socket() as s:  # a port on this machine that nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    path = _sweep_file(tmp_path, {**TINY, "steps": 256}, {"seed": [1]})
    assert main([str(path), "--out", str(tmp_path / "out"), "--address",
                 f"127.0.0.1:{port}"]) == 2
    err = capsys.readouterr().err
    assert f"--address 127.0.0.1:{port}: cannot reach a Ray cluster there" in err
    assert not (tmp_path / "out").exists()
    assert main([str(path), "--address", "nowhere"]) == 2
    assert "expected HOST:PORT" in capsys.readouterr().err


def test_points_vary_settings_together_and_name_their_folders(tmp_path):
    import yaml

    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({
        "settings": {**TINY, "steps": 256}, "grid": {"spine": ["active", "rigid"]},
        "points": [{"name": "s1", "seed": 1, "v_des": 1.0}, {"seed": 2, "v_des": 1.5}]}))
    runs, _ = load_sweep(path)
    assert [r.name for r in runs] == ["spine-active_s1", "spine-active_seed-2_v_des-1.5",
                                      "spine-rigid_s1", "spine-rigid_seed-2_v_des-1.5"]
    assert runs[2].settings["seed"] == 1 and runs[2].settings["v_des"] == 1.0
    assert "name" not in runs[0].settings
    for bad, match in (({"points": [{}]}, "points needs a list"),
                       ({"points": [{"seed": 1}, {"seed": 1}]}, "share the folder 'seed-1'"),
                       ({"points": [{"sed": 1}]}, "unknown setting 'sed'")):
        path.write_text(yaml.safe_dump({"settings": TINY, **bad}))
        with pytest.raises(SettingError, match=match):
            load_sweep(path)


def test_ctrl_c_says_how_to_resume_instead_of_a_traceback(tmp_path, capsys, monkeypatch):
    import stoch2_policy.sweep as S

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(S, "_sweep", interrupted)
    path = _sweep_file(tmp_path, {**TINY, "steps": 256}, {"seed": [1]})
    assert main([str(path), "--out", str(tmp_path / "out")]) == 130
    err = capsys.readouterr().err
    assert "interrupted: the same command resumes" in err and str(tmp_path / "out") in err


def test_the_repository_sweep_files_load_and_their_warm_starts_exist():
    """Every config/sweeps file names known settings, and a file it starts from is there
    (a released policy that moved would otherwise surface only when the sweep runs)."""
    from stoch2_policy.controllers import policy_path

    files = sorted((Path(__file__).parents[1] / "config" / "sweeps").glob("*.yaml"))
    assert files
    for path in files:
        runs, _ = load_sweep(path)
        for run in runs:
            start = run.settings.get("init_from")
            if start:
                assert policy_path(start).is_file(), f"{path.name}: {run.name}: {start}"
