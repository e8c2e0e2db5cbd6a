"""The long-run check: its trial record and its table."""

from stoch2_analysis.endurance import main, table


def test_endurance_runs_and_tabulates(tmp_path, capsys):
    assert main(["--controllers", "scripted", "--speeds", "1.0", "--seconds", "1.0",
                 "--trials", "2", "--workers", "1", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "| scripted | 1 | 0/2 |" in printed and (tmp_path / "endurance.json").is_file()


def test_table_counts_falls_and_the_first_fall():
    results = [{"controller": "c", "v_des": 1.0, "seed": s, "fell": fell, "seconds_run": t,
                "mean_speed_mps": 1.0, "yaw_drift_deg": y}
               for s, (fell, t, y) in enumerate([(True, 12.5, 10.0), (False, 60.0, -20.0),
                                                 (True, 7.0, 0.0)])]
    row = table(results, 60.0)[2]
    # 2 of 3 fell, the first at 7 s; yaw mean -3.3, std 12.5, largest |drift| 20
    assert row == "| c | 1 | 2/3 | 7.0 | 1.00 ± 0.00 | -3.3 ± 12.5 (20.0) |"
