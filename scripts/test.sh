#!/usr/bin/env bash
# Sets up (installs what is missing, builds) and runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cd build
ctest --output-on-failure -j "${JOBS:-$(nproc)}"
