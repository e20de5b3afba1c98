#!/usr/bin/env bash
# README's main-job command: set up the machine, build the release configuration and run the
# demo scenario hardware-in-the-loop: the real vigil-cam (one per camera), vigil-gateway and
# vigil-robot-sim processes against the simulated workcell (vigil-hil, hal/sim/hil/README.md).
# Extra arguments go to vigil-hil (e.g. --duration 10, --faults FILE, --realtime). Outputs:
# build/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
./toolchain/setup-debian.sh
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j"$(nproc)" \
  --target vigil-hil vigil-cam vigil-gateway vigil-robot-sim
out="${VIGIL_DEMO_OUT:-build/demo}"
status=0
# Lockstep (vigil-hil's default): simulated time waits for every process, so a loaded machine
# slows the run down instead of dropping frames; pass --realtime for the wall clock.
build/host-release/hal/sim/hil/vigil-hil --scenario hal/sim/scenarios/demo.yaml --out "$out" \
  "$@" || status=$?

# The HTML report: distances, speed limit, cycle times, camera ages, 3D snapshots.
/usr/bin/python3 toolchain/report/vigil_report.py "$out" || status=$?

echo "demo outputs in $out/: report.html (open it in a browser), cycles.jsonl (gateway, per"
echo "  cycle), truth.jsonl (ground truth), snapshots.jsonl, can.log (controller link, candump),"
echo "  summary.json, one log per process"
exit "$status"
