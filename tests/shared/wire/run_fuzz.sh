#!/usr/bin/env bash
# Builds the wire decoder's libFuzzer target (fuzz_decoder.cpp) with clang straight from the
# sources, writes a seed corpus of valid encoded inputs, and fuzzes for a bounded time.
# Usage: tests/shared/wire/run_fuzz.sh [seconds (default 60)] [work dir (default build/fuzz-wire)]
# Crashes are written to the work dir as crash-*; the exit status is non-zero then.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
secs=${1:-60}
work=${2:-$root/build/fuzz-wire}
cxx=${CXX_FUZZ:-clang++}
mkdir -p "$work/corpus" "$work/seeds"
srcs=("$root"/shared/wire/*.cpp)
flags=(-std=c++20 -I"$root" -g -O1 -fno-omit-frame-pointer -fno-sanitize-recover=undefined)

# Seed writer: the same file without the fuzzer runtime (ASan/UBSan on, so seeds are checked).
"$cxx" "${flags[@]}" -fsanitize=address,undefined -DVIGIL_WIRE_FUZZ_SEEDS \
  "$here/fuzz_decoder.cpp" "${srcs[@]}" -o "$work/make_seeds"
"$work/make_seeds" "$work/seeds"

"$cxx" "${flags[@]}" -fsanitize=fuzzer,address,undefined \
  "$here/fuzz_decoder.cpp" "${srcs[@]}" -o "$work/fuzz_decoder"
cd "$work"
./fuzz_decoder -max_total_time="$secs" -max_len=8192 -timeout=10 -rss_limit_mb=1024 \
  -print_final_stats=1 corpus seeds
