"""Rollout workers: each holds its env and a numpy copy of the actor and runs whole rollouts.

The main process sends the current weights with each request and gets back the rollout;
it never computes an action between two env steps, so the simulators do not wait for it
(and it does not wait for them). Sampling happens in the worker with the worker's own
generator, which also returns the log-probability of each sampled action under the
weights it sampled with (the behaviour policy: what an overlapped update needs, see
stoch2_policy.runner). A request can be started and collected later (`start_rollout`,
`collect`), so the main process can update while the workers roll out.

Also runs the periodic deterministic checks, spread over the workers.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import signal
import time
import traceback
from dataclasses import asdict, dataclass, field

import numpy as np

from stoch2_policy.env import EnvConfig, Stoch2BoundEnv
from stoch2_sim.config import SimConfig
from stoch2_sim.geometry import wrap_angle

INFO_KEYS = {"speed": "speed_mps", "energy": "energy_j", "r_vel": "reward/velocity",
             "r_energy": "reward/energy"}
"""Per-step info a rollout keeps: storage field -> env info key."""
CHECK_SEED = 12345  # reset seed of every periodic check


class NumpyActor:
    """The actor's forward pass in numpy: normalise and clip, ReLU layers, tanh out."""

    def __init__(self, weights: dict[str, np.ndarray]):
        self.load(weights)

    def load(self, weights: dict[str, np.ndarray]) -> None:
        """Take the weights of `actor_weights` (a dict of float32 arrays)."""
        self.mean = weights["normalizer.mean"]
        self.std_obs = np.sqrt(weights["normalizer.var"] + np.float32(1e-8))
        self.clip = float(weights["normalizer.clip"])
        n = sum(1 for k in weights if k.startswith("actor.") and k.endswith(".weight"))
        self.layers = [(weights[f"actor.{i}.weight"], weights[f"actor.{i}.bias"])
                       for i in range(0, 2 * n, 2)]
        self.std = np.exp(weights["log_std"])

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic action (the mean) for one raw observation."""
        x = ((obs - self.mean) / self.std_obs).clip(-self.clip, self.clip)
        for w, b in self.layers[:-1]:
            x = np.maximum(w @ x + b, 0.0)
        w, b = self.layers[-1]
        return np.tanh(w @ x + b)


def gaussian_log_prob(actions: np.ndarray, means: np.ndarray,
                      log_std: np.ndarray) -> np.ndarray:
    """Log-density of each row of `actions` under N(means, exp(log_std)^2), summed over the
    action dimensions (float64; the same density torch.distributions.Normal gives)."""
    z = (actions.astype(np.float64) - means) / np.exp(log_std.astype(np.float64))
    return (-0.5 * z * z - log_std - 0.5 * np.log(2.0 * np.pi)).sum(-1)


def actor_weights(model) -> dict[str, np.ndarray]:
    """An ActorCritic's actor, normaliser and noise as numpy arrays (what workers need)."""
    out = {f"actor.{k}": v.detach().numpy().copy() for k, v in model.actor.state_dict().items()}
    out["normalizer.mean"] = model.normalizer.mean.numpy().copy()
    out["normalizer.var"] = model.normalizer.var.numpy().copy()
    out["normalizer.clip"] = np.float32(model.normalizer.clip)
    out["log_std"] = model.log_std.detach().numpy().copy()
    return out


@dataclass
class EpisodeTally:
    """Return and length of the episode in progress, and those of finished ones."""

    ret: float = 0.0
    length: int = 0
    done_returns: list[float] = field(default_factory=list)
    done_lengths: list[int] = field(default_factory=list)

    def add(self, reward: float, ended: bool) -> None:
        """Count one step; close the episode if it ended."""
        self.ret += reward
        self.length += 1
        if ended:
            self.done_returns.append(self.ret)
            self.done_lengths.append(self.length)
            self.ret, self.length = 0.0, 0

    def take(self) -> tuple[list[float], list[int]]:
        """Finished episodes since the last call."""
        out = (self.done_returns, self.done_lengths)
        self.done_returns, self.done_lengths = [], []
        return out


