#!/usr/bin/env bash
# Installs what mstep needs and builds it. Safe to run again.
# - Debian: compilers, C++ libraries, GL, Xvfb, ffmpeg, gnuplot (apt-get is
#   skipped when every package is present);
# - PyPI, in the virtual environment .venv: MuJoCo (the version pinned in
#   pyproject.toml), nanobind, scikit-build-core, NumPy, pytest, matplotlib,
#   MuJoCo Menagerie's humanoids (the `menagerie` extra), and Pinocchio and
#   quadprog for the TSID baseline (the `baselines` extra), and Ray for sweeps on a
#   cluster (the `cluster` extra);
# - mstep itself: `pip install .` into .venv, built in ./build with the C++
#   tests, so build/mstep, the tests and the Python package come from one build.
set -euo pipefail
cd "$(dirname "$0")/.."
# The virtual environment's tools (ninja, cmake if pip brought one) come first.
export PATH="$PWD/.venv/bin:$PATH"

PACKAGES=(
  build-essential cmake pkg-config python3-venv
  libeigen3-dev libyaml-cpp-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libglfw3-dev libgl-dev xvfb xauth libgl1-mesa-dri libglx-mesa0 ffmpeg gnuplot-nox
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating the virtual environment .venv"
  "$PYTHON" -m venv .venv
fi
VENV_PY=.venv/bin/python
# The build requirements and dependencies, as pyproject.toml pins them.
mapfile -t REQUIREMENTS < <("$VENV_PY" - <<'PY'
import tomllib
with open("pyproject.toml", "rb") as f:
    p = tomllib.load(f)
reqs = p["build-system"]["requires"] + p["project"]["dependencies"]
reqs += p["project"]["optional-dependencies"]["dev"]
reqs += p["project"]["optional-dependencies"]["menagerie"]
reqs += p["project"]["optional-dependencies"]["baselines"]
reqs += p["project"]["optional-dependencies"]["cluster"]
for r in dict.fromkeys(reqs):
    print(r)
PY
)
"$VENV_PY" -m pip install -q --disable-pip-version-check "${REQUIREMENTS[@]}"

export CMAKE_BUILD_PARALLEL_LEVEL=${JOBS:-$(nproc)}
"$VENV_PY" -m pip install -q --disable-pip-version-check --no-build-isolation --no-deps \
  -C build-dir=build -C cmake.define.MSTEP_TESTS=ON .
