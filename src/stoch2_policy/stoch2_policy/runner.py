"""The training loop: workers roll out, PPO updates, checks run, the run is logged and saved.

Two schedules of an iteration (TrainConfig.overlap):

- overlap=False: strictly on-policy. The workers roll out with the weights broadcast at the
  iteration's start; the main process then updates while they wait.
- overlap=True: as soon as a rollout is collected, the next one starts on the same
  weights, and the main process updates while the workers run it. Each rollout after the
  first therefore ran on the weights of one update before the ones its update starts
  from. The update corrects for that with the decoupled PPO loss (stoch2_policy.ppo,
  PPO.update): the ratio is clipped against the update's starting policy and each sample
  is weighted by pi_start / pi_behaviour, using the log-probabilities the workers
  recorded as they sampled. With one update of lag these weights stay near 1.
  docs/training.md compares the learning curves of the two schedules, 3 seeds each.

A periodic check needs the workers: a rollout in flight is collected first (and used by
the next iteration), so the check runs the weights of the update just made.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from stoch2_policy.checks import (
    CHECK_FIELDS,
    CHECK_SECONDS,
    check_commands,
    check_score,
    summarize_check,
)
from stoch2_policy.controllers import policy_path
from stoch2_policy.policy_file import export_policy, gait_metadata, warm_start
from stoch2_policy.ppo import PPO, ActorCritic
from stoch2_policy.storage import RolloutStorage
from stoch2_policy.train_config import TrainConfig
from stoch2_policy.workers import RolloutWorkers, actor_weights
from stoch2_sim import robot as R

CURVE_FIELDS = ("update", "env_steps", "wall_s", "env_steps_per_s", "episode_return",
                "episode_length", "speed_mps", "energy_j_per_step", "reward_velocity",
                "reward_energy", *CHECK_FIELDS, "loss_policy", "loss_value", "approx_kl",
                "rollout_s", "update_s", "check_s", "inference_us_per_step", "lag_weight_mean",
                "lag_weight_capped")
ADDED_SETTINGS = {"overlap": False, "check_seconds": CHECK_SECONDS, "env.w_pitch": 0.0,
                  "env.terminate_pitch_deg": R.FALL_PITCH_DEG,
                  "env.terminate_roll_deg": R.FALL_ROLL_DEG, "env.observe_rates": False,
                  "ppo.value_norm": False, "critic_warmup_mc": False}
"""Settings added after runs were saved, with the value those runs trained with."""


def read_checkpoint(path: Path) -> dict:
    """A run's checkpoint as saved; ValueError naming the file when it cannot be read."""
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:
        raise ValueError(f"checkpoint {path}: cannot be read ({exc.__class__.__name__})") from exc


def load_checkpoint(path: Path, config: TrainConfig, ppo: PPO) -> dict:
    """Restore a run; ValueError naming the file and the first differing setting."""
    ckpt = read_checkpoint(path)
    saved, mine = {**ADDED_SETTINGS, **_flat(json.loads(ckpt["config"]))}, config.comparable()
    for key, value in _flat(mine).items():
        if saved.get(key) != value:
            raise ValueError(f"checkpoint {path} was trained with {key}="
                             f"{saved.get(key)!r}, this run has {key}={value!r}")
    ppo.model.load_state_dict(ckpt["model"])
    ppo.optimizer.load_state_dict(ckpt["optimizer"])
    return {"env_steps": int(ckpt["env_steps"]), "update": int(ckpt["update"]),
            "wall_s": float(ckpt["wall_s"]), "first_target": ckpt.get("first_target", ""),
            "init_from": ckpt.get("init_from", ""),
            "best_score": float(ckpt.get("best_score", float("inf")))}


def _flat(d: dict, prefix: str = "") -> dict:
    """Nested settings as {"ppo.lr": ..., "env.spine": ...}."""
    out = {}
    for key, value in d.items():
        if isinstance(value, dict):
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def save_checkpoint(path: Path, config: TrainConfig, ppo: PPO, progress: dict) -> None:
    """Write the checkpoint atomically (a Ctrl-C mid-write leaves the old one)."""
    tmp = path.with_suffix(".tmp")
    torch.save({"config": json.dumps(config.comparable()), "model": ppo.model.state_dict(),
                "optimizer": ppo.optimizer.state_dict(), **progress}, tmp)
    os.replace(tmp, path)


