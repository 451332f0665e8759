#!/usr/bin/env bash
# Two builds of the `scaling` example alternated on one core for a while
# (A B B A A B B A …), each run timed as a whole process, then the best, the
# tenth percentile and the median microseconds per simulation of each:
#
#   benches/alternate.sh OLD NEW [SECONDS] [CELL] [REPEAT]
#   benches/alternate.sh /tmp/scaling-old target/release/examples/scaling 480 trans-panel 5001
#
# OLD and NEW are `scaling` binaries (`cargo build --release --example
# scaling`, copied aside between commits). On a shared machine the wall
# clock swings by up to 2× within minutes; alternating short runs for
# minutes lets both meet the same quiet moments, and the best run of each is
# its speed at the quietest.
set -euo pipefail

if [[ $# -lt 2 ]]; then
  sed -n '2,13p' "$0" >&2
  exit 2
fi
old="$1"
new="$2"
seconds="${3:-300}"
cell="${4:-trans-panel}"
repeat="${5:-5001}"
[[ "$seconds" =~ ^[0-9]+$ && "$repeat" =~ ^[0-9]+$ && "$repeat" -gt 0 ]] || {
  echo "SECONDS and REPEAT are whole numbers, REPEAT above 0" >&2
  exit 2
}
command -v taskset >/dev/null || { echo "taskset (util-linux) is needed" >&2; exit 2; }
for bin in "$old" "$new"; do
  "$bin" simulate "$cell" --repeat 1 >/dev/null || { echo "$bin cannot simulate $cell" >&2; exit 2; }
done

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# once BIN OUT: one timed run of BIN on core 0; µs per simulation appended to OUT.
once() {
  local start end
  start=$(date +%s%N)
  taskset -c 0 "$1" simulate "$cell" --repeat "$repeat" >/dev/null
  end=$(date +%s%N)
  awk -v ns=$((end - start)) -v n="$repeat" 'BEGIN { printf "%.3f\n", ns / 1000 / n }' >>"$2"
}

stop=$(($(date +%s) + seconds))
while (($(date +%s) < stop)); do
  once "$old" "$work/old"
  once "$new" "$work/new"
  once "$new" "$work/new"
  once "$old" "$work/old"
done

# figures NAME FILE: runs, best, tenth percentile and median.
figures() {
  sort -n "$2" | awk -v name="$1" '{ v[NR] = $1 }
    END { printf "%s: %d runs, best %.2f µs (%.0f/s), p10 %.2f µs, median %.2f µs\n",
                 name, NR, v[1], 1e6 / v[1], v[int(NR / 10) + 1], v[int((NR + 1) / 2)] }'
}
figures old "$work/old"
figures new "$work/new"
