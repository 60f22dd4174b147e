"""The Python result is the command line's result, bit for bit: the same config through
`granchain run` and through `granchain.run` gives identical peaks, series, snapshots,
contacts, counters and invariants, and `Result.save` writes the same files."""

import json
import math

import numpy as np

import granchain


def _csv_columns(path):
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    rows = [l.split(",") for l in lines[1:]]
    return header, rows


def _same_float(a: float, text: str) -> bool:
    b = float(text)
    return (math.isnan(a) and math.isnan(b)) or a == b


def test_peaks_stats_and_files_equal_the_cli(tmp_path, small_path, cli):
    cli("run", small_path, "--out", tmp_path / "cli")
    cfg = granchain.Config.load(small_path)
    r = granchain.run(cfg)

    header, rows = _csv_columns(tmp_path / "cli" / "peaks.csv")
    assert header == list(granchain.Peaks.COLUMNS)
    assert len(rows) == len(r.peaks) == 80
    for j, name in enumerate(header):
        col = r.peaks[name]
        for i, row in enumerate(rows):
            if name == "bead":
                assert int(row[j]) == col[i]
            else:
                assert _same_float(float(col[i]), row[j]), (name, i, col[i], row[j])

    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    for k, v in summary["stats"].items():
        if k not in ("wall_seconds", "particle_steps_per_second"):  # timings
            assert r.stats[k] == v, k
    assert r.energy == summary["energy"]
    assert r.momentum == summary["momentum"]
    assert r.end_time == summary["end_time"]
    assert r.stop_reason == summary["stop_reason"]

    # The files Result.save writes are the command line's, byte for byte, except the
    # wall-clock fields of summary.json.
    names = r.save(tmp_path / "py")
    assert names == ["peaks.csv", "series.csv", "snapshots.csv", "contacts.json", "config.toml", "summary.json"]
    for name in names[:-1]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    mine = json.loads((tmp_path / "py" / "summary.json").read_text())
    for s in (mine, summary):
        for k in ("wall_seconds", "particle_steps_per_second"):
            s["stats"].pop(k)
    assert mine == summary
    assert r.summary["peaks"] == json.loads((tmp_path / "py" / "summary.json").read_text())["peaks"]


def test_series_and_snapshots_equal_the_cli_csv(tmp_path, small_path, cli):
    cli("run", small_path, "--out", tmp_path / "cli")
    r = granchain.run(granchain.Config.load(small_path))
    header, rows = _csv_columns(tmp_path / "cli" / "series.csv")
    assert header == ["time"] + [f"v_{b}" for b in r.series.beads]
    assert r.series.v.shape == (len(rows), 3)
    for i, row in enumerate(rows):
        assert r.series.t[i] == float(row[0])
        for j in range(3):
            assert r.series.v[i, j] == float(row[1 + j])
    _, snap_rows = _csv_columns(tmp_path / "cli" / "snapshots.csv")
    # trigger,trigger_value,time,bead,displacement,velocity: one row per snapshot and bead
    n = len(r.final_state.x)
    assert len(snap_rows) == n * len(r.snapshots)
    for k, s in enumerate(r.snapshots):
        for i in range(n):
            row = snap_rows[k * n + i]
            assert float(row[2]) == s["time"]
            assert float(row[4]) == s["x"][i] and float(row[5]) == s["v"][i]


def test_method_flags_match_the_cli_flags(tmp_path, small_path, cli):
    """--method/--dt on the command line and method=/dt= in Python are the same override."""
    cli("run", small_path, "--method", "pefrl", "--dt", "5e-8", "--out", tmp_path / "cli")
    r = granchain.run(granchain.Config.load(small_path), method="pefrl", dt=5e-8)
    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert summary["method"]["name"] == r.method["name"] == "pefrl"
    assert r.stats["force_evaluations"] == summary["stats"]["force_evaluations"]
    got = [[None if math.isnan(x) else x for x in (t, v)] for t, v in zip(r.peaks.time, r.peaks.velocity)]
    want = [[p["time"], p["velocity"]] for p in summary["peaks"]]
    assert got == want


def test_final_state_is_the_runs_and_repeatable(small_path):
    """The final state ends where the run ended, and two runs give the same bits (the
    driver is deterministic; the CLI writes no final state to compare with directly, so the
    comparison with the CLI is through peaks, snapshots and counters above)."""
    cfg = granchain.Config.load(small_path)
    a = granchain.run(cfg).final_state
    b = granchain.run(cfg).final_state
    assert a.t == granchain.run(cfg).end_time
    for name in ("x", "v", "a"):
        assert np.array_equal(getattr(a, name), getattr(b, name))


def test_config_round_trip_runs_the_same(tmp_path, small_path):
    cfg = granchain.Config.load(small_path)
    text = cfg.to_toml()
    p = tmp_path / "again.toml"
    p.write_text(text)
    again = granchain.Config.load(p)
    assert again == cfg
    assert again.to_toml() == text
    a, b = granchain.run(cfg), granchain.run(again)
    for name in granchain.Peaks.COLUMNS:
        assert np.array_equal(a.peaks[name], b.peaks[name], equal_nan=name != "bead")
    assert a.stats["steps"] == b.stats["steps"]
