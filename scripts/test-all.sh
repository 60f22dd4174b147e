#!/usr/bin/env bash
# The README's test command: the Rust test suite, then the Python package (wheel built into
# a virtual environment, its pytest suite, the Python examples). Extra arguments go to
# `cargo test` (CI passes --locked).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release "$@"
# The Python tests compare with the command-line binary of this build.
cargo build --release "$@" --bin granchain
bash scripts/test-python.sh
