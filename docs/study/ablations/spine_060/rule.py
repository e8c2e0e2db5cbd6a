"""Apply the seventeenth stop's 0.6 m/s rule (docs/study/ablations/rules.md, "A spine entry at
0.6 m/s from the 0.75 m/s one") to its screen or its validation:

    python docs/study/ablations/spine_060/rule.py screen FOLDER      # 20 runs, writes rule_screen.json
    python docs/study/ablations/spine_060/rule.py validation FOLDER  # 60 runs, writes rule_validation.json

FOLDER/picks/endurance.json holds the picks' rows (run at 0.6 m/s), FOLDER/schedule/
endurance.json the schedule's (`spine_speeds` at a 0.5 m/s command). Speed errors are taken
against 0.5 m/s for both. Statistics and choice as spine_075_more/rule.py's.
"""
import importlib.util
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("rule_075", here.parent / "spine_075_more" / "rule.py")
rule_075 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rule_075)

TARGET, GAIN = 0.5, 0.10


def main(step: str, folder: Path) -> dict:
    stats = rule_075.load([folder / "picks" / "endurance.json",
                           folder / "schedule" / "endurance.json"], rule_075.RUNS[step], TARGET)

    def eligible(s: dict, e: dict) -> bool:
        return (s["falls"] <= e["falls"] and s["error_mps"] <= e["error_mps"] - GAIN
                and s["within_10deg"] >= e["within_10deg"])

    key = "to_validation" if step == "screen" else "becomes_entry"
    return rule_075.conclude(stats, eligible, key, here / f"rule_{step}.json", "|speed - 0.5|")


if __name__ == "__main__":
    main(sys.argv[1], Path(sys.argv[2]))
