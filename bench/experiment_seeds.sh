#!/usr/bin/env bash
# The learning experiments' headlines across seeds (docs/benchmarks/experiment_seeds.md).
#
#   bench/experiment_seeds.sh BUILD_DIR [SEED ...]
#
# Runs `mforge experiment E --seed S -j JOBS --json` with each experiment's full default configuration
# (E in cbr, hospital, casebase, lm, qlearn, pomdp-cost) for every seed, keeps every output directory
# under out/bench/experiment_seeds/E-S/, and writes the table of headline figures with their mean,
# minimum and maximum to docs/benchmarks/experiment_seeds.md.
# Every experiment derives its fields' and runs' seeds as S + offset + index (indices below 100 000),
# so seeds closer than that share fields and runs; the default seeds, 1 100001 … 900001, give ten
# replications that share nothing (seed 1 is the one docs/results/ holds). Each one redraws
# the test, training and logged fields and the runs' random streams, and so the tuned baseline and
# our library: the spread is the experiment's replication noise, the tuning's included, which the
# bootstrap intervals of one run do not cover. Deterministic: same build, same table (timings aside).
# Needs jq.
# Environment: JOBS (threads per experiment, default 2), EXPERIMENTS (default "cbr hospital casebase
# lm qlearn pomdp-cost"), REUSE=1 (keep the runs whose headline.json exists: rebuild the table only),
# TAG (write the table to out/bench/experiment_seeds/TAG.md instead of docs/).
set -euo pipefail

