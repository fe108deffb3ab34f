#!/usr/bin/env bash
# scripts/check_walls.sh on the repository (every wall holds) and on a copy with one deliberate
# violation of each kind (each is found, named by file and line, and the check exits 1).
# Usage: walls_test.sh ROOT
set -euo pipefail
root=$1
check=$root/scripts/check_walls.sh
bash "$check" "$root" || { echo "walls_test: the repository breaks a wall (above)"; exit 1; }
copy=$(mktemp -d)
trap 'rm -rf "$copy"' EXIT
cp -r "$root/libs" "$root/services" "$copy/"
sed -i '1i #include "train_args.h"' "$copy/libs/model/params.h"
sed -i '1i #include <fastdds/dds/domain/DomainParticipant.hpp>' "$copy/libs/env/options.h"
sed -i '1i #include "sim_worker/sim_worker.h"' "$copy/services/learner/learner.cpp"
sed -i '1i #include "make_policy_view.h"' "$copy/services/controller/main.cpp"
status=0
out=$(bash "$check" "$copy" 2>&1) || status=$?
[[ $status == 1 ]] || { echo "walls_test: exit $status on the violations, not 1: $out"; exit 1; }
for want in "libs/model/params.h:1: a library includes a service's header (train_args.h)" \
            "libs/env/options.h:1: libs/env includes DDS" \
            "services/learner/learner.cpp:1: services/learner includes another service's file (sim_worker/sim_worker.h)" \
            "services/controller/main.cpp:1: services/controller includes another service's file (make_policy_view.h)"; do
  [[ $out == *"$want"* ]] || { echo "walls_test: not found: $want"$'\n'"$out"; exit 1; }
done
[[ $(grep -c . <<< "$out") == 4 ]] || { echo "walls_test: more than the four violations: $out"; exit 1; }
echo "walls_test: the repository holds every wall; the four deliberate violations were found"
