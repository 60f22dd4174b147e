"""Shared fixtures: the repository, the command-line binary built from the same sources, and
small chains that run in a fraction of a second."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(os.environ.get("GRANCHAIN_REPO", pathlib.Path(__file__).resolve().parents[2]))


def _binary() -> pathlib.Path:
    env = os.environ.get("GRANCHAIN_BIN")
    if env:
        return pathlib.Path(env)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "granchain"


@pytest.fixture(scope="session")
def repo() -> pathlib.Path:
    return REPO


@pytest.fixture(scope="session")
def cli():
    """Run the `granchain` binary; returns the CompletedProcess (text mode)."""
    exe = _binary()
    if not exe.exists():
        pytest.fail(f"{exe}: the granchain binary is needed to compare with (cargo build --release)")

    def call(*args, cwd=None, check=True):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, cwd=cwd)
        if check and p.returncode != 0:
            raise AssertionError(f"granchain {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
        return p

    return call


# A short paper chain: 80 beads, stopped once the pulse has passed bead 40, with every
# observer on (series, snapshots, contacts), so that every result file is written.
SMALL = """
[chain]
kind = "alternating"
beads = 80
gamma = 0.5

[integrator]
method = "velocity-verlet"
dt = 2e-8

[stop]
peak_passed_bead = 40

[observe]
snapshot_beads = [11, 20]
snapshot_times = [1e-3]
series_beads = [5, 10, 15]
series_interval = 1e-5
contacts = [3, 12]
"""


@pytest.fixture()
def small_path(tmp_path) -> pathlib.Path:
    p = tmp_path / "small.toml"
    p.write_text(SMALL)
    return p
