"""Train a bound with PPO on parallel Stoch2Bound-v0 workers.

    python -m stoch2_policy.train --spine active --v-des 2.0 --steps 3000000 --envs 2 \
        --out runs/train_spine

One policy for all target speeds (the speed command is a 35th input), warm-started
from the released fixed-speed policy:

    python -m stoch2_policy.train --spine active --speed-command --sigma 0.5 \
        --init-from spine --steps 1500000 --envs 1 --out runs/train_spine_cmd
"""

from __future__ import annotations

import argparse
import csv
import json
import multiprocessing
import os
import platform
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

from stoch2_policy.action import ACTION_DIM
from stoch2_policy.controllers import policy_path
from stoch2_policy.env import EnvConfig, Stoch2BoundEnv
from stoch2_policy.policy_file import export_policy, gait_metadata, warm_start
from stoch2_policy.ppo import PPO, ActorCritic, PPOConfig, compute_gae

CURVE_FIELDS = ("update", "env_steps", "wall_s", "env_steps_per_s", "episode_return",
                "episode_length", "speed_mps", "energy_j_per_step", "reward_velocity",
                "reward_energy", "eval_speed_mps", "eval_track_error_mps", "eval_speeds",
                "loss_policy", "loss_value", "approx_kl")
EVAL_COMMANDS = (0.5, 1.5, 2.5)  # [m/s] commands a speed-conditioned run is evaluated at
TRACK_TARGET_MPS = 0.25  # a speed-conditioned run "reaches its target" at this mean error


@dataclass(frozen=True)
class TrainConfig:
    """One training run (the checkpoint records it; resume refuses a different one)."""

    spine: str = "active"
    v_des: float = 2.0  # [m/s]
    steps: int = 2_000_000  # total env steps
    envs: int = field(default_factory=lambda: os.cpu_count() or 1)
    seed: int = 0
    prior: str = "scripted"
    residual_scale: float = 0.5
    eval_every: int = 10  # updates between deterministic 5 s evaluations
    sigma: float = 1.0  # [m/s] width of the speed reward
    speed_command: bool = False  # one policy for [v_des_min, v_des_max], command as input
    v_des_min: float = 0.4  # [m/s]
    v_des_max: float = 2.6  # [m/s]
    init_from: str = ""  # released policy name or file to start the actor from
    critic_warmup: int = 0  # first updates fit only the critic (after init_from)
    ppo: PPOConfig = field(default_factory=PPOConfig)

    def env_config(self) -> EnvConfig:
        """The env settings of this run."""
        return EnvConfig(v_des=self.v_des, spine=self.spine, prior=self.prior,
                         residual_scale=self.residual_scale, sigma=self.sigma,
                         speed_command=self.speed_command, v_des_min=self.v_des_min,
                         v_des_max=self.v_des_max)


def _make_env(env_config: EnvConfig):
    def make() -> Stoch2BoundEnv:
        if multiprocessing.parent_process() is not None:  # a worker: the main process stops
            for sig in (signal.SIGINT, signal.SIGTERM):  # it (a terminal's Ctrl-C reaches
                signal.signal(sig, signal.SIG_IGN)  # the whole process group)
        return Stoch2BoundEnv(**asdict(env_config))

    return make


def make_vector_env(config: TrainConfig) -> gym.vector.VectorEnv:
    """Worker processes (one per env), auto-resetting within the step."""
    fns = [_make_env(config.env_config()) for _ in range(config.envs)]
    mode = gym.vector.AutoresetMode.SAME_STEP
    if config.envs == 1:
        return gym.vector.SyncVectorEnv(fns, autoreset_mode=mode)
    return gym.vector.AsyncVectorEnv(fns, autoreset_mode=mode)


def _comparable(config: TrainConfig) -> dict:
    d = asdict(config)
    d.pop("steps")
    return d


def load_checkpoint(path: Path, config: TrainConfig, ppo: PPO) -> dict:
    """Restore a run; ValueError naming the file and the first differing setting."""
    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:
        raise ValueError(f"checkpoint {path}: cannot be read ({exc.__class__.__name__})") from exc
    saved = json.loads(ckpt["config"])
    mine = _comparable(config)
    for key in mine:
        if saved.get(key) != mine[key]:
            raise ValueError(f"checkpoint {path} was trained with {key}={saved.get(key)!r}, "
                             f"this run has {key}={mine[key]!r}")
    ppo.model.load_state_dict(ckpt["model"])
    ppo.optimizer.load_state_dict(ckpt["optimizer"])
    return {"env_steps": int(ckpt["env_steps"]), "update": int(ckpt["update"]),
            "wall_s": float(ckpt["wall_s"]), "first_target": ckpt.get("first_target", ""),
            "init_from": ckpt.get("init_from", ""),
            "best_score": float(ckpt.get("best_score", float("inf")))}


