"""Copy a training run's exported policy and its provenance into the released set.

    python -m stoch2_policy.release runs/train_active spine

Writes stoch2_policy/policies/NAME.pt with NAME.provenance.json, NAME.curve.csv and
NAME.curve.png beside it, after checking that the policy file loads.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from stoch2_policy.controllers import RELEASED_POLICIES, policy_path
from stoch2_policy.policy_file import PolicyFileError, read_policy

MAX_BYTES = 1 << 20


def release(run: Path, name: str) -> list[Path]:
    """Copy the run's artifacts under the released name; returns the written files."""
    if name not in RELEASED_POLICIES:
        raise ValueError(f"release name must be one of {sorted(RELEASED_POLICIES)}, got {name}")
    source = run / "policy.pt"
    read_policy(source)
    if source.stat().st_size > MAX_BYTES:
        raise ValueError(f"{source} is {source.stat().st_size} bytes, over the 1 MiB budget")
    target = policy_path(name)
    target.parent.mkdir(parents=True, exist_ok=True)
    pairs = [(source, target)] + [(run / src, target.with_name(f"{name}.{dst}"))
                                  for src, dst in (("provenance.json", "provenance.json"),
                                                   ("curve.csv", "curve.csv"),
                                                   ("curve.png", "curve.png"))]
    for src, dst in pairs:
        shutil.copyfile(src, dst)
    return [dst for _, dst in pairs]


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="training output folder")
    ap.add_argument("name", help="released name: " + ", ".join(RELEASED_POLICIES))
    a = ap.parse_args(argv)
    try:
        for path in release(a.run, a.name):
            print(f"wrote {path}")
    except (PolicyFileError, ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
