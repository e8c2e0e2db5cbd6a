"""Seeds 0-2 against seeds 0-4, from the same in-process trials (compare_policies' trials.json),
with compare_policies' own bootstrap: the figures of docs/study/README.md's five-seed section.

python docs/study/headline_7nm_5seeds/subsets.py runs/compare5_spine7_v1.5 runs/compare5_spine7_v2.0
"""
import json
import sys
from pathlib import Path

from stoch2_analysis.compare_policies import bootstrap


def seed_of(policy: str) -> int:
    """The training seed in a policy's file name (..._seedN); a released name is seed 0."""
    last = Path(policy).stem.rsplit("_", 1)[-1]
    return int(last[4:]) if last.startswith("seed") else 0


def subset(results: dict, seeds: tuple[int, ...]) -> dict:
    return {m: {float(v): {"trials": [t for t in e["trials"] if seed_of(str(t["policy"])) in seeds]}
                for v, e in by_v.items()} for m, by_v in results.items()}


rows = {}
for folder in map(Path, sys.argv[1:]):
    results = json.loads((folder / "trials.json").read_text())
    for seeds in ((0, 1, 2), (0, 1, 2, 3, 4)):
        stats = bootstrap(subset(results, seeds))
        name = f"{folder.name} seeds {seeds[0]}-{seeds[-1]}"
        rows[name] = {k: {f: s[f] for f in ("value", "low", "high", "verdict")}
                      for k, s in stats.items()}
        print(name)
        for k, s in stats.items():
            print(f"  {k}: {s['value']:.3g} [{s['low']:.3g}, {s['high']:.3g}] {s['verdict']}")
Path(__file__).with_name("subsets.json").write_text(json.dumps(rows, indent=1) + "\n")
