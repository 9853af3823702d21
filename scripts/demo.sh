#!/usr/bin/env bash
# The main job: solve the room-clearing POMDP into a policy graph, evaluate it exactly and by
# simulation, turn the policy graph into a MissionLab CDL mission (cdlgen with the example's binding
# file), check that the mission lowers and verify it. Artifacts go to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${1:-build}"
MFORGE="$BUILD_DIR/mforge"
OUT=out/demo
mkdir -p "$OUT"
MODEL=examples/room_clearing/room_clearing.POMDP
BINDING=examples/room_clearing/room_clearing.bind.json
MISSIONLAB_LIB=../shared/missionlab/lib

echo "== mforge pomdp info $MODEL"
"$MFORGE" pomdp info "$MODEL"
echo
echo "== mforge pomdp solve $MODEL -o $OUT/room_clearing --time-limit 10"
"$MFORGE" pomdp solve "$MODEL" -o "$OUT/room_clearing" --time-limit 10 --max-backups 20000
echo
echo "== mforge pomdp eval (exact and 10000 simulated runs)"
"$MFORGE" pomdp eval "$MODEL" --policy "$OUT/room_clearing.policy.json" --exact --sims 10000 --seed 1
"$MFORGE" pomdp dot "$MODEL" --policy "$OUT/room_clearing.policy.json" -o "$OUT/room_clearing.svg"
echo
echo "policy graph ($OUT/room_clearing.pg: id action successor-per-observation):"
cat "$OUT/room_clearing.pg"
echo "picture: $OUT/room_clearing.svg"
echo
echo "== mforge cdlgen: policy graph -> MissionLab mission ($BINDING)"
"$MFORGE" cdlgen --pomdp "$MODEL" --policy "$OUT/room_clearing.policy.json" --bind "$BINDING" \
  -o "$OUT/room_clearing.cdl"
echo
echo "== mforge cdl check $OUT/room_clearing.cdl (mforge's library, then MissionLab's when present)"
"$MFORGE" cdl check "$OUT/room_clearing.cdl"
if [ -d "$MISSIONLAB_LIB" ]; then "$MFORGE" cdl check "$OUT/room_clearing.cdl" --lib "$MISSIONLAB_LIB"; fi
echo
echo "== mforge verify $OUT/room_clearing.cdl"
"$MFORGE" verify "$OUT/room_clearing.cdl"
echo "mission: $OUT/room_clearing.cdl (committed copy: examples/room_clearing/room_clearing.cdl)"
