"""Behaving like a good extension: the GIL is released during a run (another Python thread
keeps running), Ctrl-C raises KeyboardInterrupt promptly and leaves nothing behind, and the
module never replaces Python's SIGINT handler."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import granchain

# A run of several seconds: the paper chain, 400 beads, to bead 260 at dt = 5e-9 s
# (about 3 million velocity-Verlet steps).
LONG = dict(stop_bead=260, dt=5e-9)


def test_another_thread_runs_during_a_run():
    cfg = granchain.alternating(400, 0.5, stop_bead=200, dt=1e-8)
    count = 0
    during = []
    done = threading.Event()

    def worker():
        granchain.run(cfg)
        done.set()

    t = threading.Thread(target=worker)
    t.start()
    # Count Python iterations on this thread while the run is going: with the GIL held by
    # the run they would stall (switch interval 5 ms), with it released they run freely.
    while not done.is_set():
        count += 1
        if count % 1000 == 0:
            during.append(count)
    t.join()
    assert len(during) > 100, f"only {count} iterations of the main thread during the run"


def test_progress_callback_sees_fractions_on_the_calling_thread():
    cfg = granchain.alternating(400, 0.5, stop_bead=200, dt=1e-8)
    seen = []
    me = threading.get_ident()
    granchain.run(cfg, progress=lambda f: seen.append((f, threading.get_ident())))
    fractions = [f for f, _ in seen]
    assert fractions[-1] == 1.0
    assert all(0.0 <= f <= 1.0 for f in fractions)
    assert fractions == sorted(fractions)
    assert {tid for _, tid in seen} == {me}


def test_an_exception_in_the_progress_callback_stops_the_run():
    cfg = granchain.alternating(400, 0.5, **LONG)

    def boom(f):
        raise RuntimeError("stop here")

    t0 = time.monotonic()
    with pytest.raises(RuntimeError, match="stop here"):
        granchain.run(cfg, progress=boom)
    assert granchain._native._interrupt_flag() is False
    granchain.run(granchain.alternating(40, 0.5, stop_bead=20, dt=1e-7))  # still usable


def test_import_leaves_pythons_sigint_handler():
    code = "import signal, granchain; granchain.run(granchain.uniform(20, dt=1e-7)); print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"


CHILD = textwrap.dedent(
    """
    import json, os, sys, time
    import granchain
    cfg = granchain.alternating(400, 0.5, stop_bead=260, dt=5e-9)
    out = sys.argv[1]
    print("ready", flush=True)
    try:
        r = granchain.run(cfg)
        r.save(out)
        print(json.dumps({"finished": True}), flush=True)
    except KeyboardInterrupt:
        caught = time.time()
        # The module can run again at once (its interrupt flag was cleared).
        again = granchain.run(granchain.alternating(40, 0.5, stop_bead=20, dt=1e-7))
        print(json.dumps({"caught": caught, "flag": granchain._native._interrupt_flag(),
                          "again": again.stats["steps"]}), flush=True)
    """
)


@pytest.mark.parametrize("delay", [0.3, 0.9])
def test_ctrl_c_raises_keyboard_interrupt_within_0_2_s(tmp_path, delay):
    import json

    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-c", CHILD, str(out)], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(delay)  # inside the run
    sent = time.time()
    p.send_signal(signal.SIGINT)
    line = p.stdout.readline()
    p.wait(timeout=60)
    res = json.loads(line)
    assert "caught" in res, "the run finished before the signal: make it longer"
    latency = res["caught"] - sent
    print(f"Ctrl-C latency {latency * 1e3:.1f} ms")
    assert latency < 0.2
    assert res["flag"] is False and res["again"] > 0
    assert not out.exists()  # nothing written, not even the directory
