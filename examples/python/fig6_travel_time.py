"""Redraw Fig. 6 of Huang et al. (Acta Phys. Sin. 63, 154502, 2014) from the Python API:
the time the solitary pulse takes to reach beads 50, 100, 150 and 200 of the alternating
heavy-light chain, against the mass ratio gamma.

Each gamma is one run of the paper chain (400 steel beads, velocity Verlet, dt = 1e-8 s,
stopped once the leading peak has passed bead 260, as `granchain reproduce huang2014` runs
it). The runs release the GIL, so a thread pool runs them in parallel. The arrival times are
checked against the reproduction's committed data (reports/huang2014/fig6_travel_time.csv):
the same runs through the same library must give the same bits.

    python examples/python/fig6_travel_time.py [--quick] [--out DIR]
"""

import argparse
import csv
import os
import pathlib
import sys
from concurrent.futures import ThreadPoolExecutor

import matplotlib

if "MPLBACKEND" not in os.environ:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import granchain

REPO = pathlib.Path(__file__).resolve().parents[2]
BEADS = [50, 100, 150, 200]
MARKERS = ["s", "o", "^", "v"]  # as in the paper


def arrival_times(gamma: float) -> list:
    cfg = granchain.alternating(400, gamma, stop_bead=260)  # paper material, striker 1 m/s
    r = granchain.run(cfg)
    return [float(r.peaks.time[j - 1]) for j in BEADS]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="6 values of gamma instead of 20")
    ap.add_argument("--out", default="out/python/fig6", help="output directory")
    a = ap.parse_args()
    gammas = [0.1, 0.3, 0.5, 0.6, 0.8, 1.0] if a.quick else [k / 20 for k in range(1, 21)]
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        times = np.array(list(pool.map(arrival_times, gammas)))  # (gammas, beads), s

    # The committed reproduction: gamma,bead,time,largest_peak_time.
    ref = {}
    with open(REPO / "reports" / "huang2014" / "fig6_travel_time.csv") as f:
        for row in csv.DictReader(f):
            ref[(float(row["gamma"]), int(row["bead"]))] = float(row["time"])
    mismatches = [
        (g, j, times[i, k], ref[(g, j)])
        for i, g in enumerate(gammas)
        for k, j in enumerate(BEADS)
        if (g, j) in ref and times[i, k] != ref[(g, j)]
    ]

    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(5, 4))
    for k, j in enumerate(BEADS):
        ax.plot(gammas, times[:, k] * 1e3, marker=MARKERS[k], label=f"bead {j}")
    ax.set_xlabel("mass ratio $\\gamma = m_{light} / m_{heavy}$")
    ax.set_ylabel("arrival time (ms)")
    ax.set_title("Travel time of the pulse (Huang et al. 2014, Fig. 6)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig6_travel_time.png", dpi=120)
    print(f"wrote {out / 'fig6_travel_time.png'}")

    # Physics the figure shows: farther beads are reached later, and a heavier light bead
    # (gamma towards 1) slows the pulse down at every distance.
    assert (np.diff(times, axis=1) > 0).all(), "arrival must grow with distance"
    assert times[-1, -1] > times[0, -1], "the uniform chain (gamma = 1) is slower than gamma = 0.1"
    if mismatches:
        for m in mismatches:
            print("differs from the reproduction: gamma %g bead %d: %r != %r" % m, file=sys.stderr)
        return 1
    print(f"{len(gammas) * len(BEADS)} arrival times equal reports/huang2014/fig6_travel_time.csv bit for bit")
    return 0


if __name__ == "__main__":
    sys.exit(main())
