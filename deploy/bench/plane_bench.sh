#!/usr/bin/env bash
# Training-plane figures for docs/benchmarks.md (issue 4), on this machine, loopback only.
#   ingest N...   transitions/s taken in by the replay buffer from N workers (no learner, no
#                 rate limit): each worker steps 16 environments for STEPS transitions.
#   durability [N] transitions/s from N workers (default 2) into a buffer without and with its
#                 durable log (--snapshot), alternating ROUNDS times (default 3), and the log's size.
#   faults [WAIT] a worker, the buffer and the learner killed with SIGKILL in turn inside
#                 `rdip train --workers 2`: time back to 90 % of each one's rate, what was lost.
#   buffer        resident memory of a buffer holding 1M transitions, snapshot write and restore.
#   curve S [N]   mean episode return against wall time: `rdip train --local` for S seconds, then
#                 `rdip train --workers N` (default 1) for S seconds, same options; one row per
#                 30 s of each (the runs' own progress files), side by side.
# Usage: deploy/bench/plane_bench.sh BUILD_DIR ingest 1 2 4 | durability [2] | faults [40] | buffer | curve 600 [1]
set -euo pipefail
usage() { echo "usage: plane_bench.sh BUILD_DIR ingest N... | durability [N] | faults [WAIT] | buffer | curve SECONDS [WORKERS]" >&2; exit 2; }
(($# >= 2)) || usage
build=$1; what=$2; shift 2
svc=$build/services
domain=${RDIP_BENCH_DOMAIN:-30}
[[ $domain =~ ^[0-9]+$ && $domain -le 232 ]] || { echo "plane_bench: RDIP_BENCH_DOMAIN must be 0..232" >&2; exit 2; }
for b in replay_buffer sim_worker; do
  [[ -x $svc/$b/$b ]] || { echo "plane_bench: no $svc/$b/$b (build first)" >&2; exit 2; }
done
is_count() { [[ $1 =~ ^[1-9][0-9]*$ ]]; }
tmp=$(mktemp -d)
# On any exit: the services this script started are stopped, and a failure shows their logs.
finish() {
  local status=$?
  for p in $(jobs -p); do kill -TERM "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  if ((status != 0)); then
    for f in "$tmp"/*.out; do [[ -s $f ]] && { echo "== $(basename "$f")" >&2; tail -n 5 "$f" >&2; }; done
  fi
  rm -rf "$tmp"
}
trap finish EXIT

rss_kb() { awk '/VmRSS/ {print $2}' "/proc/$1/status"; }

# One ingest run: N workers of STEPS transitions each into a buffer started with the remaining
# arguments. Sets inserted, secs, rate (transitions/s, worker start-up included) and log_bytes (the
# buffer's log beside $tmp/snap when the workers are done, before the stop's snapshot).
ingest_once() {
  local n=$1; shift
  rm -f "$tmp"/snap*
  "$svc/replay_buffer/replay_buffer" --domain "$domain" --capacity 1000000 --stats-every 0.5 "$@" >"$tmp/b.out" 2>&1 &
  local b=$!
  sleep 1
  local t0 t1 k pids=()
  t0=$(date +%s.%N)
  for ((k = 0; k < n; k++)); do
    "$svc/sim_worker/sim_worker" --domain "$domain" --index "$k" --envs 16 --max-steps "$steps" \
      --cvode-fraction 0 >"$tmp/w$k.out" 2>&1 &
    pids+=($!)
  done
  for p in "${pids[@]}"; do wait "$p"; done
  t1=$(date +%s.%N)
  log_bytes=$( (cat "$tmp"/snap.log.* 2>/dev/null || true) | wc -c)
  sleep 0.5
  sent=$(cat "$tmp"/w*.out | (grep -o 'sent [0-9]*' || true) | awk '{s += $2} END {print s + 0}')
  if [[ ${kill_buffer:-} ]]; then
    kill -KILL "$b"; wait "$b" 2>/dev/null || true
    inserted=$sent
  else
    kill -TERM "$b"; wait "$b" || true
    inserted=$(grep -o '[0-9]* inserted' "$tmp/b.out" | awk '{print $1}')
  fi
  secs=$(echo "$t1 - $t0" | bc -l)
  rate=$(echo "$inserted / $secs" | bc -l | cut -d. -f1)
}

steps=${STEPS:-200000}
is_count "$steps" || { echo "plane_bench: STEPS must be >= 1, got '$steps'" >&2; exit 2; }
case $what in
ingest)
  (($#)) || usage
  for n in "$@"; do is_count "$n" || { echo "plane_bench: worker counts must be >= 1, got '$n'" >&2; exit 2; }; done
  for n in "$@"; do
    ingest_once "$n"
    echo "workers $n: $inserted transitions in $(echo "$secs" | cut -c1-6) s: $rate transitions/s (worker start-up included)"
  done ;;
durability)
  # The cost of the buffer's durability (issue 27): the same ingest into a buffer without a
  # snapshot (acknowledged from memory) and one with --snapshot (every batch logged and synced
  # before it is acknowledged; no periodic snapshot during the run), alternating, ROUNDS times.
  n=${1:-2}; rounds=${ROUNDS:-3}
  if ! is_count "$n" || ! is_count "$rounds"; then echo "plane_bench: WORKERS and ROUNDS must be >= 1" >&2; exit 2; fi
  mem=(); logged=()
  for ((r = 1; r <= rounds; r++)); do
    ingest_once "$n"
    echo "round $r, memory: $inserted transitions, $rate transitions/s"
    mem+=("$rate")
    ingest_once "$n" --snapshot "$tmp/snap" --snapshot-every 100000
    echo "round $r, logged: $inserted transitions, $rate transitions/s, log $((log_bytes / 1048576)) MiB" \
         "($((log_bytes / inserted)) B per transition)"
    logged+=("$rate")
  done
  # Medians: on a shared machine single rounds swing by 2x either way.
  median() { printf '%s\n' "$@" | sort -n | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
  m_mem=$(median "${mem[@]}"); m_log=$(median "${logged[@]}")
  echo "median: memory $m_mem, logged $m_log transitions/s; logged / memory $(echo "$m_log / $m_mem" | bc -l | cut -c1-5)"
  # SIGKILL once the workers are done (all acknowledged), then a restart: what it restores from
  # the log alone, and how long that takes.
  kill_buffer=1 ingest_once "$n" --snapshot "$tmp/snap" --snapshot-every 100000
  t0=$(date +%s.%N)
  "$svc/replay_buffer/replay_buffer" --domain "$domain" --capacity 1000000 --snapshot "$tmp/snap" >"$tmp/b2.out" 2>&1 &
  b=$!
  for _ in $(seq 600); do grep -q restored "$tmp/b2.out" && break; sleep 0.1; done
  t1=$(date +%s.%N)
  kill -TERM "$b"; wait "$b" || true
  echo "after SIGKILL: the workers sent $sent; $(grep -o 'restored [0-9]* transitions' "$tmp/b2.out")," \
       "ready $(echo "$t1 - $t0" | bc -l | cut -c1-5) s after the restart ($(grep -o 'in [0-9.]* s$' "$tmp/b2.out") restoring)" ;;
curve)
  secs=${1:-600}; workers=${2:-1}
  if ! is_count "$secs" || ! is_count "$workers"; then echo "plane_bench: SECONDS and WORKERS must be >= 1" >&2; exit 2; fi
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
faults)
  # Each service killed with SIGKILL in turn inside `rdip train --workers 2` (a worker, the
  # buffer, the learner; WAIT s apart, default 40): for each, the seconds until its rate is back
  # to 90 % of its median over the 10 s before the kill (plane_progress.csv, every 0.5 s), and
  # what was lost (the learner: updates since its checkpoint; the buffer: acknowledged vs restored).
  wait_s=${1:-40}
  is_count "$wait_s" || { echo "plane_bench: WAIT must be >= 1" >&2; exit 2; }
  run=$tmp/run
  "$build/services/rdip/rdip" train --workers 2 --run-dir "$run" --domain "$domain" --steps 1000000000 --envs 16 \
    --learning-starts 2000 --batch 64 --actor-hidden 64,64 --critic-hidden 64,64 --progress-every 0.5 \
    --checkpoint-every 10 >"$tmp/plane.out" 2>&1 &
  plane=$!
  t0=$(date +%s.%N)
  kills=()
  for who in sim_worker/0 replay_buffer learner; do
    sleep "$wait_s"
    pid=$(awk -v n="$who" '$1 == n {print $2}' "$run/plane.pids")
    kills+=("$who $(echo "$(date +%s.%N) - $t0" | bc -l)")
    kill -KILL "$pid"
  done
  sleep "$wait_s"
  kill -INT "$plane"; wait "$plane" || true
  for k in "${kills[@]}"; do
    read -r who at <<<"$k"
    case $who in
      sim_worker/0) kind=worker key=sim_worker/0 col=steps_per_s ;;
      replay_buffer) kind=buffer key=replay_buffer col=inserts_per_s ;;
      learner) kind=learner key=learner col=updates_per_s ;;
    esac
    awk -F, -v kind="$kind" -v key="$key" -v col="$col" -v at="$at" '
      NR == 1 {for (i = 1; i <= NF; i++) c[$i] = i; next}
      $2 != kind || $3 != key {next}
      $1 < at && $1 >= at - 10 {pre[++n] = $c[col]; last_updates = $c["updates"]; last_inserted = $c["inserted"]}
      # The monitor shows a dead process'"'"'s last report until its successor'"'"'s: the outage counts
      # from the kill to the first row that is the successor'"'"'s and at 90 % of the rate.
      $1 >= at && !after_seen && kind == "learner" && $c["updates"] != last_updates {after_seen = 1; resumed = $c["updates"]}
      $1 >= at && kind == "buffer" && $c["inserted"] < last_inserted {went_back = 1}
      $1 >= at && !back && n > 0 {
        if (!sorted) {  # median by insertion sort (mawk has no asort)
          for (i = 2; i <= n; i++) {v = pre[i]; for (j = i - 1; j >= 1 && pre[j] > v; j--) pre[j + 1] = pre[j]; pre[j + 1] = v}
          med = pre[int((n + 1) / 2)]; sorted = 1
        }
        if ($c[col] < 0.9 * med) dipped = 1
        else if (dipped) back = $1 - at
      }
      END {
        printf "%s killed at %.1f s: %s median %.0f before; back to 90 %% after %s s", key, at, col, med,
               back ? sprintf("%.1f", back) : "(not within the run)"
        if (kind == "learner") printf "; updates %d before the kill, %d on restart", last_updates, resumed
        if (kind == "buffer") printf "; %d acknowledged before the kill, %s", last_inserted,
                                     went_back ? "fewer after (lost)" : "never fewer after (none lost)"
        printf "\n"
      }' "$run/plane_progress.csv"
  done
  grep -h "restored\|restarting" "$run/logs/replay_buffer.log" "$tmp/plane.out" | sed 's/^/  /' ;;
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
*) usage ;;
esac
