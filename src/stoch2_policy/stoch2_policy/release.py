"""Copy a training run's exported policy and its provenance into the released set.

    python -m stoch2_policy.release runs/train_active spine
    python -m stoch2_policy.release runs/train_active_cmd spine_cmd --best
    python -m stoch2_policy.release runs/sweeps/speeds/spine7_v0.5_seed1 spine_speeds \
        --best --speed 0.5

Writes stoch2_policy/policies/NAME.pt with NAME.provenance.json, NAME.curve.csv and
NAME.curve.png beside it, after checking that the policy file loads. --best releases
policy_best.pt (the best periodic check) instead of the last iterate; its provenance
is the one recorded at that check, with the whole run's under "run"; --pick NAME.pt
releases another pick of the run the same way (`stoch2_policy.pick --out NAME.pt`). A released speed
schedule's name (RELEASED_SCHEDULES) with --speed V writes the policy as the schedule's
entry for V: policies/NAME/vV.pt and its files, and the entry in NAME.schedule.json
(created if need be); the policy must have been trained at V.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from stoch2_policy.controllers import RELEASED_POLICIES, RELEASED_SCHEDULES, policy_path
from stoch2_policy.pick import check_pick_name
from stoch2_policy.policy_file import STRUCTURE_KEYS, PolicyFileError, read_policy
from stoch2_policy.schedule import BLEND_S, SUFFIX, read_entries, read_schedule, write_schedule

MAX_BYTES = 1 << 20


def release(run: Path, name: str, best: bool = False, speed: float | None = None,
            pick: str | None = None) -> list[Path]:
    """Copy the run's artifacts under the released name (or as the released schedule's
    entry for `speed`); returns the written files. The policy is RUN/policy.pt, or the pick
    RUN/policy_best.pt (`best`), or the pick RUN/`pick`."""
    if pick is not None:
        check_pick_name(pick, "--pick")
    source = run / (pick or ("policy_best.pt" if best else "policy.pt"))
    best = best or pick is not None
    if name in RELEASED_SCHEDULES:
        if speed is None:
            raise ValueError(f"{name} is a speed schedule: give the --speed it runs the policy at")
        schedule = policy_path(name)
        entries, blend, commands, interpolated = _checked_entries(schedule, speed, source)
        written = _copy(run, source, best, schedule.parent / name / f"v{speed:g}.pt")
        return written + [write_schedule(schedule, entries, blend, commands, interpolated)]
    if name not in RELEASED_POLICIES:
        raise ValueError(f"release name must be one of {sorted(RELEASED_POLICIES)} or "
                         f"{sorted(RELEASED_SCHEDULES)}, got {name}")
    if speed is not None:
        raise ValueError(f"--speed is for speed schedules ({sorted(RELEASED_SCHEDULES)})")
    return _copy(run, source, best, policy_path(name))


def _checked_entries(schedule: Path, speed: float, source: Path
                     ) -> tuple[dict[float, str], float, tuple[float, float] | None, dict]:
    """The schedule's entries with `source` as `speed`'s, its blend_s, command range and
    interpolated entries, after checking (before anything is written) that it was trained at
    that speed and agrees with the other entries and the range."""
    _, meta = read_policy(source)
    if float(meta.get("v_des", float("nan"))) != speed:
        raise ValueError(f"{source} was trained at v_des {meta.get('v_des')!r}, not {speed:g}")
    entries, blend, commands, interpolated = (read_entries(schedule) if schedule.exists()
                                              else ({}, BLEND_S, None, {}))
    trial = schedule.with_name(f".{schedule.name}.check{SUFFIX}")
    try:
        read_schedule(write_schedule(trial, {**entries, speed: str(source.resolve())}, blend,
                                     commands, interpolated))
    finally:
        trial.unlink(missing_ok=True)
    return ({**entries, speed: f"{schedule.name.removesuffix(SUFFIX)}/v{speed:g}.pt"}, blend,
            commands, interpolated)


def _copy(run: Path, source: Path, best: bool, target: Path) -> list[Path]:
    _, meta = read_policy(source)
    if source.stat().st_size > MAX_BYTES:
        raise ValueError(f"{source} is {source.stat().st_size} bytes, over the 1 MiB budget")
    name = target.stem
    target.parent.mkdir(parents=True, exist_ok=True)
    pairs = [(source, target)] + [(run / src, target.with_name(f"{name}.{dst}"))
                                  for src, dst in (("curve.csv", "curve.csv"),
                                                   ("curve.png", "curve.png"))]
    for src, dst in pairs:
        shutil.copyfile(src, dst)
    provenance = json.loads((run / "provenance.json").read_text())
    if best:
        provenance = {**{k: v for k, v in meta.items() if k not in STRUCTURE_KEYS},
                      "run": provenance}
    written = target.with_name(f"{name}.provenance.json")
    written.write_text(json.dumps(provenance, indent=2) + "\n")
    return [dst for _, dst in pairs] + [written]


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="training output folder")
    ap.add_argument("name", help="released name: " + ", ".join(RELEASED_POLICIES)
                    + "; or a speed schedule with --speed: " + ", ".join(RELEASED_SCHEDULES))
    ap.add_argument("--speed", type=float, default=None,
                    help="[m/s] the schedule entry this policy becomes (trained at it)")
    ap.add_argument("--best", action="store_true",
                    help="release policy_best.pt (best periodic check), not the last policy")
    ap.add_argument("--pick", default=None, metavar="NAME.pt",
                    help="release this pick of the run (written by pick --out NAME.pt)")
    a = ap.parse_args(argv)
    try:
        for path in release(a.run, a.name, a.best, a.speed, a.pick):
            print(f"wrote {path}")
    except (PolicyFileError, ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
