#!/usr/bin/env bash
# Builds the libFuzzer targets in build-asan/ (scripts/sanitized_build.sh, the
# build the sanitized tests use too) and runs each for a
# while from its seed corpus in fuzz/corpus/. Any crash, sanitizer report,
# uncaught exception, multi-line error or slow input fails it; the input is
# kept in build-asan/findings/ (turn it into a regression test).
#   scripts/fuzz.sh            30 s a target
#   scripts/fuzz.sh 3600       an hour a target
#   scripts/fuzz.sh 60 cli     one target
# Needs scripts/setup.sh first (the virtual environment's MuJoCo).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-30}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(scenario config robot cli)

source scripts/sanitized_build.sh
configure_sanitized_build
cmake --build build-asan -j "$JOBS" --target $(printf 'fuzz_%s ' "${TARGETS[@]}")

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0}
mkdir -p build-asan/findings
status=0
for t in "${TARGETS[@]}"; do
  work=build-asan/corpus/$t
  mkdir -p "$work"
  echo "fuzz: $t for ${SECONDS_PER_TARGET} s"
  if ! build-asan/fuzz_$t "$work" "fuzz/corpus/$t" -max_total_time="$SECONDS_PER_TARGET" \
      -timeout=10 -rss_limit_mb=4096 -artifact_prefix=build-asan/findings/$t- \
      -print_final_stats=1 > "build-asan/fuzz_$t.log" 2>&1; then
    echo "fuzz: $t found a problem; see build-asan/fuzz_$t.log and build-asan/findings/"
    tail -30 "build-asan/fuzz_$t.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|cov: " "build-asan/fuzz_$t.log" | tail -2
  fi
done
exit $status