[[ $# -ge 1 ]] || { echo "usage: $0 BUILD_DIR [SEED ...]" >&2; exit 2; }
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "$1" && pwd)"
shift
seeds=("$@")
[[ ${#seeds[@]} -gt 0 ]] || seeds=(1 100001 200001 300001 400001 500001 600001 700001 800001 900001)
mforge="$build/mforge"
[[ -x "$mforge" ]] || { echo "$mforge not found (build the mforge target)" >&2; exit 2; }
command -v jq >/dev/null || { echo "$0 needs jq (apt-get install jq)" >&2; exit 2; }
jobs="${JOBS:-2}"
read -r -a experiments <<< "${EXPERIMENTS:-cbr hospital casebase lm qlearn pomdp-cost}"
out="$root/out/bench/experiment_seeds"
doc="$root/docs/benchmarks/experiment_seeds.md"
[[ -z "${TAG:-}" ]] || doc="$out/$TAG.md"
mkdir -p "$out"

wall=0  # the runs' wall times, kept ones included
for e in "${experiments[@]}"; do
  for s in "${seeds[@]}"; do
    dir="$out/$e-$s"
    if [[ "${REUSE:-0}" != 1 || ! -s "$dir/headline.json" ]]; then
      mkdir -p "$dir"
      echo "experiment $e --seed $s" >&2
      t0=$(date +%s)
      (cd "$root" && "$mforge" experiment "$e" --seed "$s" -j "$jobs" -q -o "$dir" --json) > "$dir/headline.json.tmp"
      mv "$dir/headline.json.tmp" "$dir/headline.json"
      echo "$(( $(date +%s) - t0 ))" > "$dir/seconds"
      echo "  $(cat "$dir/seconds") s" >&2
    fi
    if [[ -s "$dir/seconds" ]]; then wall=$(( wall + $(cat "$dir/seconds") )); fi
  done
done

# One markdown row per seed from the JSON headlines, then mean / min / max of each numeric column.
# Columns are "header|format|jq expression", format %.1f (a figure), %d (a count) or %s (text).
table() {
  local e="$1"
  shift
  local header="| seed |" rule="|---:|" fmts=() exprs=()
  for spec in "$@"; do
    header+=" ${spec%%|*} |"
    rule+="---:|"
    local rest="${spec#*|}"
    fmts+=("${rest%%|*}")
    exprs+=("${rest#*|}")
  done
  echo "$header"
  echo "$rule"
  local rows=()
  for s in "${seeds[@]}"; do
    local row="| $s |" values=() c
    for ((c = 0; c < ${#exprs[@]}; ++c)); do
      local v
      v=$(jq -r "(${exprs[c]}) // \"nan\"" "$out/$e-$s/headline.json")
      if [[ "$v" == nan ]]; then row+=" – |"
      elif [[ "${fmts[c]}" == %s ]]; then row+=" $v |"; v=nan
      elif [[ "${fmts[c]}" == %d ]]; then row+=" $(printf '%.0f' "$v") |"
      else row+=" $(printf '%.1f' "$v") |"
      fi
      values+=("$v")
    done
    echo "$row"
    rows+=("${values[*]}")
  done
  for stat in mean min max; do
    printf '| %s |' "$stat"
    for ((c = 0; c < ${#exprs[@]}; ++c)); do
      printf '%s\n' "${rows[@]}" | awk -v c=$((c + 1)) -v stat="$stat" -v count="$([[ "${fmts[c]}" == %d ]] && echo 1 || echo 0)" '
        $c != "nan" { v = $c + 0; s += v; if (n == 0 || v < lo) lo = v; if (n == 0 || v > hi) hi = v; ++n }
        END { if (n == 0) { printf " – |"; exit }
              x = stat == "mean" ? s / n : (stat == "min" ? lo : hi)
              if (count && stat != "mean") printf " %d |", x; else printf " %.1f |", x }'
    done
    echo
  done
}

has() { [[ " ${experiments[*]} " == *" $1 "* ]]; }
{
  echo "# The learning experiments across seeds"
  echo
  echo "Regenerate (from the repository root, after building the \`mforge\` target):"
  echo
  echo '```sh'
  echo "${TAG:+TAG=$TAG }bench/experiment_seeds.sh BUILD_DIR ${seeds[*]}"
  echo '```'
  echo
  echo "Machine: $(uname -srm), $(nproc) cores; \`-j $jobs\`; the runs' wall times add up to $wall s."
  echo
  echo "Each row is one complete run of the experiment's full default configuration with \`--seed S\`"
  echo "(seed 1 is what \`docs/results/\` holds). The seed draws everything: the test, training and logged"
  echo "fields, the runs' random streams, and so the tuned static baseline and our library. Every"
  echo "experiment numbers its fields and runs S + offset + index with indices below 100 000, so seeds"
  echo "100 000 apart share nothing, and seeds closer than that share fields (seeds 1 and 2 share 39 of"
  echo "experiment 1's 40 test fields per density). The spread across independent seeds is the"
  echo "experiment's replication noise, the tuning's own included, which a single run's bootstrap or"
  echo "Wilson intervals do not cover. Outputs: \`out/bench/experiment_seeds/EXPERIMENT-S/\`."
  echo
  if has cbr; then
    echo "## Experiment 1: CBR vs NLopt-tuned static GoTo (must-show: ≥ 17 % in both, never fewer solved)"
    echo
    table cbr "Δ distance %|%.1f|.mean_improvement_distance_pct" "Δ steps %|%.1f|.mean_improvement_steps_pct" \
      "CBR solved|%d|.cbr_solved" "static solved|%d|.static_solved" \
      "never fewer solved|%s|if .cbr_never_solves_fewer then \"yes\" else \"no\" end"
    echo
  fi
  if has hospital; then
    echo "## Experiment 2: hospital approach (seed: 23.7 % distance, 24.3 % steps)"
    echo
    table hospital "Δ distance %|%.1f|.improvement_distance_pct" "Δ steps %|%.1f|.improvement_steps_pct" \
      "CBR solved|%d|.cbr_solved" "static solved|%d|.static_solved" "common|%d|.common_runs"
    echo
  fi
  if has casebase; then
    echo "## Experiment 5: learned vs shipped library (must-show: learned ≥ shipped)"
    echo
    table casebase "learned %|%.1f|.learned_improvement_pct" "shipped %|%.1f|.shipped_improvement_pct" \
      "learned − shipped|%.1f|.learned_improvement_pct - .shipped_improvement_pct" \
      "learned solved|%d|.learned_solved" "shipped solved|%d|.shipped_solved" "static solved|%d|.static_solved"
    echo
  fi
  if has lm; then
    echo "## Experiment 3: learning momentum (must-show: LM ≥ 99 % in every set, non-LM lower at 0.20)"
    echo
    table lm "LM min completion %|%.1f|.lm_min_completion * 100" \
      "where|%s|[.series[] | select(.lm)] | min_by(.completion) | \"\\(.set) \\(.series)\"" \
      "ballooning min %|%.1f|[.series[] | select(.lm and (.series | test(\"balloon\")))] | min_by(.completion) | .completion * 100" \
      "non-LM at 0.15 %|%.1f|.nolm_completion_15 * 100" "non-LM at 0.20 %|%.1f|.nolm_completion_20 * 100" \
      "fields (seeds)|%s|[.series[] | \"\\(.set)=\\(.field_seed)\"] | unique | join(\" \")"
    echo
  fi
  if has qlearn; then
    echo "## Experiment 4b: Q-learning on the intercept scenario (must-show: learned beats the hand-written FSA)"
    echo
    table qlearn "learned success %|%.1f|.learned_success * 100" "hand-written FSA %|%.1f|.handmade_success * 100" \
      "learned − FSA|%.1f|(.learned_success - .handmade_success) * 100" "before training %|%.1f|.initial_success * 100" \
      "model-based %|%.1f|.model_based_success * 100"
    echo
  fi
  if has pomdp-cost; then
    echo "## Experiment 4: room clearing, payoff vs cost of failure (must-show: plan ≥ baseline, above from 1000)"
    echo
    table pomdp-cost "plan ≥ baseline at every cost|%s|if .pomdp_at_least_baseline then \"yes\" else \"no\" end" \
      "plan > baseline from 1000|%s|if .pomdp_above_baseline_from_1000 then \"yes\" else \"no\" end" \
      "payoff gap at the last cost|%.1f|(.pomdp_payoff[-1] - .baseline_payoff[-1])"
    echo
  fi
} > "$doc.tmp"
# Keep whatever follows the generated part (the findings) when regenerating.
if [[ -f "$doc" ]] && grep -q '^<!-- notes -->' "$doc"; then
  sed -n '/^<!-- notes -->/,$p' "$doc" >> "$doc.tmp"
fi
mv "$doc.tmp" "$doc"
echo "wrote $doc" >&2
