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
# The targets run side by side, $JOBS at a time, each for the time given.
fuzz_one() {
  local t=$1 work=build-asan/corpus/$1
  mkdir -p "$work"
  if ! build-asan/fuzz_$t "$work" "fuzz/corpus/$t" -max_total_time="$SECONDS_PER_TARGET" \
      -timeout=10 -rss_limit_mb=4096 -artifact_prefix=build-asan/findings/$t- \
      -print_final_stats=1 > "build-asan/fuzz_$t.log" 2>&1; then
    echo "fuzz: $t found a problem; see build-asan/fuzz_$t.log and build-asan/findings/"
    tail -30 "build-asan/fuzz_$t.log"
    return 1
  fi
  echo "fuzz: $t for ${SECONDS_PER_TARGET} s: $(grep -E "stat::number_of_executed_units" "build-asan/fuzz_$t.log" | tail -1)"
}
status=0
pids=()
for t in "${TARGETS[@]}"; do
  fuzz_one "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$JOBS" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
exit $status
