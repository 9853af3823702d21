#!/usr/bin/env bash
# The main job: solve the room-clearing POMDP into a policy graph, evaluate it exactly and by
# simulation, turn the policy graph into a MissionLab CDL mission (cdlgen with the example's binding
# file), check that the mission lowers and verify it, run it in the simulator (occupied and empty
# room), emit it as a robot program, build that and replay the recorded sensor stream through it.
# Then the learning flow: QLEARN online, an MDP from its logs, the trained robot saving what it
# learned, GoTo_CBR with a learned case library, CBR learning online. Artifacts go to out/demo/.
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
echo
# The mission in the simulator: one world where the room is occupied, one where it is empty (the
# worlds' sound sources reproduce the model's microphone at the door, examples/room_clearing/README.md).
EX=examples/room_clearing
for ROOM in occupied empty; do
  echo "== mforge run $OUT/room_clearing.cdl --world $EX/room_$ROOM.ovl"
  "$MFORGE" run "$OUT/room_clearing.cdl" --world "$EX/room_$ROOM.ovl" --seed 1 --max-steps 1000 \
    --svg "$OUT/room_$ROOM.svg" --log "$OUT/room_$ROOM.jsonl" --record-io "$OUT/room_${ROOM}_io"
  echo "picture: $OUT/room_$ROOM.svg; run log: $OUT/room_$ROOM.jsonl"
  echo
done
echo "== mforge runtime emit: the same mission as a dependency-free robot program ($OUT/room_clearing_robot)"
rm -rf "$OUT/room_clearing_robot"
"$MFORGE" runtime emit "$OUT/room_clearing.cdl" -o "$OUT/room_clearing_robot"
make -s -C "$OUT/room_clearing_robot"
IO="$OUT/room_occupied_io/RoomClearer"
"$OUT/room_clearing_robot/mission" < "$IO/sensors.txt" > "$OUT/room_occupied_io/replayed.txt"
if cmp -s "$OUT/room_occupied_io/replayed.txt" "$IO/commands.txt"; then
  echo "the robot program replays the simulator's sensor stream to the same commands, byte for byte"
else
  echo "the robot program's commands differ from the simulator's" >&2
  exit 1
fi
echo
# A second example: a slow robot intercepts a target driving along a road (examples/intercept/).
INTERCEPT=examples/intercept
echo "== mforge run $INTERCEPT/intercept_fsa.cdl --world $INTERCEPT/intercept.ovl"
"$MFORGE" run "$INTERCEPT/intercept_fsa.cdl" --world "$INTERCEPT/intercept.ovl" --seed 1 --max-steps 300 \
  --svg "$OUT/intercept.svg"
echo "picture: $OUT/intercept.svg"
echo
# The second flow: learning from runs. QLEARN learns online over episodes (the table carried from one
# to the next), the same logs give a model-based table, and the trained robot program keeps learning
# and saves what it learned. Then GoTo_CBR with the case library experiment 1 learned
# (docs/results/cbr-library.json) against the static GoTo on a random field, and CBR learning online.
echo "== mforge run $INTERCEPT/intercept_qlearn.cdl --episodes 40 (QLEARN, the Q-table carried)"
rm -f "$OUT/intercept_q.json" "$OUT"/intercept_q-*.jsonl
"$MFORGE" run "$INTERCEPT/intercept_qlearn.cdl" --world "$INTERCEPT/intercept.ovl" --seed 1 --max-steps 300 \
  --episodes 40 --qtable "$OUT/intercept_q.json" --log "$OUT/intercept_q.jsonl" 2>&1 | tail -n 1
echo "learned table: $OUT/intercept_q.json; logs: $OUT/intercept_q-0.jsonl ... -39.jsonl"
echo
echo "== mforge rltrain pi --from-logs: the MDP the 40 logs estimate, solved by policy iteration"
"$MFORGE" rltrain pi --from-logs "$OUT"/intercept_q-*.jsonl --qtable-out "$OUT/intercept_q_model.json" \
  --model-out "$OUT/intercept_q_model.mdp" | sed -n '1,12p'
echo
echo "== the trained robot: runtime emit --qtable, replay a recorded run, save the table it ends with"
cp "$OUT/intercept_q.json" "$OUT/intercept_q_before.json"
"$MFORGE" run "$INTERCEPT/intercept_qlearn.cdl" --world "$INTERCEPT/intercept.ovl" --seed 41 --max-steps 300 \
  --qtable "$OUT/intercept_q.json" --record-io "$OUT/intercept_q_io" 2>&1 | sed -n '1,1p'
rm -rf "$OUT/intercept_robot"
"$MFORGE" runtime emit "$INTERCEPT/intercept_qlearn.cdl" --qtable "$OUT/intercept_q_before.json" -o "$OUT/intercept_robot"
make -s -C "$OUT/intercept_robot"
IO="$OUT/intercept_q_io/hunter"
"$OUT/intercept_robot/mission" --save-qtable "$OUT/intercept_q_robot.json" < "$IO/sensors.txt" > "$IO/replayed.txt"
if cmp -s "$IO/replayed.txt" "$IO/commands.txt"; then
  echo "the trained robot replays the run byte for byte and saved its table: $OUT/intercept_q_robot.json"
else
  echo "the trained robot's commands differ from the simulator's" >&2
  exit 1
fi
echo
echo "== GoTo (static gains) and GoTo_CBR (docs/results/cbr-library.json) on a random field of density 0.2"
"$MFORGE" sim field --density 0.2 --size 100x100 --seed 1 --start 5,50 --goal 95,50 -o "$OUT/field.ovl"
"$MFORGE" run bench/missions/goto.cdl --world "$OUT/field.ovl" --seed 1 --max-steps 3000 \
  --svg "$OUT/field_goto.svg" 2>&1 | sed -n '1,1p'
"$MFORGE" run bench/missions/goto_cbr.cdl --world "$OUT/field.ovl" --seed 1 --max-steps 3000 \
  --cases docs/results/cbr-library.json --svg "$OUT/field_cbr.svg" --log "$OUT/field_cbr.jsonl" 2>&1 | sed -n '1,1p'
"$MFORGE" sim plot-log "$OUT/field_cbr.jsonl" -o "$OUT/field_cbr_log.svg"
echo "pictures: $OUT/field_goto.svg, $OUT/field_cbr.svg (the paths), $OUT/field_cbr_log.svg (the cases over time)"
echo
echo "== GoTo_CBR learning online over 5 episodes (--cbr-learn, the library carried and saved)"
"$MFORGE" run bench/missions/goto_cbr.cdl --world "$OUT/field.ovl" --seed 1 --max-steps 3000 --episodes 5 \
  --cases docs/results/cbr-library.json --cbr-learn --cases-out "$OUT/cbr_learned.json" 2>&1 | tail -n 2
"$MFORGE" casebase show "$OUT/cbr_learned.json" --svg "$OUT/cbr_learned.svg" | sed -n '1,4p'
echo "picture of the cases: $OUT/cbr_learned.svg"
