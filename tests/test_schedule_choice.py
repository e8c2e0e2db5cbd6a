"""The schedule re-choice rule (docs/study/ablations/rules.md, eleventh stop) by hand-worked
cases, and the CLI against the committed screen of the rigid schedule."""

import json
from pathlib import Path

import pytest

from stoch2_analysis.schedule_choice import choose, main, tally


def _runs(name, falls, speeds):
    return [{"controller": name, "fell": i < falls, "mean_speed_mps": v}
            for i, v in enumerate(speeds)]


ROWS = (_runs("entry", 3, [1.2, 1.2, 1.2, 1.2]) + _runs("slow", 0, [0.55, 0.45, 0.5, 0.5])
        + _runs("fast", 0, [1.6, 1.6, 1.6, 1.6]) + _runs("twin", 3, [1.1, 1.1, 1.1, 1.1]))


def test_tally_counts_falls_and_the_mean_speed_error():
    assert tally(ROWS, 0.5)["slow"] == (0, pytest.approx(0.025))
    assert tally(ROWS, 1.0)["entry"] == (3, pytest.approx(0.2))


def test_the_fewest_falls_within_the_entrys_error_plus_the_margin_wins():
    # at 0.5 m/s the entry's error is 0.7: slow (0.025) and twin (0.6) qualify, fast (1.1) not
    c = choose(ROWS, {0.5: "entry"})[0.5]
    assert (c["choice"], c["choice_falls"], c["eligible"]) == ("slow", 0, 3)
    # at 1.6 m/s the entry's error is 0.4: fast (0) and twin (0.5, just inside) qualify
    c = choose(ROWS, {1.6: "entry"})[1.6]
    assert c["choice"] == "fast"  # no fall
    c = choose([r for r in ROWS if r["controller"] != "fast"], {1.6: "entry"})[1.6]
    assert c["choice"] == "entry" and c["eligible"] == 2  # tied with twin: the entry stays


def test_a_tie_without_the_entry_goes_to_the_smallest_error():
    rows = ROWS + _runs("slow2", 0, [0.5, 0.5, 0.5, 0.5])
    assert choose(rows, {0.5: "entry"})[0.5]["choice"] == "slow2"  # 0 against slow's 0.025


def test_an_entry_the_screen_did_not_run_is_named():
    with pytest.raises(ValueError, match="the entry for 1 m/s, gone.pt, is not in the screen"):
        choose(ROWS, {1.0: "gone.pt"})


def test_the_cli_gives_this_stops_rigid_choices_from_the_committed_screen(tmp_path, capsys):
    folder = Path(__file__).parents[1] / "docs" / "study" / "ablations" / "rechoice_rigid"
    out = tmp_path / "choice.json"
    # the schedule as it was when the screen ran (its entries' files, bit for bit; the
    # twelfth stop replaced the 0.5 m/s entry)
    schedule = folder / "rigid_speeds_stop11.schedule.json"
    assert main([str(folder / "endurance.json"), "--schedule", str(schedule),
                 "--out", str(out)]) == 0
    assert "| 0.5 | 5, 0.14 | docs/study/policies/rates/rigid_v0.5.pt | 1, 0.11 | 4 |" in (
        capsys.readouterr().out)
    got, committed = json.loads(out.read_text()), json.loads((folder / "choice.json").read_text())
    for speed in ("0.5", "1", "1.5", "2"):
        key = {"1": "1.0", "2": "2.0"}.get(speed, speed)
        assert {k: got[speed][k] for k in committed[key]} == committed[key]
    assert main([str(tmp_path / "missing.json"), "--schedule", "rigid_speeds"]) == 2
    assert "error:" in capsys.readouterr().err
