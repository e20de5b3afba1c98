#!/usr/bin/env bash
# vigil-cam on a vigil-sim recording (hal/sim/RECORDING.md, "Empty-cell frames"): records a short
# run of a scenario into a temporary folder, then runs vigil-cam standalone (nobody answers on
# the discard port) on one camera's camera.yaml; passes when vigil-cam exits with EXIT and its
# combined output matches every extended regular expression given.
#   cam_on_recording.sh VIGIL_SIM VIGIL_CAM SCENARIO BOARD CAMERA_ID FRAMES "SIM_ARGS" EXIT REGEX...
# FRAMES scenario frames are recorded (after the empty-cell frames) and processed; SIM_ARGS are
# extra vigil-sim arguments (split on spaces; may be empty).
set -u
sim=$1 cam=$2 scenario=$3 board=$4 id=$5 frames=$6 sim_args=$7 want=$8
shift 8
tmp=$(mktemp -d "${TMPDIR:-/tmp}/vigil_cam_recording.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
# shellcheck disable=SC2086  # SIM_ARGS is a list of words
if ! "$sim" --scenario "$scenario" --record "$tmp/rec" --frames "$frames" $sim_args \
  >"$tmp/sim.log" 2>&1; then
  echo "vigil-sim --record failed:" >&2
  cat "$tmp/sim.log" >&2
  exit 1
fi
cmd=("$cam" --board "$board" --camera "$tmp/rec/$id/camera.yaml" --gateway 127.0.0.1:9
  --frames "$frames" --no-pacing)
out=$("${cmd[@]}" 2>&1)
got=$?
if [[ $got -ne $want ]]; then
  printf 'expected exit %s, got %s from: %s\n--- output ---\n%s\n' "$want" "$got" "${cmd[*]}" \
    "$out" >&2
  exit 1
fi
for regex in "$@"; do
  if ! grep -Eq -- "$regex" <<<"$out"; then
    printf 'output of %s does not match /%s/\n--- output ---\n%s\n' "${cmd[*]}" "$regex" \
      "$out" >&2
    exit 1
  fi
done
exit 0
