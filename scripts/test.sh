#!/usr/bin/env bash
# Sets up (installs what is missing, builds) and runs every test: the C++
# suite (ctest) and the Python suite (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
status=0
(cd build && ctest --output-on-failure -j "${JOBS:-$(nproc)}") || status=$?
.venv/bin/python -m pytest -q -n "${JOBS:-$(nproc)}" tests/python || status=$?
exit $status
