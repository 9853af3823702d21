#!/usr/bin/env bash
# One command on a fresh Debian 12 machine: install dependencies, configure a Release build, build
# everything, and run the main job (scripts/demo.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh
BUILD_DIR="${BUILD_DIR:-build}"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" --parallel "$(nproc)"
./scripts/demo.sh "$BUILD_DIR"
