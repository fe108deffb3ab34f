#!/usr/bin/env bash
# Starts this host's part of a training plane that spans machines (deploy/README.md).
#   plane-host.sh learner  SERVER_IP           discovery server, replay buffer and learner here
#   plane-host.sh workers  SERVER_IP FIRST N   workers FIRST .. FIRST+N-1 here
# Every process joins the Fast DDS discovery server at SERVER_IP:11811 with the network
# participant profile; configs come from deploy/config/*.toml; RDIP_BIN is the folder with the
# binaries (default: the build tree). Ctrl-C or SIGTERM stops this host's processes cleanly.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${RDIP_BIN:-$here/../build/services}
find_bin() { if [[ -x $bin/$1 ]]; then echo "$bin/$1"; else echo "$bin/$1/$1"; fi; }
role=${1:?learner or workers}; server=${2:?discovery server IP}
export RDIP_QOS_PROFILES=${RDIP_QOS_PROFILES:-$here/qos/rdip_fastdds_profiles.xml}
common=(--participant-profile rdip_participant_network --discovery-server "$server:11811")
pids=(); server_pid=
# The discovery server cleans up its shared memory on SIGINT only (SIGTERM leaves it in /dev/shm).
stop() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  if [[ -n $server_pid ]]; then kill -INT "$server_pid" 2>/dev/null || true; fi
  wait
}
trap stop INT TERM
case $role in
learner)
  fast-discovery-server -i 0 -l "$server" -p 11811 & server_pid=$!
  "$(find_bin replay_buffer)" --config "$here/config/replay_buffer.toml" "${common[@]}" & pids+=($!)
  "$(find_bin learner)" --config "$here/config/learner.toml" "${common[@]}" ${RESUME:+--resume} & pids+=($!)
  ;;
workers)
  first=${3:?first worker index}; n=${4:?worker count}
  for ((k = first; k < first + n; k++)); do
    "$(find_bin sim_worker)" --config "$here/config/sim_worker.toml" --index "$k" "${common[@]}" & pids+=($!)
  done
  ;;
*) echo "plane-host.sh: role must be learner or workers" >&2; exit 2 ;;
esac
wait
