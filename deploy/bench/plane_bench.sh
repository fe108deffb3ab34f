#!/usr/bin/env bash
# Training-plane figures for docs/benchmarks.md (issue 4), on this machine, loopback only.
#   ingest N...   transitions/s taken in by the replay buffer from N workers (no learner, no
#                 rate limit): each worker steps 16 environments for STEPS transitions.
#   buffer        resident memory of a buffer holding 1M transitions, snapshot write and restore.
#   curve S [N]   mean episode return against wall time: `rdip train --local` for S seconds, then
#                 `rdip train --workers N` (default 1) for S seconds, same options; one row per
#                 30 s of each (the runs' own progress files), side by side.
# Usage: deploy/bench/plane_bench.sh BUILD_DIR ingest 1 2 4 | buffer | curve 600 [1]
set -euo pipefail
build=${1:?build dir}; what=${2:?ingest or buffer}; shift 2
svc=$build/services
domain=${RDIP_BENCH_DOMAIN:-30}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

rss_kb() { awk '/VmRSS/ {print $2}' "/proc/$1/status"; }

case $what in
ingest)
  steps=${STEPS:-200000}
  for n in "$@"; do
    "$svc/replay_buffer/replay_buffer" --domain "$domain" --capacity 1000000 --stats-every 0.5 >"$tmp/b.out" 2>&1 &
    b=$!
    sleep 1
    t0=$(date +%s.%N)
    pids=()
    for ((k = 0; k < n; k++)); do
      "$svc/sim_worker/sim_worker" --domain "$domain" --index "$k" --envs 16 --max-steps "$steps" \
        --cvode-fraction 0 >"$tmp/w$k.out" 2>&1 &
      pids+=($!)
    done
    for p in "${pids[@]}"; do wait "$p"; done
    t1=$(date +%s.%N)
    sleep 0.5
    kill -TERM "$b"; wait "$b" || true
    inserted=$(grep -o '[0-9]* inserted' "$tmp/b.out" | awk '{print $1}')
    echo "workers $n: $inserted transitions in $(echo "$t1 - $t0" | bc -l | cut -c1-6) s:" \
         "$(echo "$inserted / ($t1 - $t0)" | bc -l | cut -d. -f1) transitions/s (worker start-up included)"
  done ;;
curve)
  secs=${1:-600}; workers=${2:-1}
  opts=(--steps 100000000 --envs 16 --seed 3 --updates-per-step 0.5 --ep-encoding onehot --rate-scale 0.1
        --progress-every 30 --checkpoint-every 100000)
  timeout -s INT "$secs" "$build/services/rdip/rdip" train --local --run-dir "$tmp/local" "${opts[@]}" >/dev/null 2>&1 || true
  timeout -s INT "$secs" "$build/services/rdip/rdip" train --workers "$workers" --domain "$domain" \
    --run-dir "$tmp/plane" "${opts[@]}" >/dev/null 2>&1 || true
  sleep 5  # the plane's processes finish their checkpoints and snapshots
  echo "local: wall_s updates mean_return"
  awk -F, 'NR > 1 {print $1, $4, $5}' "$tmp/local/progress.csv"
  echo "plane ($workers worker): t_s learner_updates mean_return_of_the_first_worker"
  awk -F, 'NR == 1 {for (i = 1; i <= NF; i++) col[$i] = i}
           NR > 1 && $2 == "learner" {u = $col["updates"]}
           NR > 1 && $2 == "worker" && !k {k = $3}
           NR > 1 && $2 == "worker" && $3 == k && $col["mean_return"] != "" {print $1, u, $col["mean_return"]}' \
    "$tmp/plane/plane_progress.csv" ;;
buffer)
  snap=$tmp/buffer.snapshot
  "$svc/replay_buffer/replay_buffer" --domain "$domain" --capacity 1000000 --snapshot "$snap" \
    --snapshot-every 100000 >"$tmp/b.out" 2>&1 &
  b=$!
  sleep 1
  pids=()
  for k in 0 1; do
    "$svc/sim_worker/sim_worker" --domain "$domain" --index "$k" --envs 16 --max-steps 520000 \
      --cvode-fraction 0 >"$tmp/w$k.out" 2>&1 &
    pids+=($!)
  done
  for p in "${pids[@]}"; do wait "$p"; done
  sleep 1
  rss=$(rss_kb "$b")
  t0=$(date +%s.%N); kill -TERM "$b"; wait "$b" || true; t1=$(date +%s.%N)
  grep stopped "$tmp/b.out"
  raw=$(( (2 * 10 + 1 + 1 + 1) * 4 ))   # obs, next_obs, act, reward, terminal as float32
  echo "resident $((rss / 1024)) MiB for 1M transitions: $((rss * 1024 / 1000000)) B per transition;" \
       "raw float32 $raw B: ratio $(echo "$rss * 1024 / 1000000 / $raw" | bc -l | cut -c1-5)"
  echo "stop with snapshot: $(echo "$t1 - $t0" | bc -l | cut -c1-6) s ($(du -m "$snap" | cut -f1) MB)"
  "$svc/replay_buffer/replay_buffer" --domain "$domain" --capacity 1000000 --snapshot "$snap" >"$tmp/b2.out" 2>&1 &
  b=$!
  for _ in $(seq 100); do grep -q restored "$tmp/b2.out" && break; sleep 0.2; done
  grep restored "$tmp/b2.out"
  kill -TERM "$b"; wait "$b" || true ;;
esac