class RolloutRunner:
    """One env, its actor copy and its noise: the body of a worker (also used in-process)."""

    def __init__(self, env_config: EnvConfig, seed: int):
        self.env_config = env_config
        self.env = Stoch2BoundEnv(**asdict(env_config))
        self.rng = np.random.default_rng(seed)
        self.obs, _ = self.env.reset(seed=seed)
        self.tally = EpisodeTally()
        self._check_env: Stoch2BoundEnv | None = None

    def rollout(self, weights: dict[str, np.ndarray], steps: int) -> dict:
        """`steps` env steps with actions sampled from the actor; auto-resets episodes."""
        actor = NumpyActor(weights)
        obs_dim, act_dim = self.obs.shape[0], actor.std.shape[0]
        out = {"obs": np.zeros((steps, obs_dim), np.float32),
               "actions": np.zeros((steps, act_dim), np.float32),
               "means": np.zeros((steps, act_dim), np.float32),
               "final_obs": np.zeros((steps, obs_dim), np.float32),
               **{k: np.zeros(steps, np.float32)
                  for k in ("rewards", "terminated", "ended", *INFO_KEYS)}}
        inference_s = 0.0
        start = time.perf_counter()
        for t in range(steps):
            t0 = time.perf_counter()
            mean = actor(self.obs)
            action = mean + actor.std * self.rng.standard_normal(act_dim)
            inference_s += time.perf_counter() - t0
            out["means"][t] = mean
            self._record_step(out, t, action.astype(np.float32))
        out.update(last_obs=self.obs.copy(), inference_s=inference_s,
                   wall_s=time.perf_counter() - start,
                   behaviour_log_probs=gaussian_log_prob(out["actions"], out.pop("means"),
                                                         weights["log_std"]))
        out["done_returns"], out["done_lengths"] = self.tally.take()
        return out

    def _record_step(self, out: dict, t: int, action: np.ndarray) -> None:
        out["obs"][t], out["actions"][t] = self.obs, action
        obs, reward, term, trunc, info = self.env.step(action)
        ended = term or trunc
        out["rewards"][t], out["terminated"][t], out["ended"][t] = reward, term, ended
        for key, info_key in INFO_KEYS.items():
            out[key][t] = info[info_key]
        self.tally.add(reward, ended)
        if ended:
            out["final_obs"][t] = obs
            obs, _ = self.env.reset()
        self.obs = obs

    def check(self, weights: dict[str, np.ndarray], seconds: float, v_des: float,
              seed: int = CHECK_SEED) -> dict:
        """One deterministic episode of `seconds` at command `v_des` from reset `seed`:
        mean forward speed up to the end or the fall, whether it fell, steps run, and the
        heading's drift over it [deg] (unwrapped: a full turn reads 360)."""
        steps = round(seconds / SimConfig().control_dt_s)
        if self._check_env is None or self._check_env.config.episode_steps != steps:
            if self._check_env is not None:
                self._check_env.close()
            config = self.env_config.robot_criterion()  # a check's falls are the robot's
            self._check_env = Stoch2BoundEnv(**{**asdict(config), "episode_steps": steps})
        env, actor = self._check_env, NumpyActor(weights)
        obs, _ = env.reset(seed=seed, options={"v_des": v_des})
        speeds, term, trunc, heading, drift = [], False, False, 0.0, 0.0
        while not (term or trunc):
            obs, _, term, trunc, info = env.step(actor(obs).astype(np.float32))
            speeds.append(info["speed_mps"])  # their mean is the distance over the time
            now = env.heading_rad()
            drift += wrap_angle(now - heading)
            heading = now
        speed, steps = float(np.mean(speeds)), len(speeds)
        return {"speed_mps": speed, "fell": bool(term), "steps": steps, "v_des": v_des,
                "seed": seed, "yaw_drift_deg": float(np.degrees(drift))}

    def close(self) -> None:
        """Release the simulators."""
        self.env.close()
        if self._check_env is not None:
            self._check_env.close()


