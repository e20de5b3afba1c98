#!/usr/bin/env bash
# Idempotent set-up of a fresh Debian 12 machine for building and testing Vigil.
# Runs as root (apt-get). Skips apt entirely when every package is already present, so
# README's commands stay fast on a machine that is already set up.
set -euo pipefail

host_pkgs=(
  build-essential cmake ninja-build pkg-config git clang clang-format
  libeigen3-dev libccd-dev libfcl-dev libqhull-dev libopencv-dev
  liburdfdom-dev liburdfdom-headers-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libdc1394-dev
  libspdlog-dev
  chromium
  python3 python3-numpy python3-opencv python3-can python3-serial
)
# aarch64 cross build of shared/ and hal/ with their unit tests under qemu-aarch64.
# libyaml-cpp-dev:arm64 conflicts with the host one; its headers are arch-independent, so the
# cross build uses the host headers with the arm64 runtime library (see toolchain/aarch64-linux-gnu.cmake).
# hal/iidc is built for aarch64 whenever pkg-config finds libdc1394-dev:arm64; it is not
# installed here because on Debian 12 it pulls an upgrade of the host's systemd (libudev1 must
# match across architectures), which a CI set-up should not do. A board image installs it.
cross_pkgs=(
  g++-aarch64-linux-gnu qemu-user
  libccd-dev:arm64 libyaml-cpp0.7:arm64 liburdfdom-dev:arm64 libgtest-dev:arm64
)

want=("${host_pkgs[@]}")
if [[ "${VIGIL_SETUP_CROSS:-1}" == 1 ]]; then
  want+=("${cross_pkgs[@]}")
fi

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

if [[ $(id -u) -ne 0 ]]; then
  echo "setup-debian: missing packages (${missing[*]}); run as root to install them" >&2
  exit 1
fi
if [[ "${VIGIL_SETUP_CROSS:-1}" == 1 ]] && ! dpkg --print-foreign-architectures | grep -qx arm64; then
  dpkg --add-architecture arm64
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
