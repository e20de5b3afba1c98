#!/usr/bin/env bash
# README's test command: set up the machine, build the host debug configuration and run all its
# tests; then the optimised build for the tests that need real-time speed (label hil: the real
# processes under vigil-hil on the wall clock; label paper: the paper's experiments, quick set).
set -euo pipefail
cd "$(dirname "$0")/.."
./toolchain/setup-debian.sh
cmake --preset host-debug
cmake --build --preset host-debug -j"$(nproc)"
ctest --preset host-debug -j"$(nproc)" "$@"
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j"$(nproc)"
ctest --preset host-release -L 'hil|paper' "$@"