def git_commit() -> str:
    """The commit of the code that runs (or "unknown")."""
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              check=True, cwd=Path(__file__).parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


class Runner:
    """One training run in folder `out`: checkpoint.pt, curve.csv, tb/, checks/, and at
    the end policy.pt, policy_best.pt, provenance.json and curve.png.

    policy_best.pt is the policy at the periodic check with the smallest speed error and
    no fall (its metadata says which check, under "selected"); policy.pt is the last;
    checks/u<update>.pt keeps the checkpoint of every periodic check."""

    def __init__(self, config: TrainConfig, out: Path, resume: bool = False,
                 in_process: bool | None = None):
        out.mkdir(parents=True, exist_ok=True)
        self.config, self.out = config, out
        self.commit = git_commit()  # the code that trains, taken at the start
        torch.manual_seed(config.seed)
        torch.set_num_threads(1)
        self.model = ActorCritic(config.env.obs_dim, config.env.action_dim,
                                 init_log_std=config.ppo.init_log_std,
                                 value_norm=config.ppo.value_norm)
        self.progress = {"env_steps": 0, "update": 0, "wall_s": 0.0, "first_target": "",
                         "init_from": "", "best_score": float("inf")}
        resuming = resume and (out / "checkpoint.pt").exists()
        if config.init_from and not resuming:
            command_range = ((config.env.v_des_min, config.env.v_des_max)
                             if config.env.speed_command else None)
            meta = warm_start(self.model, policy_path(config.init_from), command_range,
                              config.env.obs_names, config.env.action_names)
            self.progress["init_from"] = json.dumps(_init_record(config.init_from, meta))
        self.ppo = PPO(self.model, config.ppo)
        if resuming:
            self.progress = load_checkpoint(out / "checkpoint.pt", config, self.ppo)
        self._open_logs(new=not resuming)
        if in_process is None:  # an overlapped rollout needs a process of its own
            in_process = config.envs == 1 and not config.overlap
        if in_process and config.overlap:
            raise ValueError("overlap=True needs worker processes (in_process=False)")
        self.workers = RolloutWorkers(config.env, config.envs,
                                      config.seed + self.progress["update"], in_process=in_process)
        self._collected: list[dict] | None = None  # a rollout a check collected early
        self._sent_at_update = 0  # the update whose weights the rollout in flight runs

    def _start_rollout(self) -> None:
        self._sent_at_update = self.progress["update"]
        self.workers.start_rollout(actor_weights(self.model), self.config.ppo.steps_per_env)

    def _take_rollout(self) -> tuple[RolloutStorage, bool]:
        """The next rollout (started now if none is in flight), and whether it ran on the
        weights of an earlier update than the current one."""
        if self._collected is None and not self.workers.in_flight:
            self._start_rollout()
        results, self._collected = self._collected or self.workers.collect(), None
        return (RolloutStorage.from_workers(results),
                self._sent_at_update != self.progress["update"])

    def _open_logs(self, new: bool) -> None:
        from torch.utils.tensorboard import SummaryWriter

        if not new:  # rows after the checkpoint (a kill between the two writes) go
            _truncate_curve(self.out / "curve.csv", self.progress["update"])
        self._curve_file = (self.out / "curve.csv").open("w" if new else "a", newline="")
        self._curve = csv.DictWriter(self._curve_file, fieldnames=CURVE_FIELDS)
        if new:
            self._curve.writeheader()
        self._tb = SummaryWriter(str(self.out / "tb"))

    def iterate(self) -> dict:
        """One rollout on every worker and one PPO update; returns the curve row."""
        cfg, progress = self.config, self.progress
        t0 = time.perf_counter()
        rollout, lagged = self._take_rollout()
        if cfg.overlap and progress["env_steps"] + rollout.steps < cfg.steps:
            self._start_rollout()  # runs while this update does
        t1 = time.perf_counter()
        warmup = progress["update"] < cfg.critic_warmup
        lam = 1.0 if warmup and cfg.critic_warmup_mc else cfg.ppo.gae_lambda
        batch = rollout.batch(self.ppo.value, cfg.ppo.gamma, lam)
        if lagged:  # PPO.update weighs it against the policy it starts from
            batch["behaviour_log_probs"] = rollout.behaviour_log_probs.reshape(-1)
        losses = self.ppo.update(batch, critic_only=warmup)
        t2 = time.perf_counter()
        progress["update"] += 1
        progress["env_steps"] += rollout.steps
        return {"update": progress["update"], "env_steps": progress["env_steps"],
                "env_steps_per_s": round(rollout.steps / (t2 - t0), 1),
                "episode_return": _mean(rollout.done_returns),
                "episode_length": _mean(rollout.done_lengths),
                "speed_mps": float(rollout.speed.mean()),
                "energy_j_per_step": float(rollout.energy.mean()),
                "reward_velocity": float(rollout.r_vel.mean()),
                "reward_energy": float(rollout.r_energy.mean()),
                "loss_policy": losses["loss/policy"], "loss_value": losses["loss/value"],
                "approx_kl": losses["approx_kl"], "rollout_s": round(t1 - t0, 4),
                "update_s": round(t2 - t1, 4),
                "inference_us_per_step": round(1e6 * rollout.inference_s / rollout.steps, 2),
                **{k: losses[k] for k in ("lag_weight_mean", "lag_weight_capped") if k in losses}}

    def check(self) -> dict:
        """The periodic deterministic check (curve fields; "reached": target met)."""
        env = self.config.env
        if self.workers.in_flight:
            self._collected = self.workers.collect()
        results = self.workers.check(actor_weights(self.model), self.config.check_seconds,
                                     check_commands(env.v_des, env.speed_command))
        return summarize_check(results, env.v_des, env.speed_command)

    def _record_check(self, row: dict) -> None:
        t0 = time.perf_counter()
        check = self.check()
        row.update({k: v for k, v in check.items() if k != "reached"})
        progress = self.progress
        if check["reached"] and not progress["first_target"]:
            progress["first_target"] = json.dumps({"env_steps": progress["env_steps"],
                                                   "wall_s": progress["wall_s"]})
        score = check_score(row, self.config.env.v_des)
        if score < progress["best_score"]:
            progress["best_score"] = score
            best = {"update": progress["update"], "env_steps": progress["env_steps"],
                    "score": score, **{k: row.get(k, "") for k in CHECK_FIELDS}}
            export_policy(self.model, self.out / "policy_best.pt",
                          {**self.provenance(False), "selected": best})
        row["check_s"] = round(time.perf_counter() - t0, 3)

    def learn(self, log_progress: bool = True) -> dict:
        """Train to config.steps (or a stop request); returns the provenance."""
        from tqdm import tqdm

        cfg, progress = self.config, self.progress
        bar = tqdm(total=cfg.steps, initial=progress["env_steps"], unit="step",
                   desc=f"PPO {cfg.env.spine}", dynamic_ncols=True, mininterval=2.0,
                   disable=not log_progress)
        start = time.time() - progress["wall_s"]
        stop = _stop_requests()
        try:
            while progress["env_steps"] < cfg.steps and not stop:
                row = self.iterate()
                progress["wall_s"] = time.time() - start
                checked = cfg.eval_every > 0 and progress["update"] % cfg.eval_every == 0
                if checked:
                    self._record_check(row)
                row["wall_s"] = round(time.time() - start, 1)
                self._log(row, checked)
                bar.update(row["env_steps"] - bar.n)
                bar.set_postfix(speed=f"{row['speed_mps']:.2f}", ret=f"{row['episode_return']:.1f}",
                                eval=row.get("eval_speed_mps", row.get("eval_track_error_mps", "")))
            progress["wall_s"] = time.time() - start
        finally:
            bar.close()
            self.close()
        return self.finish(interrupted=bool(stop))

    def _log(self, row: dict, checked: bool) -> None:
        self._curve.writerow(row)
        self._curve_file.flush()
        for key, value in row.items():
            if isinstance(value, float):
                self._tb.add_scalar(f"train/{key}", value, self.progress["env_steps"])
        save_checkpoint(self.out / "checkpoint.pt", self.config, self.ppo, self.progress)
        if checked:
            (self.out / "checks").mkdir(exist_ok=True)  # for stoch2_policy.pick
            shutil.copyfile(self.out / "checkpoint.pt",
                            self.out / "checks" / f"u{self.progress['update']}.pt")

    def close(self) -> None:
        """Stop the workers and close the logs (idempotent)."""
        self.workers.close()
        self._tb.close()
        self._curve_file.close()

    def provenance(self, interrupted: bool) -> dict:
        """Where the policy came from: settings, code, seed, budget, machine."""
        cfg, progress, env = self.config, self.progress, self.config.env
        out = {"spine": env.spine, "v_des": env.v_des, "prior": env.prior,
               "residual_scale": env.residual_scale if env.prior_gait() else 0.0,
               "gait": gait_metadata(env.prior_gait()), "train_config": asdict(cfg),
               "env_config": asdict(env), "commit": self.commit, "seed": cfg.seed,
               "env_steps": progress["env_steps"], "wall_s": round(progress["wall_s"], 1),
               "cores": os.cpu_count(), "workers": cfg.envs,
               "machine": platform.processor() or platform.machine(),
               "first_reached_v_des": json.loads(progress["first_target"] or "null"),
               "interrupted": interrupted}
        out["train_config"]["init_from"] = portable_path(cfg.init_from)
        if progress["init_from"]:
            record = json.loads(progress["init_from"])
            out["init_from"] = {**record, "policy": portable_path(record["policy"])}
        return out

    def finish(self, interrupted: bool) -> dict:
        """Export policy.pt, write provenance.json and curve.png; returns the provenance."""
        if interrupted:
            print(f"\ninterrupted: checkpoint saved at {self.progress['env_steps']} steps",
                  file=sys.stderr)
        provenance = self.provenance(interrupted)
        export_policy(self.model, self.out / "policy.pt", provenance)
        (self.out / "provenance.json").write_text(json.dumps(provenance, indent=2) + "\n")
        from stoch2_policy.curves import plot_curve

        plot_curve(self.out / "curve.csv", self.out / "curve.png")
        return provenance


