"""A 10^6-bead run's result costs no more than twice the size of its arrays in resident
memory: the arrays are the library's buffers, not copies of them."""

import json
import subprocess
import sys
import textwrap

CHILD = textwrap.dedent(
    """
    import gc, json, os
    import numpy as np
    import granchain

    import ctypes
    libc = ctypes.CDLL("libc.so.6")

    def rss():
        # Resident memory in use: malloc_trim first hands the heap's free pages back, so
        # that memory freed during the run (the chain, the run's scratch state) is not
        # counted as the result's.
        libc.malloc_trim(0)
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")

    n = 1_000_000
    # 3000 velocity-Verlet steps of a uniform chain struck at bead 1 (the README's scale test).
    cfg = granchain.uniform(n, dt=1e-8, end_time=3e-5)
    granchain.run(granchain.uniform(100, dt=1e-8, end_time=3e-5))  # load everything once
    gc.collect()
    before = rss()
    r = granchain.run(cfg)
    arrays = [r.peaks[c] for c in granchain.Peaks.COLUMNS]
    fs = r.final_state
    arrays += [fs.x, fs.v, fs.a]
    gc.collect()
    after = rss()
    print(json.dumps({"delta": after - before, "nbytes": sum(a.nbytes for a in arrays)}))
    """
)


def test_million_bead_result_costs_at_most_twice_its_arrays():
    out = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, check=True)
    m = json.loads(out.stdout)
    print(f"RSS growth {m['delta'] / 1e6:.1f} MB for {m['nbytes'] / 1e6:.1f} MB of arrays")
    # 9 arrays of 8 bytes per bead = 72 MB. The run's own state and peak table are freed or
    # handed over (the peak table is rebuilt from the columns only to write files), so the
    # growth is about the arrays themselves; a second copy of them would be 2x.
    assert m["delta"] <= 2 * m["nbytes"]
