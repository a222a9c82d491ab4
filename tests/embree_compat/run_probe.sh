#!/usr/bin/env bash
# A probe program (compat_probe.cpp, point_query_probe.cpp) on real Embree
# and on our libembree3: the two printouts must be the same text.
#
#   run_probe.sh LIBDIR PROBE WORKDIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/compat_lib.sh"

[[ $# -eq 3 ]] || compat_die "usage: run_probe.sh LIBDIR PROBE WORKDIR"
lib="$(realpath "$1")" probe="$2" work="$3"
mkdir -p "$work"
for which in real ours; do
  on=system
  [[ $which == ours ]] && on="$lib"
  compat_run_on "$on" "$work/$which.trace" "$probe" > "$work/$which.txt" 2> "$work/$which.err" ||
    { cat "$work/$which.err"; compat_die "$(basename "$probe") failed on $which"; }
  compat_check_loaded "$on" "$work/$which.trace" | sed "s/^/$which: /"
  [[ ${PIPESTATUS[0]} == 0 ]] || exit 1
done
if ! diff "$work/real.txt" "$work/ours.txt"; then
  echo "FAIL: our answers (>) differ from real Embree's (<)"
  exit 1
fi
echo "ok: $(wc -l < "$work/ours.txt") lines the same"