def _truncate_curve(path: Path, last_update: int) -> None:
    """Keep the curve's rows up to `last_update` (rewritten only when some go)."""
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    kept = [r for r in rows if int(r["update"]) <= last_update]
    if len(kept) < len(rows):
        with path.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=CURVE_FIELDS, extrasaction="ignore")
            writer.writeheader()
            writer.writerows(kept)


def train(config: TrainConfig, out: Path, resume: bool = False) -> dict:
    """Run PPO to config.steps; returns the provenance (see Runner)."""
    return Runner(config, out, resume).learn()


def _stop_requests() -> list[int]:
    """SIGINT/SIGTERM set a flag that the loop checks between updates (no exception lands
    inside a checkpoint write or a logger's lock); a second Ctrl-C stops at once."""
    caught: list[int] = []

    def handler(signum, frame) -> None:
        caught.append(signum)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        print("\nstopping after this rollout (Ctrl-C again to abort)", file=sys.stderr)

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, handler)
    return caught


def portable_path(path: str) -> str:
    """A file under the working directory (the clone a run trains in) as a path relative to
    it, so that provenance reads the same on every clone; anything else as given. A sweep
    hands its runs absolute paths, which its workers need, not its records."""
    if not path or not Path(path).is_absolute():
        return path
    try:
        return str(Path(path).relative_to(Path.cwd()))
    except ValueError:
        return path


def _init_record(name: str, meta: dict) -> dict:
    """Which policy a warm-started run began from (the checkpoint keeps it across resumes)."""
    keys = ("commit", "seed", "env_steps", "wall_s", "spine", "v_des")
    return {"policy": name, **{k: meta.get(k) for k in keys}}


def _mean(values: list) -> float:
    return float(np.mean(values)) if values else float("nan")
