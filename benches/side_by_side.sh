#!/usr/bin/env bash
# Two weldpath binaries measured at the same moment: each round runs both at
# once, one pinned to core 0 and the other to core 1 (swapped every round),
# and prints their wall times and, for `solve`, evaluations and generations.
#
#   benches/side_by_side.sh OLD NEW [ROUNDS] -- solve examples/trans-panel.json \
#       --time-limit 30 --generations 10000000 --stagnation 10000000 --seed 1 --threads 1
#
# Needs two cores. On a shared machine the wall clock drifts by more than
# many changes are worth within minutes; run one after the other, two
# binaries meet different moments, side by side they meet the same one (they
# still share the last-level cache). Keep each run on one thread.
set -euo pipefail

if [[ $# -lt 4 ]]; then
  sed -n '2,12p' "$0" >&2
  exit 2
fi
old="$1"
new="$2"
shift 2
rounds=2
if [[ "$1" != "--" ]]; then
  rounds="$1"
  shift
fi
[[ "$1" == "--" ]] || { echo "expected -- before the weldpath arguments" >&2; exit 2; }
shift
command -v taskset >/dev/null || { echo "taskset (util-linux) is needed" >&2; exit 2; }
command -v jq >/dev/null || { echo "jq is needed" >&2; exit 2; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# timed OUT BINARY CORE ARGS...: one run of BINARY on CORE, its stdout in
# OUT.json and its wall time in OUT.ms.
timed() {
  local out="$1" bin="$2" core="$3" start end
  shift 3
  start=$(date +%s%N)
  taskset -c "$core" "$bin" "$@" >"$out.json" 2>/dev/null
  end=$(date +%s%N)
  echo $(((end - start) / 1000000)) >"$out.ms"
}

# summary OUT: wall time, and the solve figures when the output has them.
summary() {
  printf '%6d ms' "$(cat "$1.ms")"
  jq -r 'if .evaluations then "  \(.evaluations) evaluations, \(.generations) generations, J \(.objective)" else "" end' \
    "$1.json" 2>/dev/null || true
}

for ((i = 1; i <= rounds; i++)); do
  if ((i % 2)); then a=0 b=1; else a=1 b=0; fi
  timed "$work/old" "$old" "$a" "$@" &
  timed "$work/new" "$new" "$b" "$@" &
  wait
  echo "round $i (old on core $a, new on core $b)"
  echo "  old $(summary "$work/old")"
  echo "  new $(summary "$work/new")"
done
