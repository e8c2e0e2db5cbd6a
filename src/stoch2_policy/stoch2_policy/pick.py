"""Pick the policy to release from a training run's periodic checks, on held-out episodes.

    python -m stoch2_policy.pick runs/train_spine_cmd --candidates 6
    python -m stoch2_policy.release runs/train_spine_cmd spine_cmd --best

The periodic check in training is one 5 s episode per command (seed 12345), too noisy to
choose by alone. Here the `candidates` checks with the best check score (no fall) are
re-run for `seconds` at every v_des in `speeds` with the reset seeds given (keep them apart
from the study's seeds 0-4), spread over `workers` processes; score = mean |speed - v_des|
+ `fall_penalty` per fall (+ `heading_penalty` per run whose heading drifted more than
`heading_limit_deg`, when that penalty is set: `--heading-penalty 1` for a policy that must
hold its heading; ties then go to the smaller largest drift). The winner is written as
RUN/policy_best.pt (or `--out NAME.pt`) with the run's provenance, its own steps and wall
time, and under "selected" how it was chosen and every candidate's validation.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from stoch2_policy.checks import check_score
from stoch2_policy.policy_file import export_policy
from stoch2_policy.ppo import ActorCritic
from stoch2_policy.runner import read_checkpoint
from stoch2_policy.train_config import config_from_dict
from stoch2_policy.workers import RolloutWorkers, actor_weights


@dataclass(frozen=True)
class PickConfig:
    """How candidates are chosen and validated."""

    candidates: int = 6
    speeds: tuple[float, ...] = (0.5, 1.0, 1.5, 2.0, 2.5)  # [m/s]
    seeds: tuple[int, ...] = (100, 101)
    seconds: float = 10.0  # [s]
    fall_penalty: float = 1.0  # [m/s] added to the score per fall
    heading_penalty: float = 0.0  # [m/s] added per run off its heading (0: not scored)
    heading_limit_deg: float = 10.0  # [deg] |yaw drift| over a run that counts as off
    workers: int = os.cpu_count() or 1

    def __post_init__(self):
        for name in ("fall_penalty", "heading_penalty", "heading_limit_deg", "seconds"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"pick {name} must be finite and >= 0, got {value!r}")


def check_pick_name(name: str, setting: str = "--out") -> str:
    """A pick's file name inside its run folder (NAME.pt, no folder); a ValueError naming
    `setting` otherwise. policy.pt is the run's last iterate, not a pick."""
    if Path(name).name != name or not name.endswith(".pt") or name == "policy.pt":
        raise ValueError(f"{setting} must name a pick's file inside RUN (NAME.pt, not "
                         f"policy.pt), got {name!r}")
    return name


def _model(checkpoint: Path) -> tuple[ActorCritic, dict]:
    ckpt = read_checkpoint(checkpoint)
    return ActorCritic.from_state_dict(ckpt["model"]), ckpt


def validate(model: ActorCritic, workers: RolloutWorkers, config: PickConfig) -> dict:
    """Speeds reached, falls and score of one candidate."""
    results = workers.check(actor_weights(model), config.seconds, list(config.speeds),
                            config.seeds)
    speeds: dict[float, list[float]] = {}
    for r in results:
        speeds.setdefault(r["v_des"], []).append(round(r["speed_mps"], 3))
    falls = sum(r["fell"] for r in results)
    error = float(np.mean([abs(r["speed_mps"] - r["v_des"]) for r in results]))
    drifts = [abs(r["yaw_drift_deg"]) for r in results]
    off = sum(d > config.heading_limit_deg for d in drifts)
    return {"score": error + config.fall_penalty * falls + config.heading_penalty * off,
            "mean_abs_error_mps": error, "falls": falls, "speeds": speeds,
            "max_abs_yaw_drift_deg": round(max(drifts), 2), "runs_off_heading": off}


