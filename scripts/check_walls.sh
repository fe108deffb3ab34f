#!/usr/bin/env bash
# The walls of the layering, checked on the sources (issue 25; STYLE.md "Let the build hold the
# walls"). Every #include "..." is resolved as the build resolves it (beside the file, under
# libs/, under services/) and checked against three rules:
#   1. a library (libs/) never includes a service's header;
#   2. only libs/bus and libs/cyclone see DDS: no other library includes a DDS vendor header
#      (<fastdds/...>, <fastrtps/...>, <dds/...>), generated topic code ("fastdds/...",
#      "cyclone/..." from idl/) or those two wrappers ("bus/...", "cyclone/...");
#   3. a service includes no other service's files (what several share lives in libs/, e.g. libs/cli).
# Usage: check_walls.sh [ROOT]   (ROOT: the repository, default this script's)
# Exit 0 when every wall holds; 1 with one line per violation on stderr ("FILE:LINE: ...").
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"
[[ -d libs && -d services ]] || { echo "check_walls: $root has no libs/ and services/" >&2; exit 2; }
status=0
violation() { echo "check_walls: $1" >&2; status=1; }

# "LINE KIND PATH" for each #include of FILE; KIND is " for quotes, < for angle brackets.
includes() {
  grep -n -E '^[[:space:]]*#[[:space:]]*include' "$1" |
    sed -n -E 's/^([0-9]+):[[:space:]]*#[[:space:]]*include[[:space:]]*([<"])([^">]+)[">].*/\1 \2 \3/p' || true
}

while IFS= read -r -d '' f; do
  dir=$(dirname "$f")
  lib=${f#libs/}
  lib=${lib%%/*}
  while read -r line kind path; do
    where="$f:$line"
    if [[ $lib != bus && $lib != cyclone ]]; then
      case "$kind$path" in
        '<fastdds/'* | '<fastrtps/'* | '<dds/'* | '"fastdds/'* | '"cyclone/'* | '"bus/'*)
          violation "$where: libs/$lib includes DDS ($path): only libs/bus and libs/cyclone see DDS"
          continue ;;
      esac
    fi
    [[ $kind == '"' ]] || continue
    [[ -e $dir/$path || -e libs/$path ]] && continue
    if [[ -e services/$path ]] || compgen -G "services/*/$path" > /dev/null; then
      violation "$where: a library includes a service's header ($path)"
    fi
  done < <(includes "$f")
done < <(find libs -type f \( -name '*.h' -o -name '*.hpp' -o -name '*.cpp' \) -print0)

while IFS= read -r -d '' f; do
  dir=$(dirname "$f")
  service=${f#services/}
  service=${service%%/*}
  while read -r line kind path; do
    [[ $kind == '"' ]] || continue
    [[ -e $dir/$path || -e libs/$path ]] && continue
    first=${path%%/*}
    if [[ $path == */* && $first != "$service" && -d services/$first ]]; then
      violation "$f:$line: services/$service includes another service's file ($path)"
    elif [[ $path != */* ]] && compgen -G "services/*/$path" > /dev/null; then
      violation "$f:$line: services/$service includes another service's file ($path)"
    fi
  done < <(includes "$f")
done < <(find services -type f \( -name '*.h' -o -name '*.cpp' \) -print0)
exit "$status"
