#!/usr/bin/env bash
# Installs every build and test dependency of mforge from Debian 12 packages.
# Safe to re-run; needs root (or sudo).
set -euo pipefail

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libsuitesparse-dev libnlopt-cxx-dev libnlopt-dev
  libcgal-dev libgmp-dev libmpfr-dev
  libompl-dev libboost-filesystem-dev libboost-serialization-dev libboost-system-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev libsimdjson-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  graphviz time jq
  # `mforge runtime emit`: cross-build the emitted program for aarch64 and replay it under qemu
  # (tests/emit_test.cpp skips those tests when either is missing).
  g++-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ "${#missing[@]}" -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all packages present" >&2
fi
