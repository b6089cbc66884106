#!/usr/bin/env bash
# Builds the C++ core, the command line and the tests with AddressSanitizer
# and UndefinedBehaviorSanitizer in build-asan/, and runs the C++ tests there.
# Any sanitizer report fails the test it happens in. Needs scripts/setup.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."
# The virtual environment's tools (ninja, cmake if pip brought one) come first.
export PATH="$PWD/.venv/bin:$PATH"
JOBS=${JOBS:-$(nproc)}
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMSTEP_SANITIZE=ON \
  -DMSTEP_PYTHON=OFF -DPython_EXECUTABLE="$PWD/.venv/bin/python" >/dev/null
cmake --build build-asan -j "$JOBS"
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
cd build-asan
ctest --output-on-failure -j "$JOBS"