def save_checkpoint(path: Path, config: TrainConfig, ppo: PPO, progress: dict) -> None:
    """Write the checkpoint atomically (a Ctrl-C mid-write leaves the old one)."""
    tmp = path.with_suffix(".tmp")
    torch.save({"config": json.dumps(_comparable(config)), "model": ppo.model.state_dict(),
                "optimizer": ppo.optimizer.state_dict(), **progress}, tmp)
    os.replace(tmp, path)


def _git_commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              check=True, cwd=Path(__file__).parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def evaluate_speed(model: ActorCritic, config: TrainConfig, seconds: float = 5.0,
                   v_des: float | None = None) -> tuple[float, bool]:
    """(mean forward speed, fell?) of the deterministic policy over one episode; the speed
    is 0 on an early fall.

    v_des: the command held for a speed-conditioned policy (default config.v_des)."""
    env = Stoch2BoundEnv(**{**asdict(config.env_config()), "episode_steps": int(seconds * 100)})
    obs, _ = env.reset(seed=12345, options={"v_des": config.v_des if v_des is None else v_des})
    x0 = float(env._sim.state.base_position[0])
    steps, done = 0, False
    while not done:
        with torch.no_grad():
            a = model.actor(model.normalizer(torch.as_tensor(obs))).numpy()
        obs, _, term, trunc, _ = env.step(a)
        steps += 1
        done = term or trunc
    speed = (float(env._sim.state.base_position[0]) - x0) / (steps * 0.01)
    env.close()
    return (0.0, True) if term else (speed, False)


def evaluate(model: ActorCritic, config: TrainConfig) -> dict:
    """The periodic deterministic check (curve fields): speed at v_des, or the speeds and
    tracking error over EVAL_COMMANDS; "reached" says whether the target was met."""
    if not config.speed_command:
        speed, _ = evaluate_speed(model, config)
        return {"eval_speed_mps": round(speed, 3), "reached": speed >= config.v_des}
    runs = {v: evaluate_speed(model, config, v_des=v) for v in EVAL_COMMANDS}
    error = float(np.mean([abs(s - v) for v, (s, _) in runs.items()]))
    fell = any(f for _, f in runs.values())
    return {"eval_track_error_mps": round(error, 3),
            "eval_speeds": ";".join(f"{v:g}:{s:.3f}" for v, (s, _) in runs.items()),
            "reached": error <= TRACK_TARGET_MPS and not fell}


def check_score(row: dict, v_des: float) -> float:
    """Score of a curve row's periodic check (lower is better; infinite on a fall, whose
    speed evaluate_speed reports as 0; infinite for a row without a check): the speed
    error [m/s]. Ranks checks for policy_best.pt and stoch2_analysis.pick_policy."""
    if row.get("eval_speeds"):
        speeds = [float(item.split(":")[1]) for item in row["eval_speeds"].split(";")]
        return np.inf if 0.0 in speeds else float(row["eval_track_error_mps"])
    if row.get("eval_speed_mps") not in (None, ""):
        speed = float(row["eval_speed_mps"])
        return np.inf if speed == 0.0 else abs(speed - v_des)
    return np.inf


class Rollout:
    """Fixed-size (T, N) buffers of one rollout."""

    def __init__(self, T: int, N: int, obs_dim: int):
        z = lambda *s: np.zeros((T, N, *s), dtype=np.float32)  # noqa: E731
        self.obs, self.actions = z(obs_dim), z(ACTION_DIM)
        self.log_probs, self.values, self.rewards = z(), z(), z()
        self.next_values, self.terminated, self.ended = z(), z(), z()
        self.speed, self.energy, self.r_vel, self.r_energy = z(), z(), z(), z()


def _step_infos(info: dict, ended: np.ndarray, key: str) -> np.ndarray:
    """A per-env info value, taken from final_info for envs that just reset."""
    values = np.array(info.get(key, np.zeros(len(ended))), dtype=np.float64)
    final = info.get("final_info", {})
    if ended.any() and key in final:
        values = np.where(ended, final[key], values)
    return values


