# shellcheck shell=bash
# The pieces the scripts/distill_*.sh recipes share; sourced by them, not run:
#   source "$(dirname "$0")/distill_lib.sh"
# Sets `here` (the caller's directory), `root` (the repository) and `name` (the script's name,
# for messages), and defines:
#   absolute PATH BASE        PATH made absolute against BASE
#   die STATUS MESSAGE        "name: MESSAGE" on stderr, exit STATUS
#   need_rdip                 sets `rdip` and `lab` to the built binaries rdip and rdip-lab
#                             (RDIP_BUILD_DIR, default build, relative to the repository); exits 1
#                             when one is not there
#   new_work WORK             exits 2 when WORK exists (a recipe never writes over a run)
#   ensure_run DIR FILE WHAT COMMAND...
#                             runs COMMAND (the recipe this one starts from) when DIR lacks FILE;
#                             exits 2 when DIR exists without it (not a finished WHAT run)
#   pair LOG1 LOG2 COMMAND1... -- COMMAND2...
#                             the two commands at once (one per core), their stdout into LOG1 and
#                             LOG2; waits for both, exits 1 when either failed, else prints both logs
# shellcheck disable=SC2034  # here is the callers'
here=$PWD
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
name=$(basename "$0" .sh)
absolute() { if [[ $1 == /* ]]; then echo "$1"; else echo "$2/$1"; fi; }
die() { echo "$name: $2" >&2; exit "$1"; }
need_rdip() {
  local build
  build=$(absolute "${RDIP_BUILD_DIR:-build}" "$root")
  rdip=$build/services/rdip/rdip
  lab=$build/services/rdip_lab/rdip-lab
  [[ -x $rdip ]] || die 1 "$rdip not found; build first (scripts/build.sh)"
  [[ -x $lab ]] || die 1 "$lab not found; build first (scripts/build.sh)"
}
new_work() { [[ ! -e $1 ]] || die 2 "$1 exists; give another WORK"; }
ensure_run() {
  local dir=$1 file=$2 what=$3
  shift 3
  [[ -r $dir/$file ]] && return
  [[ -e $dir ]] && die 2 "$dir holds no finished $what run"
  "$@"
}
pair() {
  local log1=$1 log2=$2 first=() p1 p2 s1=0 s2=0
  shift 2
  while (($#)) && [[ $1 != -- ]]; do first+=("$1"); shift; done
  (($#)) || die 1 "pair: no -- between the two commands"
  shift
  "${first[@]}" > "$log1" &
  p1=$!
  "$@" > "$log2" &
  p2=$!
  wait "$p1" || s1=$?
  wait "$p2" || s2=$?
  ((s1 == 0 && s2 == 0)) || die 1 "labelling failed (exit status $s1 and $s2; see $log1 and $log2)"
  cat "$log1" "$log2"
}
