#!/usr/bin/env bash
# README's test command: set up the machine, build the host debug configuration, run all tests.
set -euo pipefail
cd "$(dirname "$0")/.."
./toolchain/setup-debian.sh
cmake --preset host-debug
cmake --build --preset host-debug -j"$(nproc)"
ctest --preset host-debug -j"$(nproc)" "$@"
