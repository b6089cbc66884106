#!/usr/bin/env bash
# Sets up (installs what is missing, builds) and runs the push-recovery demo:
# the standing robot pushed forward at the trunk; results go to results/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
./build/mstep run scenarios/demo.yaml --out results/demo
./build/mstep plot results/demo
