"""Copy a training run's exported policy and its provenance into the released set.

    python -m stoch2_policy.release runs/train_active spine
    python -m stoch2_policy.release runs/train_active_cmd spine_cmd --best

Writes stoch2_policy/policies/NAME.pt with NAME.provenance.json, NAME.curve.csv and
NAME.curve.png beside it, after checking that the policy file loads. --best releases
policy_best.pt (the best periodic check) instead of the last iterate; its provenance
is the one recorded at that check, with the whole run's under "run".
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from stoch2_policy.controllers import RELEASED_POLICIES, policy_path
from stoch2_policy.policy_file import STRUCTURE_KEYS, PolicyFileError, read_policy

MAX_BYTES = 1 << 20


def release(run: Path, name: str, best: bool = False) -> list[Path]:
    """Copy the run's artifacts under the released name; returns the written files."""
    if name not in RELEASED_POLICIES:
        raise ValueError(f"release name must be one of {sorted(RELEASED_POLICIES)}, got {name}")
    source = run / ("policy_best.pt" if best else "policy.pt")
    _, meta = read_policy(source)
    if source.stat().st_size > MAX_BYTES:
        raise ValueError(f"{source} is {source.stat().st_size} bytes, over the 1 MiB budget")
    target = policy_path(name)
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
    ap.add_argument("name", help="released name: " + ", ".join(RELEASED_POLICIES))
    ap.add_argument("--best", action="store_true",
                    help="release policy_best.pt (best periodic check), not the last policy")
    a = ap.parse_args(argv)
    try:
        for path in release(a.run, a.name, a.best):
            print(f"wrote {path}")
    except (PolicyFileError, ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
