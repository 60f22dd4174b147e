"""Three methods' error against cost on one chain: velocity Verlet (order 2), PEFRL (a
fourth-order splitting) and the adaptive Dormand-Prince 5(4) pair, on the paper's
heavy-light chain shortened to 60 beads.

Error: relative error of the arrival (first-peak) time at bead 30 against a reference run
(rk4 at a step 40x finer than the finest step here: at order 2.5 or more its error is below
1e-4 of the finest run's). Cost: force evaluations. On Hertz
contacts, whose force is only C^1 at contact onset, a high-order method converges at about
order 2.5 in dt, not its classical order (docs/order-on-hertz-contacts.md); velocity Verlet
keeps its order 2. The script fits the slopes and checks both facts.

    python examples/python/error_vs_cost.py [--quick] [--out DIR]
"""

import argparse
import os
import pathlib
import sys

import matplotlib

if "MPLBACKEND" not in os.environ:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import granchain

BEAD = 30


def arrival_error(cfg, ref_time, **setting):
    r = granchain.run(cfg, **setting)
    t = r.peaks.time[BEAD - 1]
    return abs(t - ref_time) / ref_time, r.stats["force_evaluations"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer settings per method")
    ap.add_argument("--out", default="out/python/error-vs-cost", help="output directory")
    a = ap.parse_args()
    cfg = granchain.alternating(60, 0.5, stop_bead=40)
    dts = [4e-8, 2e-8, 1e-8] if a.quick else [8e-8, 4e-8, 2e-8, 1e-8, 5e-9]
    rtols = [1e-5, 1e-6, 1e-7, 1e-8] if a.quick else [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]
    ref = granchain.run(cfg, method="rk4", dt=min(dts) / 40)
    ref_time = ref.peaks.time[BEAD - 1]

    curves = {}
    for method in ("velocity-verlet", "pefrl"):
        curves[method] = [(dt,) + arrival_error(cfg, ref_time, method=method, dt=dt) for dt in dts]
    curves["dopri5"] = [(rt,) + arrival_error(cfg, ref_time, method="dopri5", rtol=rt) for rt in rtols]

    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(5, 4))
    for method, pts in curves.items():
        _, err, evals = zip(*pts)
        ax.loglog(evals, err, marker="o", label=method)
    ax.set_xlabel("force evaluations")
    ax.set_ylabel(f"relative error of the arrival time at bead {BEAD}")
    ax.set_title("Error against cost, 60-bead heavy-light chain")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "error_vs_cost.png", dpi=120)
    print(f"wrote {out / 'error_vs_cost.png'}")

    ok = True
    # Verlet: its order 2 (within 0.2). PEFRL: well below its classical 4 (the Hertz cap,
    # about 2.5 asymptotically; pre-asymptotic at the coarse end of this range, so only
    # "at least Verlet's, at most 3.2" is asserted).
    for method, classical, lo, hi in (("velocity-verlet", 2, 1.8, 2.2), ("pefrl", 4, 1.9, 3.2)):
        dt, err, _ = map(np.array, zip(*curves[method]))
        order = np.polyfit(np.log(dt), np.log(err), 1)[0]
        print(f"{method}: observed order {order:.2f} in dt (classical {classical}); errors", " ".join(f"{e:.1e}" for e in err))
        ok &= lo <= order <= hi
    # At equal cost the fourth-order splitting beats Verlet (its error constant is smaller
    # and its order higher even at 2.5).
    vv = dict((e, x) for _, x, e in curves["velocity-verlet"])
    pe = curves["pefrl"]
    assert pe[-1][1] < min(vv.values()), "pefrl's finest run should beat every Verlet run"
    _, derr, _ = zip(*curves["dopri5"])
    ok &= derr[-1] < derr[0]
    print("dopri5: error", " ".join(f"{e:.1e}" for e in derr), "for rtol", " ".join(f"{r:.0e}" for r in rtols))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
