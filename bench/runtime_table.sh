#!/usr/bin/env bash
# Regenerates the numbers of docs/benchmarks/runtime.md: the runtime's cost per cycle (runtime_bench)
# and the stripped size of an emitted mission program (sample_hospital.cdl) for x86-64 and, when the
# cross compiler is installed, aarch64 (dynamically and statically linked).
#   bench/runtime_table.sh [BUILD_DIR] [SHARED_DIR]     (defaults: build, ../shared)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build}"
SHARED="${2:-../shared}"
MISSION="$SHARED/missionlab/demos/usability_demos-2000/sample_hospital.cdl"
OUT="$(mktemp -d)"
trap 'rm -rf "$OUT"' EXIT

echo "== runtime_bench (CPU time is the figure to quote on a shared machine)"
"$BUILD/bench/runtime_bench" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

size() { stat -c %s "$1"; }
echo "== emitted program size: $MISSION"
"$BUILD/mforge" runtime emit "$MISSION" -o "$OUT/x86" >/dev/null 2>&1
cp -r "$OUT/x86" "$OUT/x86s"
make -s -C "$OUT/x86"
make -s -C "$OUT/x86s" LDFLAGS=-static
strip -o "$OUT/x86.bin" "$OUT/x86/mission"
strip -o "$OUT/x86s.bin" "$OUT/x86s/mission"
echo "x86-64  dynamic (libstdc++ shared)  stripped: $(size "$OUT/x86.bin") bytes"
echo "x86-64  static                      stripped: $(size "$OUT/x86s.bin") bytes"
if command -v aarch64-linux-gnu-g++ >/dev/null; then
  cp -r "$OUT/x86" "$OUT/arm"
  cp -r "$OUT/x86" "$OUT/arms"
  make -s -C "$OUT/arm" CXX=aarch64-linux-gnu-g++
  make -s -C "$OUT/arms" CXX=aarch64-linux-gnu-g++ LDFLAGS=-static
  aarch64-linux-gnu-strip -o "$OUT/arm.bin" "$OUT/arm/mission"
  aarch64-linux-gnu-strip -o "$OUT/arms.bin" "$OUT/arms/mission"
  echo "aarch64 dynamic (libstdc++ shared)  stripped: $(size "$OUT/arm.bin") bytes"
  echo "aarch64 static                      stripped: $(size "$OUT/arms.bin") bytes"
fi
