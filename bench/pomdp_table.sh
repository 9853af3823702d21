#!/usr/bin/env bash
# Regenerates docs/benchmarks/pomdp.md: solves the classic benchmarks within their time limits with
# a Release build and tabulates bounds, policy-graph size and exact graph value, peak memory.
#   bench/pomdp_table.sh [BUILD_DIR] [OUT.md]      (needs ../shared/pomdp; ~15 minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build}"
OUT="${2:-docs/benchmarks/pomdp.md}"
MFORGE="$BUILD/mforge"
SHARED="${MFORGE_SHARED_DIR:-../shared}/pomdp/cassandra"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
"$BUILD/bench/rocksample_gen" 4 4 -o "$WORK/RockSample_4_4.POMDP"
"$BUILD/bench/rocksample_gen" 7 8 -o "$WORK/RockSample_7_8.POMDP"

# name | model | time limit (s) | target graph value | extra flags
PROBLEMS=(
  "tiger.95|$SHARED/tiger.95.POMDP|10|19.3|"
  "tiger.95 (≤10 nodes)|$SHARED/tiger.95.POMDP|10|19.3|--max-nodes 10"
  "4x3.95|$SHARED/4x3.95.POMDP|30|1.85|"
  "shuttle.95|$SHARED/shuttle.95.POMDP|30|32.7|"
  "network|$SHARED/network.POMDP|30|290|"
  "tiger-grid|$SHARED/tiger-grid.POMDP|60|2.20|"
  "hallway|$SHARED/hallway.POMDP|60|0.97|"
  "hallway2|$SHARED/hallway2.POMDP|60|0.40|"
  "mit|$SHARED/mit.POMDP|60|0.80|"
  "tag|$SHARED/tag.pomdp|60|-6.4|"
  "RockSample[4,4]|$WORK/RockSample_4_4.POMDP|30|18.9|"
  "RockSample[7,8]|$WORK/RockSample_7_8.POMDP|300|20.3|"
)

{
  echo "# POMDP solver benchmarks"
  echo
  echo "Regenerate with \`bench/pomdp_table.sh $BUILD\` (Release build). Machine: $(nproc) cores,"
  echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(free -g | awk '/Mem:/{print $2}') GiB; $(date -u +%Y-%m-%d)."
  echo "Each row is one \`mforge pomdp solve MODEL --time-limit T\` run; the limit covers the whole"
  echo "command (search, policy-graph construction and improvement, exact evaluation, writing)."
  echo "*graph value* is the exact value from b0 of the emitted closed policy graph (block substitution, UMFPACK or Gauss–Seidel: docs/solver.md);"
  echo "*1% time* is when the lower bound first came within 1% of its final value."
  echo
  echo "| problem | limit (s) | target | 1% time (s) | lower | upper | #alpha | graph nodes | graph value | total (s) | peak RSS (MB) | met |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
} > "$WORK/table.md"

for row in "${PROBLEMS[@]}"; do
  IFS='|' read -r name model limit target flags <<< "$row"
  echo "== $name" >&2
  # shellcheck disable=SC2086
  /usr/bin/time -v -o "$WORK/time.txt" "$MFORGE" pomdp solve "$model" -o "$WORK/out" --time-limit "$limit" \
      --json -q $flags > "$WORK/out.json" || true
  rss=$(awk -F: '/Maximum resident set size/{printf "%.0f", $2/1024}' "$WORK/time.txt")
  python3 - "$WORK/out.json" "$name" "$limit" "$target" "$rss" >> "$WORK/table.md" <<'PY'
import json, sys
path, name, limit, target, rss = sys.argv[1:]
try:
    j = json.load(open(path))
except Exception:
    print(f"| {name} | {limit} | {target} | – | – | – | – | – | failed | – | {rss} | no |"); sys.exit()
met = "yes" if j["graph_value"] >= float(target) and j["time_s"] <= float(limit) * 1.05 else "no"
t1 = j.get("time_to_1pct_s")
print(f"| {name} | {limit} | {target} | {t1:.2f} | {j['lower_bound']:.4f} | {j['upper_bound']:.4f} | "
      f"{j['alpha_vectors']} | {j['graph_nodes']} | {j['graph_value']:.4f} | {j['time_s']:.1f} | {rss} | {met} |")
PY
  tail -1 "$WORK/table.md" >&2
done
mkdir -p "$(dirname "$OUT")"
cp "$WORK/table.md" "$OUT"
echo "wrote $OUT" >&2
