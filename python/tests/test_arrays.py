"""dtype, shape and contiguity of every array a result hands out, and that the large ones
are numpy views of the library's own buffers (no second copy)."""

import numpy as np

import granchain


def _check(a, dtype, shape):
    assert isinstance(a, np.ndarray)
    assert a.dtype == dtype, a.dtype
    assert a.shape == shape, a.shape
    assert a.flags.c_contiguous


def test_every_array(small_path):
    r = granchain.run(granchain.Config.load(small_path))
    n = 80
    _check(r.peaks["bead"], np.int64, (n,))
    assert r.peaks["bead"].tolist() == list(range(1, n + 1))
    for name in granchain.Peaks.COLUMNS[1:]:
        _check(r.peaks[name], np.float64, (n,))
    fs = r.final_state
    for a in (fs.x, fs.v, fs.a):
        _check(a, np.float64, (n,))
    s = r.series
    k = len(s.beads)
    _check(s.beads, np.int64, (3,))
    _check(s.t, np.float64, (len(s.t),))
    _check(s.v, np.float64, (len(s.t), k))
    assert np.array_equal(s.column(10), s.v[:, 1])
    assert len(r.snapshots) == 3
    for snap in r.snapshots:
        _check(snap["x"], np.float64, (n,))
        _check(snap["v"], np.float64, (n,))
    for c in r.contacts:
        _check(c["closings"], np.float64, (len(c["closings"]),))
        _check(c["releases"], np.float64, (len(c["releases"]),))


def test_large_arrays_wrap_the_librarys_buffers(small_path):
    r = granchain.run(granchain.Config.load(small_path))
    # numpy keeps the owner of a foreign buffer as .base: the Rust vector's container,
    # not another ndarray (which a copy would have).
    for a in (r.final_state.x, r.final_state.v, r.peaks["time"], r.peaks["bead"]):
        assert not a.flags.owndata
        assert a.base is not None and not isinstance(a.base, np.ndarray)
    # Same object on every access (read once, cached).
    assert r.peaks["time"] is r.peaks["time"]
    assert r.final_state is r.final_state


def test_peak_columns_are_read_only_and_save_still_writes_them(tmp_path, small_path):
    import pytest

    r = granchain.run(granchain.Config.load(small_path))
    with pytest.raises(ValueError):
        r.peaks["time"][0] = 1.0
    fresh = granchain.run(granchain.Config.load(small_path))
    fresh.save(tmp_path / "before")  # the library's own table
    r.save(tmp_path / "after")  # rebuilt from the numpy columns
    for name in ("peaks.csv", "snapshots.csv"):
        assert (tmp_path / "before" / name).read_bytes() == (tmp_path / "after" / name).read_bytes()


def test_to_pandas(small_path):
    import pytest

    pd = pytest.importorskip("pandas")
    r = granchain.run(granchain.Config.load(small_path))
    df = r.peaks.to_pandas()
    assert list(df.columns) == list(granchain.Peaks.COLUMNS[1:]) and df.index.name == "bead"
    assert df.loc[40, "time"] == r.peaks.time[39]
    s = r.series.to_pandas()
    assert list(s.columns) == ["v_5", "v_10", "v_15"] and s.shape == r.series.v.shape
