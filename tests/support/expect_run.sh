#!/usr/bin/env bash
# Black-box check of an executable: expect_run.sh EXIT_CODE REGEX -- COMMAND [ARGS...]
# Passes when COMMAND exits with EXIT_CODE and its combined stdout+stderr matches the extended
# regular expression REGEX (use '' to skip the output check).
set -u
want=$1 regex=$2
shift 2
[[ ${1:-} == -- ]] && shift
out=$("$@" 2>&1)
got=$?
if [[ $got -ne $want ]]; then
  printf 'expected exit %s, got %s from: %s\n--- output ---\n%s\n' "$want" "$got" "$*" "$out" >&2
  exit 1
fi
if [[ -n $regex ]] && ! grep -Eq -- "$regex" <<<"$out"; then
  printf 'output of %s does not match /%s/\n--- output ---\n%s\n' "$*" "$regex" "$out" >&2
  exit 1
fi
exit 0
