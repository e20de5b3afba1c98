#!/usr/bin/env bash
# README's main-job command: set up the machine, build the release configuration and run the
# simulated workcell on the shipped demo scenario. Extra arguments go to vigil-sim.
set -euo pipefail
cd "$(dirname "$0")/.."
./toolchain/setup-debian.sh
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j"$(nproc)" --target vigil-sim
exec build/host-release/hal/sim/vigil-sim --scenario hal/sim/scenarios/demo.yaml "$@"
