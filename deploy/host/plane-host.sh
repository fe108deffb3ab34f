#!/usr/bin/env bash
# Starts this host's part of a training plane that spans machines (deploy/README.md).
#   plane-host.sh learner  SERVER_IP           discovery server, replay buffer and learner here
#   plane-host.sh workers  SERVER_IP FIRST N   workers FIRST .. FIRST+N-1 here
# Every process joins the Fast DDS discovery server at SERVER_IP:11811 with the network
# participant profile; configs come from deploy/config/*.toml; RDIP_BIN is the folder with the
# binaries (default: the build tree). Ctrl-C or SIGTERM stops this host's processes cleanly.
# Exits with the status of the first process that fails, having stopped the others.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${RDIP_BIN:-$here/../build/services}
usage() { echo "usage: plane-host.sh learner SERVER_IP | plane-host.sh workers SERVER_IP FIRST N" >&2; exit 2; }
# An installed folder holds the binaries; the build tree holds services/NAME/NAME.
find_bin() {
  local b
  for b in "$bin/$1" "$bin/$1/$1"; do
    if [[ -f $b && -x $b ]]; then echo "$b"; return; fi
  done
  echo "plane-host.sh: no $1 binary in $bin (set RDIP_BIN)" >&2
  exit 2
}
role=${1:-}; server=${2:-}
[[ $role == learner || $role == workers ]] || usage
[[ -n $server && $server != *:* ]] || { echo "plane-host.sh: SERVER_IP is an address without a port (11811 is added)" >&2; exit 2; }
export RDIP_QOS_PROFILES=${RDIP_QOS_PROFILES:-$here/qos/rdip_fastdds_profiles.xml}
common=(--participant-profile rdip_participant_network --discovery-server "$server:11811")
pids=(); server_pid=
# The discovery server cleans up its shared memory on SIGINT only (SIGTERM leaves it in /dev/shm).
stop() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  if [[ -n $server_pid ]]; then kill -INT "$server_pid" 2>/dev/null || true; fi
  wait || true
}
trap 'stop; exit 130' INT TERM
case $role in
learner)
  buffer=$(find_bin replay_buffer)
  learner=$(find_bin learner)
  # The run folder of the configs (the buffer's snapshot lives there before the learner makes it).
  run_dir=$(sed -n 's/^run-dir *= *"\(.*\)"/\1/p' "$here/config/learner.toml")
  [[ -z $run_dir ]] || mkdir -p "$run_dir"
  resume=()
  [[ ${RESUME:-0} == 1 ]] && resume=(--resume)
  fast-discovery-server -i 0 -l "$server" -p 11811 & server_pid=$!
  "$buffer" --config "$here/config/replay_buffer.toml" "${common[@]}" & pids+=($!)
  "$learner" --config "$here/config/learner.toml" "${common[@]}" "${resume[@]}" & pids+=($!)
  ;;
workers)
  first=${3:-} n=${4:-}
  [[ $first =~ ^[0-9]+$ && $n =~ ^[0-9]+$ && $n -ge 1 ]] || { echo "plane-host.sh: FIRST must be >= 0 and N >= 1" >&2; exit 2; }
  worker=$(find_bin sim_worker)
  for ((k = first; k < first + n; k++)); do
    "$worker" --config "$here/config/sim_worker.toml" --index "$k" "${common[@]}" & pids+=($!)
  done
  ;;
esac
# The first process to end ends this host's part: a failure is not left beside running peers.
status=0
wait -n "${pids[@]}" || status=$?
stop
exit "$status"
