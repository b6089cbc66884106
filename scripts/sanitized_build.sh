# Sourced by scripts/sanitize.sh and scripts/fuzz.sh: the one build, in
# build-asan/, that both use. clang, with AddressSanitizer and
# UndefinedBehaviorSanitizer everywhere and libFuzzer's coverage
# instrumentation, so that the C++ tests and the fuzz targets share every
# object file. Line tables only: sanitizer reports keep file and line,
# without the compile time of full debug information. -O2 rather than -O1:
# on 2 cores the build took 343 s against 318 s, the tests 458 s against 590 s.
# Needs scripts/setup.sh first (the virtual environment's MuJoCo and ninja).

export PATH="$PWD/.venv/bin:$PATH"
JOBS=${JOBS:-$(nproc)}

# Debian's clang and the runtimes of its sanitizers and of libFuzzer.
ensure_clang() {
  local packages=(clang libclang-rt-14-dev libfuzzer-14-dev) missing=() p sudo=
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null \
    || { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null; }
}

configure_sanitized_build() {
  ensure_clang
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
    -DMSTEP_SANITIZE=ON -DMSTEP_FUZZ=ON -DMSTEP_TESTS=ON -DMSTEP_PYTHON=OFF \
    -DPython_EXECUTABLE="$PWD/.venv/bin/python" >/dev/null
}
