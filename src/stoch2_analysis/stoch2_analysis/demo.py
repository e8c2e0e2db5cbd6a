"""`make demo`: the scripted bound with the active spine for 10 s, summarised on screen."""

from __future__ import annotations

import json
from pathlib import Path

from stoch2_analysis.evaluate import EvalConfig, evaluate, format_summary


def main(out_dir: str = "runs/latest") -> None:
    """Run the demo and write runs/latest/summary.json."""
    result = evaluate(EvalConfig(controller="scripted", spine="active", seconds=10.0))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(result, indent=2) + "\n")
    print(format_summary(result))
    print(f"wrote {out / 'summary.json'}")


if __name__ == "__main__":
    main()
