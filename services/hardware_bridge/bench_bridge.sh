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
# one run. SECURITY (default "off") lists DDS-Security settings, each a configuration of its own
# in the order given: off (--insecure) or on (every process joins as its identity from a folder
# `rdip security init` makes for the run), e.g. SECURITY="off on off on" for the on/off comparison
# of docs/benchmarks.md in one run. RDIP_DOMAIN or DOMAIN (108) and RDIP_PORT or PORT (the rig's
# UDP port, 47490; the bridge the next) move the run off other users' ids.
set -euo pipefail
build=${1:?build dir}
secs=${2:-600}
root=$(cd "$(dirname "$0")/../.." && pwd)
export CYCLONEDDS_URI=file://$root/deploy/cyclone/loopback.xml
rig=$build/services/virtual_rig/virtual_rig
bridge=$build/services/hardware_bridge/hardware_bridge
ctl=$build/services/controller/controller
domain=${RDIP_DOMAIN:-${DOMAIN:-108}}
port=${RDIP_PORT:-${PORT:-47490}}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
key=$work/link.key
(umask 077; od -An -tx1 -N32 /dev/urandom | tr -d ' \n' >"$key")
"$build/services/rdip/rdip" security init "$work/sec" --roles bridge,controller,rig >/dev/null
for round in $(seq "${ROUNDS:-1}"); do
for sec in ${SECURITY:-off}; do
as() { if [[ $sec == on ]]; then echo --security "$work/sec" --identity "$1"; else [[ $1 == bridge ]] && echo --insecure; fi; }
for load in ${LOADS:-idle loaded}; do
  for deadline in ${DEADLINES:-1 2}; do
    for rt in ${SCHEDS:-fifo normal}; do
     for link in ${LINKS:-key}; do
      linkflag=(--link-key "$key"); [[ $link == insecure ]] && linkflag=(--insecure-link)
      hogs=()
      if [[ $load == loaded ]]; then
        for _ in $(seq "$(nproc)"); do (while :; do :; done) & hogs+=($!); done
      fi
      prefix=bench/$load/$deadline/$rt/$link/$sec
      rtflag=(); [[ $rt == normal ]] && rtflag=(--no-realtime)
      rigrt=(); [[ $rt == fifo ]] && rigrt=(--realtime)
      pin=(); [[ -n ${PIN:-} ]] && pin=(--cpu "$PIN")
      # shellcheck disable=SC2046
      "$rig" --port "$port" --domain $domain --topic-prefix "$prefix" "${linkflag[@]}" "${rigrt[@]}" "${pin[@]}" $(as rig) \
        2>/dev/null & rig_pid=$!
      sleep 0.2
      # shellcheck disable=SC2046
      "$ctl" --mode lqr --target 0 --domain $domain --topic-prefix "$prefix" $(as controller) 2>/dev/null & ctl_pid=$!
      # shellcheck disable=SC2046
      json=$("$bridge" --rig-port "$port" --port $((port + 1)) --domain $domain --topic-prefix "$prefix" \
             --state-deadline-ms "$deadline" --autostart --duration "$secs" "${linkflag[@]}" "${rtflag[@]}" "${pin[@]}" \
             $(as bridge) 2>/dev/null)
      kill "$ctl_pid" "$rig_pid" || true; wait "$ctl_pid" "$rig_pid" || true
      for h in "${hogs[@]}"; do kill "$h" || true; done
      for h in "${hogs[@]}"; do wait "$h" 2>/dev/null || true; done
      echo "round=$round security=$sec link=$link load=$load deadline_ms=$deadline sched=$rt pin=${PIN:-none} $json"
     done
    done
  done
done
done
done
