#!/usr/bin/env bash
# Runs a scenario end to end on the real-time plane, each piece its own process as on the rig:
# virtual_rig (the model behind the rig's UDP protocol, encoders quantised) <- UDP ->
# hardware_bridge (1 kHz, deadline QoS) <- Cyclone DDS -> controller (the policy at 100 Hz, the
# LQR catching near the target) and scenario_runner (targets, disturbances, checks, report).
# Usage: scenario_demo.sh [SCENARIO=scenarios/paper_sequence_60s.yaml] [POLICY=policies/rdip.rdpol]
#        [OUT=out/scenario]
# Environment: RDIP_BUILD_DIR (build), RDIP_DOMAIN (DDS domain, 120), RDIP_PORT (rig UDP port;
# the bridge uses the next, 47610), CONTROLLER_ARGS (extra controller options, e.g. --no-fallback),
# BRIDGE_ARGS (extra bridge options, e.g. --rate-estimator difference), RIG_PARAMS (a parameter
# YAML: the virtual rig's plant, the bridge's rate-estimate model and the controller's LQR model,
# as for a rig identified to it and a policy from rdip make-policy --params RIG_PARAMS),
# RDIP_SECURITY (a folder made by `rdip security init` with the roles bridge, controller,
# runner, rig; default OUT/security, made on the first run), RDIP_INSECURE=1 (no DDS-Security).
# Writes OUT/report.json, run.csv, plot.png (scenario_runner) and the services' logs; exits with
# the runner's status (non-zero when a check fails).
# Paths given are relative to the current directory; the defaults and RDIP_BUILD_DIR are the
# repository's.
set -euo pipefail
here=$PWD
given() { if [[ $1 == /* ]]; then echo "$1"; else echo "$here/$1"; fi; }
cd "$(dirname "$0")/.."
scenario=scenarios/paper_sequence_60s.yaml policy=policies/rdip.rdpol out=out/scenario
[[ -n ${1:-} ]] && scenario=$(given "$1")
[[ -n ${2:-} ]] && policy=$(given "$2")
[[ -n ${3:-} ]] && out=$(given "$3")
build=${RDIP_BUILD_DIR:-build}
domain=${RDIP_DOMAIN:-120}
port=${RDIP_PORT:-47610}
prefix=demo/$domain
for f in "$scenario" "$policy"; do
  [[ -r $f ]] || { echo "scenario_demo: cannot read '$f'" >&2; exit 2; }
done
for b in virtual_rig/virtual_rig hardware_bridge/hardware_bridge controller/controller scenario_runner/scenario_runner rdip/rdip; do
  [[ -x $build/services/$b ]] || { echo "scenario_demo: $build/services/$b not found; build first (scripts/build.sh)" >&2; exit 1; }
done
export CYCLONEDDS_URI=file://$PWD/deploy/cyclone/loopback.xml
mkdir -p "$out"
pids=()
# The rig link is authenticated (docs/rig_protocol.md): RDIP_LINK_KEY names a key file, else a
# fresh one is made for this run (mktemp: mode 0600) and removed at the end.
key=${RDIP_LINK_KEY:-}
made_key=""
if [[ -z $key ]]; then
  key=$(mktemp "${TMPDIR:-/tmp}/rdip_link_XXXXXX.key") made_key=$key
  od -An -tx1 -N32 /dev/urandom | tr -d ' \n' >"$key"
fi
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  [[ -n $made_key ]] && rm -f "$made_key"
  return 0
}
trap cleanup EXIT
common=(--domain "$domain" --topic-prefix "$prefix")
# DDS-Security (docs/security.md): every process joins as its identity, unless RDIP_INSECURE=1.
sec() { echo --insecure; }
if [[ ${RDIP_INSECURE:-0} != 1 ]]; then
  security=${RDIP_SECURITY:+$(given "$RDIP_SECURITY")}
  security=${security:-$out/security}
  if [[ ! -e $security/ca.pem ]]; then
    "$build/services/rdip/rdip" security init "$security" --roles bridge,controller,runner,rig >/dev/null
  fi
  sec() { echo --security "$security" --identity "$1"; }
fi
rig=()
if [[ -n ${RIG_PARAMS:-} ]]; then
  rig_params=$(given "$RIG_PARAMS")
  [[ -r $rig_params ]] || { echo "scenario_demo: cannot read RIG_PARAMS '$rig_params'" >&2; exit 2; }
  rig=(--params "$rig_params")
fi
# shellcheck disable=SC2046
"$build/services/virtual_rig/virtual_rig" --port "$port" --link-key "$key" "${common[@]}" "${rig[@]}" $(sec rig) >"$out/virtual_rig.log" 2>&1 & pids+=($!)
sleep 0.2
# A shared machine can stall a process for tens of ms: a generous link timeout keeps the demo
# from tripping on that (the rig default, 50 ms, is for real hardware).
# shellcheck disable=SC2086,SC2046
"$build/services/hardware_bridge/hardware_bridge" --rig-port "$port" --port $((port + 1)) --link-key "$key" "${common[@]}" \
  --link-timeout-ms 500 "${rig[@]}" $(sec bridge) ${BRIDGE_ARGS:-} >"$out/hardware_bridge.log" 2>&1 & pids+=($!)
# shellcheck disable=SC2086,SC2046
"$build/services/controller/controller" --mode policy --policy "$policy" "${common[@]}" "${rig[@]}" $(sec controller) \
  ${CONTROLLER_ARGS:-} >"$out/controller.log" 2>&1 & pids+=($!)
status=0
# shellcheck disable=SC2046
"$build/services/scenario_runner/scenario_runner" "$scenario" "${common[@]}" $(sec runner) --out "$out" || status=$?
cleanup
trap - EXIT
echo "scenario_demo: $scenario with $policy: exit $status; report in $out/ (report.json, run.csv, plot.png)"
exit "$status"
