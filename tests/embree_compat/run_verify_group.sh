#!/usr/bin/env bash
# One group of the embree_verify selection (verify_selection.txt) on one
# libembree3, judged case by case.
#
#   run_verify_group.sh LIB GROUP WORKDIR
#
# LIB is the directory holding our libembree3.so.3, or "system" (real Embree).
# The cases expected are the ones real Embree's embree_verify lists for the
# group's patterns (so a group our library makes vanish, e.g. by reporting a
# feature as unsupported, counts as failed, never as empty). Every expected
# case must pass, except
#   - a case listed in known_failures.txt (with its reason), and
#   - a case real Embree fails too: only when a failure is left that the list
#     does not explain does the runner run the group on real Embree as well.
# A listed case that passes is an error ("remove it from the list").
# The process must have loaded LIB's libembree3, checked from the dynamic
# linker's own trace.
#
# Writes WORKDIR/ours.log (embree_verify's output), WORKDIR/results.txt (one
# "STATUS case" a line: PASSED, FAILED, SKIPPED (embree_verify skips a case
# when the library reports a feature as unsupported; it counts that as passed,
# we do not), MISSING (never reported), XFAIL, SHARED (fails on real Embree
# too), XPASS) and WORKDIR/summary.txt (key=value).
# Exit status 0 when the group is acceptable, 1 otherwise, 2 on setup errors.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/compat_lib.sh"

[[ $# -eq 3 ]] || compat_die "usage: run_verify_group.sh LIB GROUP WORKDIR"
lib="$1" group="$2" work="$3"
[[ "$lib" == system ]] || lib="$(realpath "$lib")"
mkdir -p "$work"
command -v embree_verify >/dev/null || compat_die "embree_verify not found (Debian: embree-tools)"

mapfile -t run_args < <(compat_group_run_args "$group")
compat_expected_leaves "${run_args[@]}" > "$work/expected.txt"
expected_count=$(wc -l < "$work/expected.txt")
[[ $expected_count -gt 0 ]] || compat_die "real Embree lists no case for group $group"

start_ms=$(compat_now_ms)
set +e
compat_run_on "$lib" "$work/trace" embree_verify --no-colors --flatten "${run_args[@]}" > "$work/ours.log" 2>&1
status=$?
set -e
seconds=$(awk -v ms=$(( $(compat_now_ms) - start_ms )) 'BEGIN {printf "%.1f", ms / 1000}')
loaded_ok=1
compat_check_loaded "$lib" "$work/trace" || loaded_ok=0

# A sanitizer report, or a crash after the last case, leaves every case
# reported and passed; the exit status and the log tell.
process_ok=1
if grep -q -E 'ERROR: (Address|Leak)Sanitizer|runtime error:' "$work/ours.log"; then
  echo "FAIL: a sanitizer report:"; grep -m 5 -E 'ERROR: (Address|Leak)Sanitizer|runtime error:|^    #[0-9]' "$work/ours.log"
  process_ok=0
fi
# (Its exit status is the number of failed cases, modulo 256; its closing
# summary is missing when it died.)
if ! grep -q 'Tests failed:' "$work/ours.log"; then
  echo "FAIL: embree_verify did not finish (exit status $status): it crashed or was killed"
  process_ok=0
elif [[ $status != 0 ]] && ! grep -q '\[FAILED\]' "$work/ours.log"; then
  echo "FAIL: embree_verify exited with status $status but no case failed"
  process_ok=0
fi

compat_verify_results "$work/ours.log" > "$work/reported.txt"
# Status of each expected case; MISSING when the log never reported it.
awk 'NR == FNR {status[$2] = $1; next} {print ($1 in status ? status[$1] : "MISSING"), $1}' \
  "$work/reported.txt" "$work/expected.txt" > "$work/raw.txt"

# Known failures first; real Embree's verdict only when something is left to
# excuse (it costs a second run of the group).
while read -r verdict leaf; do
  reason=""
  [[ "$lib" == system ]] || reason="$(compat_known_failure_reason "$leaf")"
  printf '%s\t%s\t%s\n' "$verdict" "$leaf" "$reason"
done < "$work/raw.txt" > "$work/classified.txt"

: > "$work/real_failed.txt"
if [[ "$lib" != system ]] && awk -F'\t' '$1 != "PASSED" && ($3 == "" || $1 == "MISSING") {found = 1} END {exit !found}' "$work/classified.txt"; then
  if [[ -n "${COMPAT_REAL_LOG:-}" ]]; then
    # A --flatten log of the same group on real Embree that the caller
    # already has (scripts/embree-compat-check.sh runs both anyway).
    real_log="$COMPAT_REAL_LOG"
  else
    real_log="$work/real.log"
    set +e
    compat_run_on system "$work/real_trace" embree_verify --no-colors --flatten "${run_args[@]}" > "$real_log" 2>&1
    set -e
    compat_check_loaded system "$work/real_trace" > /dev/null || compat_die "the real Embree run did not load real Embree"
  fi
  compat_verify_results "$real_log" | awk '$1 != "PASSED" {print $2}' > "$work/real_failed.txt"
fi

while IFS=$'\t' read -r verdict leaf reason; do
  if [[ "$verdict" == PASSED ]]; then
    if [[ -n "$reason" ]]; then
      echo "XPASS $leaf (listed in known_failures.txt: $reason)"
    else
      echo "PASSED $leaf"
    fi
  elif [[ "$lib" == system ]]; then
    echo "$verdict $leaf"
  elif [[ -n "$reason" && "$verdict" != MISSING ]]; then
    echo "XFAIL $leaf ($verdict: $reason)"
  elif grep -q -x -F "$leaf" "$work/real_failed.txt"; then
    echo "SHARED $leaf (fails on real Embree too)"
  else
    echo "$verdict $leaf"
  fi
done < "$work/classified.txt" > "$work/results.txt"

count() { grep -c "^$1 " "$work/results.txt" || true; }
passed=$(count PASSED) failed=$(count FAILED) missing=$(count MISSING) skipped=$(count SKIPPED)
xfail=$(count XFAIL) shared=$(count SHARED) xpass=$(count XPASS)
cat > "$work/summary.txt" <<EOF
group=$group
lib=$lib
selection=${run_args[*]}
expected=$expected_count
passed=$passed
failed=$failed
missing=$missing
skipped=$skipped
xfail=$xfail
shared=$shared
xpass=$xpass
exit_status=$status
loaded_ok=$loaded_ok
process_ok=$process_ok
seconds=$seconds
cpu_seconds=$(compat_cpu_seconds "$work/trace")
EOF

echo "embree_verify ${run_args[*]}"
echo "group $group on $lib: $expected_count cases, $passed passed, $failed failed, $missing not reported, $skipped skipped," \
     "$xfail known failures, $shared failing on real Embree too, $xpass listed but passing; ${seconds}s, $(compat_cpu_seconds "$work/trace") s CPU" \
     "(embree_verify exit status $status)"
grep -v -E '^PASSED ' "$work/results.txt" | head -40 || true
if [[ $missing -gt 0 ]]; then
  echo "--- the end of embree_verify's output (cases not reported: it stopped early or the group is missing):"
  tail -5 "$work/ours.log"
fi
[[ $loaded_ok == 1 && $process_ok == 1 && $failed == 0 && $missing == 0 && $skipped == 0 && $xpass == 0 ]]
