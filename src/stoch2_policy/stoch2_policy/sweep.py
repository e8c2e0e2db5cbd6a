"""Sweeps of training runs on Ray: a grid of settings, one ordinary training run per point.

    python -m stoch2_policy.sweep config/sweeps/seeds.yaml              # this machine
    python -m stoch2_policy.sweep FILE.yaml --address 10.0.0.5:6379      # a Ray cluster

The file names the settings every run shares (`settings:`) and the grid (`grid:`, a
list of values per setting; the runs are every combination). `points:` (a list of
mappings of settings) adds explicit points that vary together, e.g. each seed with its
own parent policy; the runs are then every grid combination with every point. A
point's `name` (not a setting) names its runs' folders instead of its values. Setting
names are those of stoch2_policy.train_config (`spine`, `seed`, `v_des`, `steps`, `envs`,
`ppo.lr`, ...).

Each run is a Ray task that asks for `envs` CPUs and runs `python -m stoch2_policy.train`
in its own folder OUT/<run name> (checkpoint, curve, provenance, policy). Ray tasks, not
Ray Tune trials: the runs need no search or early stopping, and each is already a
complete, resumable training run; a task adds nothing on top of it. Invoked again, the
sweep skips finished runs and resumes the others from their checkpoints. At the end it
writes OUT/sweep.md and sweep.csv (one row per run) and OUT/curves.png.

On a cluster, OUT must be a folder every node sees at the same path (a shared file
system), and every node needs this workspace installed at the same path.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import socket
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

from stoch2_policy.train_config import SettingError, TrainConfig, apply_settings

FILE_KEYS = ("settings", "grid", "points", "out")


@dataclass(frozen=True)
class Run:
    """One point of the grid."""

    name: str
    settings: dict  # by setting name: the file's settings with the grid point's values
    point: dict  # the grid values of this run
    cpus: int
    steps: int


def load_sweep(path: Path) -> tuple[list[Run], Path | None]:
    """Runs of a sweep file and its `out` (if given); SettingError naming what is wrong."""
    try:
        spec = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise SettingError(f"sweep file {path}: cannot be read ({exc})") from exc
    unknown = sorted(set(spec) - set(FILE_KEYS))
    if unknown:
        raise SettingError(f"sweep file {path}: unknown key {unknown[0]!r} "
                           f"(known: {', '.join(FILE_KEYS)})")
    grid = spec.get("grid") or {}
    for name, values in grid.items():
        if not isinstance(values, list) or not values:
            raise SettingError(f"sweep file {path}: grid setting {name!r} needs a non-empty list")
    points = spec.get("points")
    if points is None:
        points = [{}]
    elif not (isinstance(points, list) and points
              and all(isinstance(p, dict) and p for p in points)):
        raise SettingError(f"sweep file {path}: points needs a list of non-empty mappings of "
                           "settings")
    runs = [_run(spec.get("settings") or {}, dict(zip(grid, combo, strict=True)), path, point)
            for combo in itertools.product(*grid.values()) for point in points]
    names = [run.name for run in runs]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise SettingError(f"sweep file {path}: two runs would share the folder {twice[0]!r}")
    out = Path(spec["out"]) if spec.get("out") else None
    return runs, out


def _run(settings: dict, combo: dict, path: Path, extra: dict | None = None) -> Run:
    extra = dict(extra or {})
    label = extra.pop("name", None)
    point = {**combo, **extra}
    merged = {**settings, **point}
    parent = merged.get("init_from")
    if parent and Path(str(parent)).is_file():  # a file: the same one from any worker's cwd
        merged["init_from"] = str(Path(str(parent)).resolve())
    try:
        config = apply_settings(TrainConfig(envs=1), merged)
    except SettingError as exc:
        raise SettingError(f"sweep file {path}: {exc}") from exc
    merged.setdefault("envs", 1)
    shown = {**combo, "name": label} if label is not None else point
    name = "_".join(f"{v}" if k == "name" else f"{k}-{v}" for k, v in shown.items()) or "run"
    return Run(name=name.replace("/", "-").replace(" ", ""), settings=merged, point=point,
               cpus=config.envs, steps=config.steps)


def run_status(folder: Path, steps: int) -> str:
    """'finished', 'interrupted' (a checkpoint to resume from) or 'new'."""
    provenance = folder / "provenance.json"
    if provenance.is_file():
        p = json.loads(provenance.read_text())
        if not p.get("interrupted") and p.get("env_steps", 0) >= steps:
            return "finished"
    return "interrupted" if (folder / "checkpoint.pt").is_file() else "new"


def train_command(folder: Path) -> list[str]:
    """The training run of a sweep folder (resuming it where it has a checkpoint)."""
    return [sys.executable, "-m", "stoch2_policy.train", "--config",
            str(folder / "settings.json"), "--out", str(folder), "--resume"]


def _die_with_parent() -> None:
    """In the training process: SIGTERM it when its Ray worker dies (Linux), so a killed
    sweep leaves no orphan; the trainer saves its checkpoint and stops."""
    import contextlib
    import ctypes
    import signal

    with contextlib.suppress(OSError):  # not Linux: the trainer may outlive its worker
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def execute(folder: str) -> dict:
    """Body of a Ray task: run the training of `folder`; returns its exit code."""
    import subprocess

    folder_path = Path(folder)
    with (folder_path / "train.log").open("a") as log:
        rc = subprocess.call(train_command(folder_path), stdout=log, stderr=subprocess.STDOUT,
                             preexec_fn=_die_with_parent,
                             env={**os.environ, "TQDM_MININTERVAL": "30"})
    return {"folder": folder, "rc": rc, "host": socket.gethostname()}


def check_address(address: str, timeout_s: float = 3.0) -> None:
    """SettingError unless a TCP connection to HOST:PORT opens (before Ray tries)."""
    host, sep, port = address.rpartition(":")
    if not sep or not host or not port.isdigit():
        raise SettingError(f"--address {address!r}: expected HOST:PORT")
    try:
        with socket.create_connection((host, int(port)), timeout=timeout_s):
            pass
    except OSError as exc:
        raise SettingError(f"--address {address}: cannot reach a Ray cluster there "
                           f"({exc.strerror or exc})") from exc


def start_ray(address: str | None, cpus: int, home: Path):
    """Join the cluster at `address`, or start Ray on this machine with `cpus` CPUs,
    bound to 127.0.0.1, without dashboard, usage statistics or cloud-metadata probes
    (Ray skips them when its HOME holds a ray_bootstrap_config.yaml).

    Loopback only: Ray replaces a node address of 127.0.0.1 by the machine's external
    one and its servers then listen on every interface, unless Ray is in its
    single-machine mode (RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0), where the node address
    is 127.0.0.1 and GCS, raylet and workers listen there alone. RuntimeError if Ray
    came up on another address."""
    import logging

    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    if address:
        import ray
        from ray._private import ray_constants

        os.environ.pop(LOCAL_ONLY_ENV, None)  # a cluster: its own addresses
        ray_constants.ENABLE_RAY_CLUSTER = True
        check_address(address)
        return ray.init(address=address, logging_level=logging.WARNING,
                        runtime_env={"env_vars": {"RAY_USAGE_STATS_ENABLED": "0"}})
    os.environ[LOCAL_ONLY_ENV] = "0"  # read by ray_constants at import, and by Ray's children
    import ray
    from ray._private import ray_constants

    ray_constants.ENABLE_RAY_CLUSTER = False  # in case ray was imported before
    context = _start_local(ray, cpus, home)
    node_ip = ray.util.get_node_ip_address()
    if node_ip != LOOPBACK:
        ray.shutdown()
        raise RuntimeError(f"local Ray came up on {node_ip}, not {LOOPBACK}: refusing to run")
    return context


LOOPBACK = "127.0.0.1"
LOCAL_ONLY_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"


def _start_local(ray, cpus: int, home: Path):
    import logging

    home.mkdir(parents=True, exist_ok=True)
    (home / "ray_bootstrap_config.yaml").write_text(
        "# Present so that Ray's head does not probe cloud metadata services at start.\n")
    saved = os.environ.get("HOME")
    os.environ["HOME"] = str(home)
    try:
        return ray.init(num_cpus=cpus, include_dashboard=False, _node_ip_address=LOOPBACK,
                        logging_level=logging.WARNING, log_to_driver=False)
    finally:
        if saved is not None:
            os.environ["HOME"] = saved


def ray_home() -> Path:
    """HOME of the local Ray head: one per user, so that every sweep (also several in one
    process, which share Ray's authentication token) finds the same token there."""
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return cache / "stoch2" / "ray_home"


def check_cpus(runs: list[Run], available: float, where: str) -> None:
    """SettingError naming the run and its `envs` if one asks for more CPUs than exist."""
    for run in runs:
        if run.cpus > available:
            raise SettingError(f"run {run.name}: envs={run.cpus} asks for more CPUs than "
                               f"{where} has ({available:g})")


def _steps_done(folder: Path) -> int:
    from stoch2_policy.curves import read_curve

    rows = read_curve(folder / "curve.csv")
    return int(rows[-1]["env_steps"]) if rows else 0


def launch(runs: list[Run], out: Path, ray_module, log=print) -> dict[str, dict]:
    """Run every unfinished run as a Ray task; returns {name: result} of those launched."""
    from tqdm import tqdm

    task = ray_module.remote(execute)
    pending = {}
    for run in runs:
        folder = out / run.name
        status = run_status(folder, run.steps)
        if status == "finished":
            log(f"{run.name}: finished, skipped")
            continue
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "settings.json").write_text(json.dumps(run.settings, indent=2) + "\n")
        log(f"{run.name}: {'resuming' if status == 'interrupted' else 'starting'}")
        pending[task.options(num_cpus=run.cpus).remote(str(folder))] = run
    total = sum(r.steps for r in pending.values())
    results = {}
    with tqdm(total=total, unit="step", desc="sweep", dynamic_ncols=True,
              disable=not pending) as bar:
        while pending:
            done, _ = ray_module.wait(list(pending), num_returns=1, timeout=5.0)
            for ref in done:
                results[pending.pop(ref).name] = ray_module.get(ref)
            finished = sum(r.steps for r in runs if r.name in results)
            running = sum(_steps_done(out / r.name) for r in pending.values())
            bar.update(min(total, finished + running) - bar.n)
            bar.set_postfix(done=f"{len(results)}/{len(results) + len(pending)}")
    return results


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", type=Path, help="sweep file (YAML)")
    ap.add_argument("--out", type=Path, help="results folder (default: the file's out, or "
                    "runs/sweeps/<file name>)")
    ap.add_argument("--address", help="HOST:PORT of a running Ray cluster (default: start "
                    "Ray on this machine)")
    ap.add_argument("--cpus", type=int, default=os.cpu_count() or 1,
                    help="CPUs of the local Ray (default: all of this machine's)")
    a = ap.parse_args(argv)
    out = a.out or Path("runs/sweeps") / a.file.stem
    try:
        runs, file_out = load_sweep(a.file)
        out = (a.out or file_out or Path("runs/sweeps") / a.file.stem).resolve()
        return _sweep(runs, out, a.address, a.cpus)
    except SettingError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # the runs keep their checkpoints (each checkpoints per update)
        print(f"\ninterrupted: the same command resumes (finished runs are skipped, the "
              f"others resume from their checkpoints in {out})", file=sys.stderr)
        return 130