def collect(envs, ppo: PPO, obs: np.ndarray, T: int, episodes: dict) -> tuple[Rollout, np.ndarray]:
    """Run T steps on every worker; returns the rollout and the next observations.

    V(next state) of step t is the value the next act() computes anyway, except where
    an episode ended: there the true final observation is evaluated separately.
    """
    buf = Rollout(T, envs.num_envs, obs.shape[-1])
    action, logp, value = ppo.act(obs)
    for t in range(T):
        next_obs, reward, term, trunc, info = envs.step(action)
        ended = term | trunc
        buf.obs[t], buf.actions[t], buf.log_probs[t], buf.values[t] = obs, action, logp, value
        buf.rewards[t], buf.terminated[t], buf.ended[t] = reward, term, ended
        buf.speed[t] = _step_infos(info, ended, "speed_mps")
        buf.energy[t] = _step_infos(info, ended, "energy_j")
        buf.r_vel[t] = _step_infos(info, ended, "reward/velocity")
        buf.r_energy[t] = _step_infos(info, ended, "reward/energy")
        action, logp, value = ppo.act(next_obs)
        buf.next_values[t] = value
        if ended.any():
            idx = np.flatnonzero(ended)
            buf.next_values[t, idx] = ppo.value(np.stack([info["final_obs"][i] for i in idx]))
        _count_episodes(episodes, reward, ended)
        obs = next_obs
    return buf, obs


def _count_episodes(episodes: dict, reward: np.ndarray, ended: np.ndarray) -> None:
    episodes["return"] += reward
    episodes["length"] += 1
    for i in np.flatnonzero(ended):
        episodes["done_returns"].append(float(episodes["return"][i]))
        episodes["done_lengths"].append(int(episodes["length"][i]))
        episodes["return"][i] = 0.0
        episodes["length"][i] = 0


