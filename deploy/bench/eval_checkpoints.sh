#!/usr/bin/env bash
# Evaluates every kept policy of a training run (RUN_DIR/policies/policy-<updates>.rdpol, one per
# checkpoint) and prints one line each: updates, the 16 cells (rows: from EP0..EP3; columns: to
# EP0..EP3), worst transition, worst hold, mean reward. Single checkpoints swing by whole cells,
# so the policy to ship is chosen from this table (docs/training.md).
# Usage: eval_checkpoints.sh RDIP_BIN RUN_DIR [TRIALS=10] [REWARD_EPISODES=50] [EVERY=1]
# EVERY=k evaluates every k-th checkpoint. Already evaluated checkpoints are skipped when
# RUN_DIR/checkpoints_eval.txt holds them (rerun to extend the table as the run goes on).
# EVAL_ARGS adds options to rdip evaluate (e.g. --lqr-catch) and TABLE names the table file.
set -euo pipefail
rdip=${1:?rdip binary}
run=${2:?run directory}
trials=${3:-10}
episodes=${4:-50}
every=${5:-1}
table=$run/${TABLE:-checkpoints_eval.txt}
for n in "$trials" "$episodes" "$every"; do
  [[ $n =~ ^[1-9][0-9]*$ ]] || { echo "eval_checkpoints: TRIALS, REWARD_EPISODES and EVERY must be >= 1, got '$n'" >&2; exit 2; }
done
shopt -s nullglob
policies=("$run"/policies/policy-*.rdpol)
((${#policies[@]})) || { echo "eval_checkpoints: no $run/policies/policy-*.rdpol (rdip train --local keeps them)" >&2; exit 2; }
# One table holds one setting: rows of other trials or options would not compare.
setting="# trials $trials, reward episodes $episodes, options: ${EVAL_ARGS:-none}"
if [[ -s $table ]] && ! grep -qxF "$setting" "$table"; then
  echo "eval_checkpoints: $table was made with another setting ($(grep -m1 '^#' "$table" || echo 'none recorded')): give TABLE=another" >&2
  exit 2
fi
[[ -s $table ]] || echo "$setting" > "$table"
i=0
for p in "${policies[@]}"; do
  i=$((i + 1))
  (( (i - 1) % every == 0 )) || continue
  updates=$(basename "$p" .rdpol); updates=$((10#${updates#policy-}))
  grep -q "^$updates " "$table" && continue
  # shellcheck disable=SC2086
  out=$("$rdip" evaluate "$p" --trials "$trials" --reward-episodes "$episodes" ${EVAL_ARGS:-})
  cells=$(echo "$out" | awk '/^ +EP[0-3] / && $NF ~ /^[0-9.]+$/ {for (k = NF - 3; k <= NF; ++k) printf "%s ", $k}')
  worst=$(echo "$out" | awk '/^worst transition/{gsub(",", ""); print $3, $6}')
  reward=$(echo "$out" | awk '/^mean episode reward/{print $(NF - 2)}')
  echo "$updates $cells$worst $reward" | tee -a "$table"
done