def _sweep(runs: list[Run], out: Path, address: str | None, cpus: int) -> int:
    from stoch2_policy.sweep_report import write_report

    todo = [r for r in runs if run_status(out / r.name, r.steps) != "finished"]
    if not address:
        check_cpus(runs, cpus, "this machine's Ray")
    if todo:
        ray = _ray_for(todo, out, address, cpus)
        try:
            results = launch(runs, out, ray)
        finally:
            ray.shutdown()
    else:
        results = {}
        for run in runs:
            print(f"{run.name}: finished, skipped")
    failed = [n for n, r in results.items() if r["rc"] != 0]
    for name in failed:
        print(f"{name}: training failed (exit {results[name]['rc']}), see "
              f"{out / name / 'train.log'}", file=sys.stderr)
    print(f"wrote {', '.join(str(p) for p in write_report(runs, out))}")
    return 1 if failed else 0


def _ray_for(runs: list[Run], out: Path, address: str | None, cpus: int):
    import ray

    t0 = time.time()
    start_ray(address, cpus, ray_home())
    if address:
        try:
            check_cpus(runs, ray.cluster_resources().get("CPU", 0), f"the cluster at {address}")
        except SettingError:
            ray.shutdown()
            raise
    print(f"Ray ready in {time.time() - t0:.1f} s: {ray.cluster_resources().get('CPU', 0):g} CPUs")
    return ray


if __name__ == "__main__":
    sys.exit(main())
