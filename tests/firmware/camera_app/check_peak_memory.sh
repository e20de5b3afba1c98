#!/usr/bin/env bash
# check_peak_memory.sh LIMIT_MIB VIGIL_CAM ARGS...: runs vigil-cam, passes when it exits 0 and
# the peak memory it reports (getrusage ru_maxrss) is at most LIMIT_MIB.
set -u
limit=$1
shift
out=$("$@" 2>&1) || { printf 'exit %s\n%s\n' "$?" "$out" >&2; exit 1; }
peak=$(sed -n 's/^peak memory: \([0-9.]*\) MiB$/\1/p' <<<"$out")
[[ -n $peak ]] || { printf 'no peak memory line\n%s\n' "$out" >&2; exit 1; }
echo "peak memory ${peak} MiB (limit ${limit} MiB)"
awk -v p="$peak" -v l="$limit" 'BEGIN { exit !(p <= l) }'
