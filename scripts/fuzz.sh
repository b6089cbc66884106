#!/usr/bin/env bash
# Builds the libFuzzer targets with clang in build-fuzz/ and runs each for a
# while from its seed corpus in fuzz/corpus/. Any crash, sanitizer report,
# uncaught exception, multi-line error or slow input fails it; the input is
# kept in build-fuzz/findings/ (turn it into a regression test).
#   scripts/fuzz.sh            30 s a target
#   scripts/fuzz.sh 3600       an hour a target
#   scripts/fuzz.sh 60 cli     one target
# Needs scripts/setup.sh first (the virtual environment's MuJoCo).
set -euo pipefail
cd "$(dirname "$0")/.."
# The virtual environment's tools (ninja, cmake if pip brought one) come first.
export PATH="$PWD/.venv/bin:$PATH"
SECONDS_PER_TARGET=${1:-30}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(scenario config robot cli)

PACKAGES=(clang libclang-rt-14-dev libfuzzer-14-dev)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null \
    || { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null; }
fi

JOBS=${JOBS:-$(nproc)}
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DMSTEP_FUZZ=ON -DMSTEP_TESTS=OFF \
  -DMSTEP_PYTHON=OFF -DPython_EXECUTABLE="$PWD/.venv/bin/python" >/dev/null
cmake --build build-fuzz -j "$JOBS" --target $(printf 'fuzz_%s ' "${TARGETS[@]}")

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0}
mkdir -p build-fuzz/findings
status=0
for t in "${TARGETS[@]}"; do
  work=build-fuzz/corpus/$t
  mkdir -p "$work"
  echo "fuzz: $t for ${SECONDS_PER_TARGET} s"
  if ! build-fuzz/fuzz_$t "$work" "fuzz/corpus/$t" -max_total_time="$SECONDS_PER_TARGET" \
      -timeout=10 -rss_limit_mb=4096 -artifact_prefix=build-fuzz/findings/$t- \
      -print_final_stats=1 > "build-fuzz/fuzz_$t.log" 2>&1; then
    echo "fuzz: $t found a problem; see build-fuzz/fuzz_$t.log and build-fuzz/findings/"
    tail -30 "build-fuzz/fuzz_$t.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|cov: " "build-fuzz/fuzz_$t.log" | tail -2
  fi
done
exit $status
