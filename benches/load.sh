#!/usr/bin/env bash
# Latency of GET /v1/jobs/{id} at a fixed rate while every worker is busy.
#
#   benches/load.sh            # 500 requests/s for 30 s
#   RATE=1000 DURATION=10s benches/load.sh
#   DB=postgres://user:password@host/database benches/load.sh   # against PostgreSQL
#
# Builds the release binary, starts the service on a fresh database on
# 127.0.0.1, fills every worker slot with long optimization jobs (plus a queue
# behind them), then runs `oha` (installed with `cargo install oha --locked`
# when missing) against one job and prints p50/p99. The service is stopped
# at the end. On a small machine the load generator competes with the
# workers for the same cores; the numbers say so.
set -euo pipefail
cd "$(dirname "$0")/.."

RATE="${RATE:-500}"
DURATION="${DURATION:-30s}"
PORT="${PORT:-18480}"
WORKERS="${WORKERS:-$(nproc)}"
BASE="http://127.0.0.1:${PORT}"

command -v oha >/dev/null || cargo install oha --locked
cargo build --release --locked --bin weldpath

work="$(mktemp -d)"
./target/release/weldpath serve --addr "127.0.0.1:${PORT}" --db "${DB:-${work}/bench.db}" --workers "${WORKERS}" \
  >"${work}/server.log" 2>&1 &
server=$!
cleanup() {
  kill -TERM "${server}" 2>/dev/null || true
  wait "${server}" 2>/dev/null || true
  rm -rf "${work}"
}
trap cleanup EXIT

for _ in $(seq 1 100); do
  curl -fsS "${BASE}/readyz" >/dev/null 2>&1 && break
  sleep 0.1
done

# Long generation-bounded jobs on the trans-panel cell: one per worker, and as many queued.
layout_id="$(curl -fsS -H 'content-type: application/json' --data-binary @examples/trans-panel.json \
  "${BASE}/v1/layouts" | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')"
job_id=""
for i in $(seq 1 $((2 * WORKERS))); do
  body="{\"layout_id\":\"${layout_id}\",\"parameters\":{\"population\":100,\"generations\":1000000,\"stagnation_generations\":1000000,\"seed\":${i}}}"
  id="$(curl -fsS -H 'content-type: application/json' -d "${body}" "${BASE}/v1/jobs" \
    | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')"
  job_id="${job_id:-$id}"
done
sleep 2
busy="$(curl -fsS "${BASE}/metrics" | awk '/^weldpath_worker_slots_busy/ {print $2}')"
echo "workers: ${WORKERS}, busy slots: ${busy}, cores: $(nproc)"

oha --no-tui -q "${RATE}" -z "${DURATION}" --output-format json "${BASE}/v1/jobs/${job_id}" >"${work}/oha.json"
python3 - "${work}/oha.json" "${RATE}" "${DURATION}" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
p = r["latencyPercentiles"]
codes = r.get("statusCodeDistribution", {})
print(f"GET /v1/jobs/{{id}} at {sys.argv[2]} req/s for {sys.argv[3]}: "
      f"p50 {p['p50'] * 1000:.2f} ms, p99 {p['p99'] * 1000:.2f} ms, "
      f"achieved {r['summary']['requestsPerSec']:.0f} req/s, status codes {codes}")
PY
curl -fsS "${BASE}/metrics" | grep -E '^weldpath_(evaluations_per_second|worker_slots_busy|queue_depth)'
