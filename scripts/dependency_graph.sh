#!/usr/bin/env bash
# The README's map of the build (issue 25): the CMake targets of libs/ and services/ and what
# each links, from CMake's own --graphviz output (tests, benchmarks and outside packages left
# out, each edge implied by others removed with graphviz's tred), drawn with the two planes and
# the command as clusters.
#   scripts/dependency_graph.sh            writes docs/dependencies.dot and docs/dependencies.png
#   scripts/dependency_graph.sh --check    fails when docs/dependencies.dot is not the build's
# Needs cmake and graphviz (dot, tred): scripts/setup.sh installs them.
set -euo pipefail
cd "$(dirname "$0")/.."
check=0
[[ "${1:-}" == "--check" ]] && check=1
for tool in cmake dot tred; do
  command -v "$tool" >/dev/null || { echo "dependency_graph.sh: needs $tool (apt-get install cmake graphviz)" >&2; exit 2; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/build"
cat > "$work/build/CMakeGraphVizOptions.cmake" <<'OPTS'
set(GRAPHVIZ_EXTERNAL_LIBS FALSE)
set(GRAPHVIZ_GENERATE_PER_TARGET FALSE)
set(GRAPHVIZ_GENERATE_DEPENDERS FALSE)
set(GRAPHVIZ_IGNORE_TARGETS ".*_test$" ".*_bench$" ".*test_util.*")
OPTS
cmake -S . -B "$work/build" -G Ninja --graphviz="$work/cmake.dot" >/dev/null
# CMake's nodes are "nodeN" [ label = "rdip_model\n(rdip::model)", ... ]; edges "nodeA" -> "nodeB".
awk '
  /^ *"node[0-9]+" \[ label = / {
    id = $1; gsub(/"/, "", id)
    name = $0; sub(/.*label = "/, "", name); sub(/(\\n|").*/, "", name); sub(/^rdip_/, "", name)
    if (name != "rdip") sub(/_lib$/, "", name)
    names[id] = name
  }
  /^ *"node[0-9]+" -> "node[0-9]+"/ {
    a = $1; b = $3; gsub(/"/, "", a); gsub(/"/, "", b)
    edges[++n] = a " " b
  }
  END {
    for (i = 1; i <= n; ++i) {
      split(edges[i], e, " ")
      if (names[e[1]] != "" && names[e[2]] != "" && names[e[1]] != names[e[2]]) print names[e[1]], names[e[2]]
    }
  }' "$work/cmake.dot" | sort -u > "$work/edges"
{
  echo 'digraph rdip {'
  echo '  rankdir=TB; node [shape=box, fontsize=11, fontname="Helvetica"]; edge [color="#777777"];'
  echo '  subgraph cluster_command { label="the commands"; style=rounded; color="#555555"; "rdip" [shape=egg];'
  echo '    "lab" [shape=egg, label="rdip-lab"]; }'
  echo '  subgraph cluster_training { label="training plane (Fast DDS)"; style=rounded; color="#2b6cb0";'
  echo '    "sim_worker" [shape=egg]; "replay_buffer" [shape=egg]; "learner" [shape=egg]; }'
  echo '  subgraph cluster_realtime { label="real-time plane (Cyclone DDS)"; style=rounded; color="#c05621";'
  echo '    "hardware_bridge" [shape=egg]; "controller" [shape=egg]; "scenario_runner" [shape=egg]; "virtual_rig" [shape=egg]; }'
  awk '{ printf "  \"%s\" -> \"%s\";\n", $1, $2 }' "$work/edges"
  echo '}'
} > "$work/full.dot"
tred "$work/full.dot" > "$work/dependencies.dot"
if (( check )); then
  if ! diff -u docs/dependencies.dot "$work/dependencies.dot"; then
    echo "dependency_graph.sh: docs/dependencies.dot is not the build's graph: run scripts/dependency_graph.sh" >&2
    exit 1
  fi
  echo "docs/dependencies.dot is the build's graph ($(wc -l < "$work/edges") edges before reduction)"
  exit 0
fi
cp "$work/dependencies.dot" docs/dependencies.dot
dot -Tpng -Gdpi=80 docs/dependencies.dot -o docs/dependencies.png
echo "wrote docs/dependencies.dot and docs/dependencies.png"
