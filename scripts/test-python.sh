#!/usr/bin/env bash
# The Python package: build the wheel from python/ into a fresh virtual environment
# (`pip install ./python`, maturin from PyPI, crates from crates.io through Cargo.lock), run
# its pytest suite against the installed wheel, then the examples of examples/python/ (the
# notebook through nbclient). Needs python3 >= 3.9 with venv, and the release build of the
# command line (`cargo build --release`), which the tests compare with.
#
# Environment: GRANCHAIN_VENV (default target/python-venv), PYTHON (default python3),
# GRANCHAIN_PY_EXTRAS (default: the packages the tests and examples need).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
# The wheel's build reuses the library's release artifacts in the root target/.
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"
# Cargo.lock holds the Python crate's dependencies too: build with exactly those.
export MATURIN_PEP517_ARGS="${MATURIN_PEP517_ARGS:---locked}"
venv="${GRANCHAIN_VENV:-$root/target/python-venv}"
python="${PYTHON:-python3}"
extras="${GRANCHAIN_PY_EXTRAS:-pytest matplotlib pandas nbclient nbformat ipykernel}"

t0=$(date +%s)
rm -rf "$venv"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check $extras
t1=$(date +%s)
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check ./python
t2=$(date +%s)
echo "python: test packages installed in $((t1 - t0)) s; pip install ./python took $((t2 - t1)) s"

# Run from outside python/ so that `import granchain` is the installed wheel, not the sources.
cd "$root/target"
GRANCHAIN_REPO="$root" "$venv/bin/python" -m pytest -q -p no:cacheprovider "$root/python/tests"
t3=$(date +%s)
export MPLBACKEND=Agg
out="$root/target/python-examples"
rm -rf "$out"
"$venv/bin/python" "$root/examples/python/fig6_travel_time.py" --quick --out "$out/fig6"
"$venv/bin/python" "$root/examples/python/error_vs_cost.py" --quick --out "$out/error-vs-cost"
"$venv/bin/python" "$root/examples/python/run_notebook.py" "$root/examples/python/tour.ipynb" --out "$out/tour.ipynb"
t4=$(date +%s)
echo "python: pytest $((t3 - t2)) s, examples $((t4 - t3)) s, total $((t4 - t0)) s"