def _ranked_checks(run: Path, v_des: float, count: int) -> list[int]:
    with (run / "curve.csv").open() as f:
        rows = {int(r["update"]): r for r in csv.DictReader(f)}
    updates = [int(p.stem[1:]) for p in (run / "checks").glob("u*.pt")]
    ranked = sorted((check_score(rows[u], v_des), u) for u in updates if u in rows)
    return [u for s, u in ranked[:count] if np.isfinite(s)]


def pick(run: Path, config: PickConfig, log=print, out: str = "policy_best.pt") -> dict:
    """Validate the best checks of `run` and write RUN/`out` (policy_best.pt); returns
    "selected"."""
    check_pick_name(out)
    provenance = json.loads((run / "provenance.json").read_text())
    chosen = _ranked_checks(run, provenance.get("v_des", 2.0), config.candidates)
    if not chosen:
        raise ValueError(f"{run}: no periodic check without a fall to choose from")
    env = config_from_dict(provenance["train_config"]).env
    workers = RolloutWorkers(env, config.workers, seed=0, in_process=config.workers == 1)
    results = {}
    try:
        for u in chosen:
            model, ckpt = _model(run / "checks" / f"u{u}.pt")
            results[u] = {**validate(model, workers, config), "env_steps": int(ckpt["env_steps"])}
            r = results[u]
            log(f"update {u}: score {r['score']:.3f}, falls {r['falls']}, runs off heading "
                f"{r['runs_off_heading']} (max |yaw drift| {r['max_abs_yaw_drift_deg']:.1f} deg), "
                f"speeds {r['speeds']}")
    finally:
        workers.close()
    best = min(results, key=lambda u: (results[u]["score"],
                                       results[u]["max_abs_yaw_drift_deg"]
                                       if config.heading_penalty else 0.0))
    model, ckpt = _model(run / "checks" / f"u{best}.pt")
    selected = {"update": best, "env_steps": int(ckpt["env_steps"]),
                "wall_s": round(float(ckpt["wall_s"]), 1),
                "how": (f"best of the {len(chosen)} periodic checks with the best check scores,"
                        f" re-run {config.seconds:g} s at v_des {list(config.speeds)} with seeds"
                        f" {list(config.seeds)}; score = mean |speed - v_des| +"
                        f" {config.fall_penalty:g} per fall"
                        + (f" + {config.heading_penalty:g} per run with |yaw drift| >"
                           f" {config.heading_limit_deg:g} deg (ties: the smaller largest"
                           f" drift)" if config.heading_penalty else "")),
                "validation": results}
    export_policy(model, run / out,
                  {**provenance, "env_steps": selected["env_steps"],
                   "wall_s": selected["wall_s"], "selected": selected})
    return selected


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    d = PickConfig()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="training output folder (with checks/)")
    ap.add_argument("--candidates", type=int, default=d.candidates)
    ap.add_argument("--speeds", type=float, nargs="+", default=list(d.speeds))
    ap.add_argument("--seeds", type=int, nargs="+", default=list(d.seeds))
    ap.add_argument("--seconds", type=float, default=d.seconds)
    ap.add_argument("--workers", type=int, default=d.workers)
    ap.add_argument("--heading-penalty", type=float, default=d.heading_penalty, metavar="MPS",
                    help="added to the score per run whose |yaw drift| exceeds "
                         "--heading-limit (0: heading not scored)")
    ap.add_argument("--heading-limit", type=float, default=d.heading_limit_deg, metavar="DEG")
    ap.add_argument("--out", default="policy_best.pt",
                    help="file name of the pick inside RUN (a second pick keeps the first)")
    a = ap.parse_args(argv)
    try:
        config = PickConfig(candidates=a.candidates, speeds=tuple(a.speeds),
                            seeds=tuple(a.seeds), seconds=a.seconds, workers=a.workers,
                            heading_penalty=a.heading_penalty,
                            heading_limit_deg=a.heading_limit)
        selected = pick(a.run, config, out=a.out)
    except (ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"picked update {selected['update']} ({selected['env_steps']} steps): "
          f"{json.dumps(selected['validation'][selected['update']])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
