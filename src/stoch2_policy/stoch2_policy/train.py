"""Train a bound with PPO: rollout workers hold the simulator and the actor (stoch2_policy.runner).

    python -m stoch2_policy.train --spine active --v-des 2.0 --steps 3000000 --envs 2 \
        --out runs/train_spine

One policy for all target speeds (the speed command is a 35th input), warm-started
from the released fixed-speed policy:

    python -m stoch2_policy.train --spine active --speed-command --sigma 0.5 \
        --init-from spine --steps 1500000 --envs 1 --out runs/train_spine_cmd

Any other setting by name (stoch2_policy.train_config): `--set ppo.lr=1e-4 --set prior=none`.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from stoch2_policy.runner import train
from stoch2_policy.train_config import SettingError, TrainConfig, apply_settings

FLAGS = {"spine": "spine", "v_des": "v_des", "steps": "steps", "envs": "envs",
         "seed": "seed", "prior": "prior", "steps_per_env": "ppo.steps_per_env",
         "eval_every": "eval_every", "sigma": "sigma", "v_des_min": "v_des_min",
         "v_des_max": "v_des_max", "init_from": "init_from", "init_log_std": "ppo.init_log_std",
         "lr": "ppo.lr", "critic_warmup": "critic_warmup"}
"""Command-line flag (dest) -> setting name."""


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spine", choices=("active", "rigid"))
    ap.add_argument("--v-des", type=float, help="target speed [m/s]")
    ap.add_argument("--steps", type=int, help="total env steps")
    ap.add_argument("--envs", type=int, help="rollout worker processes")
    ap.add_argument("--seed", type=int)
    ap.add_argument("--prior", help="gait prior: scripted (default: residual on the scripted "
                    "bound), rhythm (the policy also sets the bound's frequency and stride), "
                    "none (the study's: the action itself)")
    ap.add_argument("--steps-per-env", type=int, help="rollout length per worker")
    ap.add_argument("--eval-every", type=int, help="updates between periodic checks")
    ap.add_argument("--sigma", type=float, help="speed reward width [m/s]")
    ap.add_argument("--speed-command", action="store_true",
                    help="one policy for all speeds in [--v-des-min, --v-des-max]")
    ap.add_argument("--v-des-min", type=float)
    ap.add_argument("--v-des-max", type=float)
    ap.add_argument("--init-from", help="released policy name or policy file to start from")
    ap.add_argument("--critic-warmup", type=int,
                    help="updates that fit only the critic (default 3 with --init-from)")
    ap.add_argument("--init-log-std", type=float)
    ap.add_argument("--lr", type=float, help="Adam learning rate")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="any setting by name (repeatable), e.g. ppo.epochs=5")
    ap.add_argument("--config", type=Path, help="JSON file of settings by name")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    return ap


def parse_args(argv: list[str] | None = None) -> tuple[TrainConfig, Path, bool]:
    """Command line -> (config, output folder, resume?); SettingError on a bad setting."""
    a = _parser().parse_args(argv)
    settings = json.loads(a.config.read_text()) if a.config else {}
    settings.update({FLAGS[k]: v for k, v in vars(a).items() if k in FLAGS and v is not None})
    if a.speed_command:
        settings["speed_command"] = True
    for item in a.set:
        name, sep, value = item.partition("=")
        if not sep:
            raise SettingError(f"--set {item!r}: expected NAME=VALUE")
        settings[name.strip()] = value.strip()
    if settings.get("init_from") and "critic_warmup" not in settings:
        settings["critic_warmup"] = 3
    return apply_settings(TrainConfig(), settings), a.out, a.resume


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    try:
        config, out, resume = parse_args(argv)
        provenance = train(config, out, resume)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps({k: provenance[k] for k in ("env_steps", "wall_s", "first_reached_v_des")}))
    return 130 if provenance["interrupted"] else 0


if __name__ == "__main__":
    sys.exit(main())
