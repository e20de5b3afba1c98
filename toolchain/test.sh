#!/usr/bin/env bash
# README's test command: set up the machine, build the host debug configuration and run its
# tests; then the optimised build for the runs of whole processes (label hil: the real processes
# under vigil-hil, in lockstep and on the wall clock; label paper: the paper's experiments, quick
# set). The hil runs pass in a debug build too (lockstep), but take 15-20x longer there: they run
# once, in the optimised build, to keep the whole suite within CI's time.
set -euo pipefail
cd "$(dirname "$0")/.."
./toolchain/setup-debian.sh
cmake --preset host-debug
cmake --build --preset host-debug -j"$(nproc)"
ctest --preset host-debug -j"$(nproc)" -LE hil "$@"
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j"$(nproc)"
ctest --preset host-release -L 'hil|paper' "$@"