def train(config: TrainConfig, out: Path, resume: bool = False) -> dict:
    """Run PPO; writes checkpoint.pt, policy.pt, curve.csv, provenance.json under `out`.

    policy_best.pt is the policy at the periodic check with the smallest speed error and
    no fall (its metadata says which check, under "selected"); policy.pt is the last;
    checks/u<update>.pt keeps the checkpoint of every periodic check."""
    from torch.utils.tensorboard import SummaryWriter
    from tqdm import tqdm

    out.mkdir(parents=True, exist_ok=True)
    commit = _git_commit()  # the code that trains, taken at the start
    torch.manual_seed(config.seed)
    np.random.seed(config.seed)
    torch.set_num_threads(1)
    model = ActorCritic(config.env_config().obs_dim, ACTION_DIM,
                        init_log_std=config.ppo.init_log_std)
    ckpt_path = out / "checkpoint.pt"
    progress = {"env_steps": 0, "update": 0, "wall_s": 0.0, "first_target": "", "init_from": "",
                "best_score": float("inf")}
    if config.init_from and not (resume and ckpt_path.exists()):
        command_range = (config.v_des_min, config.v_des_max) if config.speed_command else None
        meta = warm_start(model, policy_path(config.init_from), command_range)
        progress["init_from"] = json.dumps(_init_record(config.init_from, meta))
    ppo = PPO(model, config.ppo)
    if resume and ckpt_path.exists():
        progress = load_checkpoint(ckpt_path, config, ppo)
    curve_path = out / "curve.csv"
    new_curve = not (resume and curve_path.exists())
    curve_file = curve_path.open("w" if new_curve else "a", newline="")
    curve = csv.DictWriter(curve_file, fieldnames=CURVE_FIELDS)
    if new_curve:
        curve.writeheader()
    writer = SummaryWriter(str(out / "tb"))
    envs = make_vector_env(config)
    obs, _ = envs.reset(seed=config.seed + progress["update"])
    episodes = {"return": np.zeros(config.envs), "length": np.zeros(config.envs, dtype=int),
                "done_returns": [], "done_lengths": []}
    T = config.ppo.steps_per_env
    bar = tqdm(total=config.steps, initial=progress["env_steps"], unit="step",
               desc=f"PPO {config.spine}", dynamic_ncols=True, mininterval=2.0)
    start = time.time() - progress["wall_s"]
    stop = _stop_requests()
    try:
        while progress["env_steps"] < config.steps and not stop:
            t0 = time.time()
            buf, obs = collect(envs, ppo, obs, T, episodes)
            rate = T * config.envs / (time.time() - t0)
            adv, ret = compute_gae(buf.rewards, buf.values, buf.next_values, buf.terminated,
                                   buf.ended, config.ppo.gamma, config.ppo.gae_lambda)
            flat = lambda a: a.reshape(T * config.envs, *a.shape[2:])  # noqa: E731
            losses = ppo.update({"obs": flat(buf.obs), "actions": flat(buf.actions),
                                 "log_probs": flat(buf.log_probs), "advantages": flat(adv),
                                 "returns": flat(ret)},
                                critic_only=progress["update"] < config.critic_warmup)
            progress["update"] += 1
            progress["env_steps"] += T * config.envs
            progress["wall_s"] = time.time() - start
            row = {"update": progress["update"], "env_steps": progress["env_steps"],
                   "wall_s": round(progress["wall_s"], 1), "env_steps_per_s": round(rate, 1),
                   "episode_return": _mean(episodes["done_returns"]),
                   "episode_length": _mean(episodes["done_lengths"]),
                   "speed_mps": float(buf.speed.mean()),
                   "energy_j_per_step": float(buf.energy.mean()),
                   "reward_velocity": float(buf.r_vel.mean()),
                   "reward_energy": float(buf.r_energy.mean()), "eval_speed_mps": "",
                   "eval_track_error_mps": "", "eval_speeds": "",
                   "loss_policy": losses["loss/policy"], "loss_value": losses["loss/value"],
                   "approx_kl": losses["approx_kl"]}
            episodes["done_returns"].clear()
            episodes["done_lengths"].clear()
            checked = progress["update"] % config.eval_every == 0
            if checked:
                check = evaluate(model, config)
                row.update({k: v for k, v in check.items() if k != "reached"})
                if check["reached"] and not progress["first_target"]:
                    progress["first_target"] = json.dumps(
                        {"env_steps": progress["env_steps"], "wall_s": progress["wall_s"]})
                score = check_score(row, config.v_des)
                if score < progress["best_score"]:
                    progress["best_score"] = score
                    best = {"update": progress["update"], "env_steps": progress["env_steps"],
                            "score": score, **{k: row[k] for k in (
                                "eval_speed_mps", "eval_track_error_mps", "eval_speeds")}}
                    export_policy(model, out / "policy_best.pt",
                                  {**_provenance(config, progress, False, commit),
                                   "selected": best})
            curve.writerow(row)
            curve_file.flush()
            for key, value in row.items():
                if isinstance(value, float):
                    writer.add_scalar(f"train/{key}", value, progress["env_steps"])
            save_checkpoint(ckpt_path, config, ppo, progress)
            if checked:
                (out / "checks").mkdir(exist_ok=True)  # for stoch2_analysis.pick_policy
                shutil.copyfile(ckpt_path, out / "checks" / f"u{progress['update']}.pt")
            bar.update(T * config.envs)
            bar.set_postfix(speed=f"{row['speed_mps']:.2f}",
                            eval=row["eval_speed_mps"] or row["eval_track_error_mps"],
                            ret=f"{row['episode_return']:.1f}")
    finally:
        bar.close()
        envs.close()
        writer.close()
        curve_file.close()
    interrupted = bool(stop)
    if interrupted:
        print(f"\ninterrupted: checkpoint saved at {progress['env_steps']} steps", file=sys.stderr)
    provenance = _provenance(config, progress, interrupted, commit)
    if progress["init_from"]:
        provenance["init_from"] = json.loads(progress["init_from"])
    export_policy(model, out / "policy.pt", provenance)
    (out / "provenance.json").write_text(json.dumps(provenance, indent=2) + "\n")
    plot_curve(curve_path, out / "curve.png")
    return provenance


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


def _init_record(name: str, meta: dict) -> dict:
    """Which policy a warm-started run began from (the checkpoint keeps it across resumes)."""
    keys = ("commit", "seed", "env_steps", "wall_s", "spine", "v_des")
    return {"policy": name, **{k: meta.get(k) for k in keys}}


def _mean(values: list) -> float:
    return float(np.mean(values)) if values else float("nan")


def _provenance(config: TrainConfig, progress: dict, interrupted: bool, commit: str) -> dict:
    env = config.env_config()
    return {
        "spine": config.spine, "v_des": config.v_des, "prior": config.prior,
        "residual_scale": config.residual_scale if env.prior_gait() else 0.0,
        "gait": gait_metadata(env.prior_gait()),
        "train_config": asdict(config), "env_config": asdict(env), "commit": commit,
        "seed": config.seed, "env_steps": progress["env_steps"],
        "wall_s": round(progress["wall_s"], 1), "cores": os.cpu_count(), "workers": config.envs,
        "machine": platform.processor() or platform.machine(),
        "first_reached_v_des": json.loads(progress["first_target"] or "null"),
        "interrupted": interrupted,
    }


