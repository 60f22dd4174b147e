"""advise then run meets the tolerance; a sweep interrupted by Ctrl-C resumes without
rerunning finished tasks and collects the same table as the command line."""

import json
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import granchain


def test_advise_is_the_cli_json_and_its_advice_meets_the_tolerance(tmp_path, cli):
    # 60 heavy-light beads to bead 30: pilots of a fraction of a second.
    cfg = granchain.alternating(60, 0.5, stop_bead=30, dt=1e-8)
    p = tmp_path / "c.toml"
    p.write_text(cfg.to_toml())
    tol = 1e-6
    adv = granchain.advise(cfg, tol=tol, observable="arrival", methods=["velocity-verlet", "pefrl", "dopri5"])
    want = json.loads(cli("advise", p, "--tol", tol, "--json", "--methods", "velocity-verlet,pefrl,dopri5").stdout)
    # The same recommendation as the command line (pilot CPU times differ run to run).
    for k in ("method", "dt", "rtol", "atol", "feasible", "full_bead", "full_beads", "pilot_beads"):
        assert adv[k] == want[k], k
    assert adv["feasible"] and adv["method"]
    r = granchain.run(cfg, method=adv["method"], dt=adv["dt"], rtol=adv["rtol"], atol=adv["atol"])
    # Reference: rk4 at dt 2.5e-10 s, whose arrival-time error (order 4, against ~1e-9 at
    # dt = 1e-8 s) is below 1e-10 relative, far below tol.
    ref = granchain.run(cfg, method="rk4", dt=2.5e-10)
    bead = 29
    err = abs(r.peaks.time[bead] - ref.peaks.time[bead]) / ref.peaks.time[bead]
    assert err <= tol, (adv["method"], err)


SPEC = """
[base.inline]
chain = {{ kind = "alternating", beads = 60, gamma = 0.5 }}
integrator = {{ method = "velocity-verlet", dt = 1e-8 }}
stop = {{ peak_passed_bead = 40 }}

[sweep]
out = "{out}"

[[axis]]
key = "chain.gamma"
values = [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]

[observables]
peak_times = [30]
energy_error = true
stats = true
"""

CHILD = textwrap.dedent(
    """
    import sys, granchain
    try:
        granchain.sweep(sys.argv[1], jobs=1)
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
    """
)


def test_sweep_resumes_after_ctrl_c_and_equals_the_cli(tmp_path, cli):
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.format(out=tmp_path / "py"))
    p = subprocess.Popen([sys.executable, "-c", CHILD, str(spec)], stdout=subprocess.PIPE, text=True)
    tasks = tmp_path / "py" / "tasks"
    deadline = time.monotonic() + 60
    while not (tasks.exists() and len(list(tasks.glob("*.json"))) >= 2):
        assert time.monotonic() < deadline and p.poll() is None, "the sweep ended before it was interrupted"
        time.sleep(0.01)
    p.send_signal(signal.SIGINT)
    assert p.stdout.readline().strip() == "interrupted"
    p.wait(timeout=30)
    done = len(list(tasks.glob("*.json")))
    assert 2 <= done < 8
    assert not list(tasks.glob(".*tmp*")), "a half-written task file was left"

    res = granchain.sweep(spec)
    assert res.skipped == done and res.ran == 8 - done
    assert res.table.shape == (8, len(res.columns))
    assert res.table.dtype == np.float64
    assert np.array_equal(res["chain.gamma"], [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])

    cli("sweep", "run", spec, "--out", tmp_path / "cli")
    assert (tmp_path / "cli" / "sweep.csv").read_bytes() == (tmp_path / "py" / "sweep.csv").read_bytes()
    assert (tmp_path / "cli" / "sweep.npy").read_bytes() == (tmp_path / "py" / "sweep.npy").read_bytes()
    again = granchain.sweep_collect(tmp_path / "py")
    assert np.array_equal(again.table, res.table)
