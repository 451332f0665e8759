#!/usr/bin/env bash
# Scale-out figures on one PostgreSQL database:
#  1. throughput of 1, 2 and 3 nodes with `--workers 1` each: simulator
#     evaluations per second summed over the nodes (`weldpath_evaluations_per_second`);
#  2. the time from a node's SIGKILL to its job running on another node, with
#     the default leases (--lease-ttl 30, --lease-renew 5) unless LEASE_TTL /
#     LEASE_RENEW say otherwise.
#
#   benches/cluster.sh                        # a throwaway PostgreSQL 15 via .ci/postgres
#   PG_URL=postgres://u:p@host/db benches/cluster.sh
#
# Builds the release binary. Each node is a process on this machine, so with
# fewer cores than nodes the sum saturates at the core count.
set -euo pipefail
cd "$(dirname "$0")/.."

LEASE_TTL="${LEASE_TTL:-30}"
LEASE_RENEW="${LEASE_RENEW:-5}"
SAMPLE_S="${SAMPLE_S:-20}"
cargo build --release --locked --bin weldpath
bin=./target/release/weldpath

work="$(mktemp -d)"
pids=()
pg_dir=""
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  [ -n "$pg_dir" ] && .ci/postgres stop "$pg_dir"
  rm -rf "$work"
}
trap cleanup EXIT
if [ -z "${PG_URL:-}" ]; then
  pg_dir="$(mktemp -d /tmp/weldpath-bench-pg.XXXXXX)"
  .ci/postgres start "$pg_dir" 55440
  PG_URL=postgres://postgres@127.0.0.1:55440/postgres
fi
admin="$PG_URL"
base_url="${PG_URL%/*}"

fresh_db() {
  local name="weldpath_bench_$RANDOM$RANDOM"
  psql -q "$admin" -c "CREATE DATABASE $name" >/dev/null
  echo "$base_url/$name"
}

# start_node DB NAME PORT: a node with one worker; its pid goes to `pids`.
start_node() {
  "$bin" serve --addr "127.0.0.1:$3" --db "$1" --workers 1 --node-id "$2" \
    --lease-ttl "$LEASE_TTL" --lease-renew "$LEASE_RENEW" >"$work/$2.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 1 100); do curl -fsS "http://127.0.0.1:$3/readyz" >/dev/null 2>&1 && return; sleep 0.1; done
  echo "node $2 did not start" >&2; exit 1
}

# submit PORT SEED: a long trans-panel job; prints its id.
submit() {
  python3 - "$1" "$2" <<'PY'
import json, sys, urllib.request
layout = json.load(open("examples/trans-panel.json"))
body = {"layout": layout, "parameters": {"population": 100, "generations": 1000000,
        "stagnation_generations": 1000000, "seed": int(sys.argv[2])}}
req = urllib.request.Request(f"http://127.0.0.1:{sys.argv[1]}/v1/jobs", json.dumps(body).encode(),
                             {"content-type": "application/json"})
print(json.load(urllib.request.urlopen(req))["id"])
PY
}

rate() { curl -fsS "http://127.0.0.1:$1/metrics" | awk '/^weldpath_evaluations_total/ {print $2}'; }

echo "== throughput, --workers 1 per node, $(nproc) cores"
for n in 1 2 3; do
  db="$(fresh_db)"
  ports=()
  for i in $(seq 1 "$n"); do
    port=$((18500 + i))
    start_node "$db" "node-$i" "$port"
    ports+=("$port")
  done
  for i in $(seq 1 $((2 * n))); do submit "${ports[0]}" "$i" >/dev/null; done
  sleep 5
  before=0; for p in "${ports[@]}"; do before=$((before + $(rate "$p"))); done
  sleep "$SAMPLE_S"
  after=0; for p in "${ports[@]}"; do after=$((after + $(rate "$p"))); done
  echo "nodes: $n, simulations/s summed: $(( (after - before) / SAMPLE_S ))"
  for pid in "${pids[@]}"; do kill -TERM "$pid"; done
  for pid in "${pids[@]}"; do wait "$pid" || true; done
  pids=()
done

echo "== SIGKILL to resume, --lease-ttl $LEASE_TTL --lease-renew $LEASE_RENEW"
db="$(fresh_db)"
start_node "$db" node-a 18511
id="$(submit 18511 1)"
until curl -fsS "http://127.0.0.1:18511/v1/jobs/$id" | grep -q '"status":"running"'; do sleep 0.1; done
sleep 3
start_node "$db" node-b 18512
kill -KILL "${pids[0]}"
killed=$(date +%s.%N)
until curl -fsS "http://127.0.0.1:18512/v1/jobs/$id" | grep -q '"node":"node-b"'; do sleep 0.05; done
resumed=$(date +%s.%N)
echo "SIGKILL of node-a to its job running on node-b: $(python3 -c "print(f'{$resumed - $killed:.2f}')") s"