def plot_curve(csv_path: Path, png_path: Path) -> None:
    """Learning curve: training speed, evaluation speed and return against env steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with csv_path.open() as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return
    steps = np.array([float(r["env_steps"]) for r in rows]) / 1e6
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.5))
    ax1.plot(steps, [float(r["speed_mps"]) for r in rows], label="training (stochastic)")
    ev = [(s, float(r["eval_speed_mps"]))
          for s, r in zip(steps, rows, strict=True) if r["eval_speed_mps"]]
    if ev:
        ax1.plot(*zip(*ev, strict=True), "o-", label="evaluation (deterministic, 5 s)")
    for v_des, points in _command_evals(steps, rows).items():
        line, = ax1.plot(*zip(*points, strict=True), "o-", ms=3,
                         label=f"evaluation at v_des {v_des:g}")
        ax1.axhline(v_des, color=line.get_color(), ls=":", lw=1)
    ax1.set_xlabel("env steps [M]")
    ax1.set_ylabel("forward speed [m/s]")
    ax1.legend()
    ax1.grid(alpha=0.3)
    ax2.plot(steps, [float(r["episode_return"]) for r in rows])
    ax2.set_xlabel("env steps [M]")
    ax2.set_ylabel("episode return")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)
    plt.close(fig)


def _command_evals(steps: np.ndarray, rows: list[dict]) -> dict[float, list]:
    """{v_des: [(steps, speed), ...]} from the eval_speeds column of a speed-conditioned run."""
    out: dict[float, list] = {}
    for s, r in zip(steps, rows, strict=True):
        for item in filter(None, (r.get("eval_speeds") or "").split(";")):
            v, speed = item.split(":")
            out.setdefault(float(v), []).append((s, float(speed)))
    return out


def parse_args(argv: list[str] | None = None) -> tuple[TrainConfig, Path, bool]:
    """Command line -> (config, output folder, resume?)."""
    d = TrainConfig()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spine", choices=("active", "rigid"), default=d.spine)
    ap.add_argument("--v-des", type=float, default=d.v_des)
    ap.add_argument("--steps", type=int, default=d.steps)
    ap.add_argument("--envs", type=int, default=d.envs)
    ap.add_argument("--seed", type=int, default=d.seed)
    ap.add_argument("--prior", choices=("scripted", "none"), default=d.prior)
    ap.add_argument("--steps-per-env", type=int, default=d.ppo.steps_per_env)
    ap.add_argument("--eval-every", type=int, default=d.eval_every)
    ap.add_argument("--sigma", type=float, default=d.sigma, help="speed reward width [m/s]")
    ap.add_argument("--speed-command", action="store_true",
                    help="one policy for all speeds in [--v-des-min, --v-des-max]")
    ap.add_argument("--v-des-min", type=float, default=d.v_des_min)
    ap.add_argument("--v-des-max", type=float, default=d.v_des_max)
    ap.add_argument("--init-from", default=d.init_from,
                    help="released policy name or policy file to start the actor from")
    ap.add_argument("--critic-warmup", type=int, default=None,
                    help="updates that fit only the critic (default 3 with --init-from)")
    ap.add_argument("--init-log-std", type=float, default=d.ppo.init_log_std)
    ap.add_argument("--lr", type=float, default=d.ppo.lr, help="Adam learning rate")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    a = ap.parse_args(argv)
    ppo = PPOConfig(**{**asdict(d.ppo), "steps_per_env": a.steps_per_env,
                       "init_log_std": a.init_log_std, "lr": a.lr})
    warmup = a.critic_warmup if a.critic_warmup is not None else (3 if a.init_from else 0)
    config = TrainConfig(spine=a.spine, v_des=a.v_des, steps=a.steps, envs=a.envs, seed=a.seed,
                         prior=a.prior, eval_every=a.eval_every, sigma=a.sigma,
                         speed_command=a.speed_command, v_des_min=a.v_des_min,
                         v_des_max=a.v_des_max, init_from=a.init_from,
                         critic_warmup=warmup, ppo=ppo)
    return config, a.out, a.resume


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    config, out, resume = parse_args(argv)
    try:
        provenance = train(config, out, resume)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps({k: provenance[k] for k in ("env_steps", "wall_s", "first_reached_v_des")}))
    return 130 if provenance["interrupted"] else 0


if __name__ == "__main__":
    sys.exit(main())
