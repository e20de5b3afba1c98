#!/usr/bin/env bash
# Builds the release configuration and runs every benchmark; each prints our figures next to its
# reference implementation (FCL, qhull, OpenCV) measured in the same run, with the ratio.
set -euo pipefail
cd "$(dirname "$0")/.."
./toolchain/setup-debian.sh
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j"$(nproc)"
status=0
for b in $(find build/host-release/tests -type f -executable -name '*_bench_*' | sort); do
  echo "--- $b"
  "$b" "$@" || status=1
done
exit $status
