#!/usr/bin/env bash
# The test command of the README: set-up (MuJoCo library, the Python package in .venv/) + the whole
# workspace's tests in release mode (physics and learning tests are compute-bound; release keeps the suite to
# a few minutes on 2 cores) + the Python package's tests (pytest).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
cd "$root"
cargo test --release --workspace "$@"
"$root/.venv/bin/python" -m pytest -q -p no:cacheprovider "$root/crates/python/tests"
