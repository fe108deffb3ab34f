#!/usr/bin/env bash
# Bridge loop benchmark (docs/benchmarks.md, "Real-time plane"): virtual_rig + hardware_bridge +
# controller (LQR holding EP0) on loopback for SECONDS per configuration, at state deadline 1 ms
# and 2 ms, with and without SCHED_FIFO + mlockall, with the machine otherwise as it is ("idle")
# and with one busy loop per core ("loaded"). Prints one line per configuration with the bridge's
# exit JSON. Usage: bench_bridge.sh BUILD_DIR [SECONDS=600]; LOADS, DEADLINES, SCHEDS (space-
# separated) select configurations, e.g. LOADS=idle DEADLINES=1 SCHEDS=fifo; PIN=N pins the 1 kHz
# loops of the rig and the bridge to CPU N (sched_setaffinity); LINKS (space-separated: key,
# insecure; default key) runs the rig link authenticated (HMAC-SHA256 with a fresh key file) and/or
# --insecure-link, alternating per configuration, ROUNDS times, so the tag's cost is measured in
# one run; DOMAIN (108) and PORT (47490, and PORT+1) move the run off other users' ids.
set -euo pipefail
build=${1:?build dir}
secs=${2:-600}
root=$(cd "$(dirname "$0")/../.." && pwd)
export CYCLONEDDS_URI=file://$root/deploy/cyclone/loopback.xml
rig=$build/services/virtual_rig/virtual_rig
bridge=$build/services/hardware_bridge/hardware_bridge
ctl=$build/services/controller/controller
domain=${DOMAIN:-108} port=${PORT:-47490}
key=$(mktemp "${TMPDIR:-/tmp}/rdip_bench_XXXXXX.key")
trap 'rm -f "$key"' EXIT
od -An -tx1 -N32 /dev/urandom | tr -d ' \n' >"$key"
for round in $(seq "${ROUNDS:-1}"); do
for load in ${LOADS:-idle loaded}; do
  for deadline in ${DEADLINES:-1 2}; do
    for rt in ${SCHEDS:-fifo normal}; do
     for link in ${LINKS:-key}; do
      linkflag=(--link-key "$key"); [[ $link == insecure ]] && linkflag=(--insecure-link)
      hogs=()
      if [[ $load == loaded ]]; then
        for _ in $(seq "$(nproc)"); do (while :; do :; done) & hogs+=($!); done
      fi
      prefix=bench/$load/$deadline/$rt/$link
      rtflag=(); [[ $rt == normal ]] && rtflag=(--no-realtime)
      rigrt=(); [[ $rt == fifo ]] && rigrt=(--realtime)
      pin=(); [[ -n ${PIN:-} ]] && pin=(--cpu "$PIN")
      "$rig" --port "$port" --domain $domain --topic-prefix "$prefix" "${linkflag[@]}" "${rigrt[@]}" "${pin[@]}" 2>/dev/null & rig_pid=$!
      sleep 0.2
      "$ctl" --mode lqr --target 0 --domain $domain --topic-prefix "$prefix" 2>/dev/null & ctl_pid=$!
      json=$("$bridge" --rig-port "$port" --port $((port + 1)) --domain $domain --topic-prefix "$prefix" \
             --state-deadline-ms "$deadline" --autostart --duration "$secs" "${linkflag[@]}" "${rtflag[@]}" "${pin[@]}" 2>/dev/null)
      kill "$ctl_pid" "$rig_pid" || true; wait "$ctl_pid" "$rig_pid" || true
      for h in "${hogs[@]}"; do kill "$h" || true; done
      for h in "${hogs[@]}"; do wait "$h" 2>/dev/null || true; done
      echo "round=$round link=$link load=$load deadline_ms=$deadline sched=$rt pin=${PIN:-none} $json"
     done
    done
  done
done
done