def _serve(conn, env_config: EnvConfig, seed: int) -> None:
    """Worker process: answer ("rollout" | "check" | "close", args) requests until closed."""
    for sig in (signal.SIGINT, signal.SIGTERM):  # the main process stops the run: a
        signal.signal(sig, signal.SIG_IGN)  # terminal's Ctrl-C reaches the whole group
    try:
        runner = RolloutRunner(env_config, seed)
    except Exception:  # noqa: BLE001  (reported to the main process, which raises)
        conn.send(("error", traceback.format_exc()))
        return
    conn.send(("ready", None))
    while True:
        command, args = conn.recv()
        if command == "close":
            runner.close()
            conn.send(("closed", None))
            return
        try:
            conn.send(("ok", getattr(runner, command)(*args)))
        except Exception:  # noqa: BLE001
            conn.send(("error", traceback.format_exc()))


class WorkerError(RuntimeError):
    """A worker failed; the message carries its traceback."""


class RolloutWorkers:
    """`count` worker processes (or, for one, a runner in this process).

    Worker i's env and noise are seeded with seed + 1000 * i."""

    def __init__(self, env_config: EnvConfig, count: int, seed: int, in_process: bool = False):
        self.count = count
        self._pending: list[dict] | None = None  # None: no rollout in flight
        self._local = RolloutRunner(env_config, seed) if in_process else None
        self._conns, self._procs = [], []
        if in_process:
            return
        ctx = multiprocessing.get_context("fork")
        for i in range(count):
            parent, child = ctx.Pipe()
            proc = ctx.Process(target=_serve, args=(child, env_config, seed + 1000 * i),
                               daemon=True, name=f"rollout-{i}")
            proc.start()
            child.close()
            self._conns.append(parent)
            self._procs.append(proc)
        for conn in self._conns:
            self._receive(conn)

    def _receive(self, conn):
        status, value = conn.recv()
        if status == "error":
            raise WorkerError(f"rollout worker failed:\n{value}")
        return value

    def _call_all(self, requests: list[tuple[str, tuple]]) -> list:
        """Send request j to worker j % count (in waves); results in request order."""
        if self._pending is not None:
            raise RuntimeError("a rollout is in flight: collect it before other requests")
        if self._local is not None:
            return [getattr(self._local, name)(*args) for name, args in requests]
        results = []
        for start in range(0, len(requests), self.count):
            wave = requests[start:start + self.count]
            for conn, request in zip(self._conns, wave, strict=False):
                conn.send(request)
            results += [self._receive(conn) for conn in self._conns[:len(wave)]]
        return results

    def rollout(self, weights: dict[str, np.ndarray], steps: int) -> list[dict]:
        """One rollout of `steps` per worker, all at once."""
        self.start_rollout(weights, steps)
        return self.collect()

    def start_rollout(self, weights: dict[str, np.ndarray], steps: int) -> None:
        """Send one rollout request to every worker and return at once (in-process: run
        it now); `collect` gets the results. One request may be in flight at a time."""
        if self._pending is not None:
            raise RuntimeError("a rollout is already in flight: collect it first")
        if self._local is not None:
            self._pending = [self._local.rollout(weights, steps)]
            return
        for conn in self._conns:
            conn.send(("rollout", (weights, steps)))
        self._pending = []

    @property
    def in_flight(self) -> bool:
        """Whether a started rollout has not been collected yet."""
        return self._pending is not None

    def collect(self) -> list[dict]:
        """The results of the rollout `start_rollout` began (waits for the workers)."""
        if self._pending is None:
            raise RuntimeError("no rollout in flight")
        pending, self._pending = self._pending, None
        return pending or [self._receive(conn) for conn in self._conns]

    def check(self, weights: dict[str, np.ndarray], seconds: float, commands: list[float],
              seeds: tuple[int, ...] = (CHECK_SEED,)) -> list[dict]:
        """Deterministic episodes at each command and seed, spread over the workers."""
        return self._call_all([("check", (weights, seconds, v, s))
                               for v in commands for s in seeds])

    def close(self) -> None:
        """Stop the workers (idempotent); a rollout in flight is dropped."""
        if self._pending is not None and self._local is None:
            with contextlib.suppress(OSError, EOFError, WorkerError):
                self.collect()
        self._pending = None
        if self._local is not None:
            self._local.close()
            self._local = None
        for conn, proc in zip(self._conns, self._procs, strict=True):
            try:
                conn.send(("close", ()))
                conn.recv()
            except (OSError, EOFError):
                pass
            proc.join(timeout=5)
            if proc.is_alive():
                proc.terminate()
        self._conns, self._procs = [], []
