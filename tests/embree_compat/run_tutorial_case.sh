#!/usr/bin/env bash
# One of Embree's tutorials (tutorial_cases.txt) rendered by real Embree and by
# our libembree3 in the same run, and the two pictures compared.
#
#   run_tutorial_case.sh LIBDIR CASE WORKDIR IMAGE_DIFF
#
# Real Embree's picture is the independent answer: it is rendered here, never
# stored. Both processes are checked (from the dynamic linker's trace) to have
# loaded the library they were meant to. Writes WORKDIR/real.tga, ours.tga,
# diff.tga, the programs' output, and WORKDIR/summary.txt (key=value: the
# exact figures at tolerance 0 and the pass/fail figure at the case's
# tolerance). Exit status 0 when the pictures agree within the case's limits.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/compat_lib.sh"

[[ $# -eq 4 ]] || compat_die "usage: run_tutorial_case.sh LIBDIR CASE WORKDIR IMAGE_DIFF"
lib="$(realpath "$1")" case_name="$2" work="$3" image_diff="$4"
mkdir -p "$work"
tolerance="$(compat_tutorial_field "$case_name" 2)"
max_percent="$(compat_tutorial_field "$case_name" 3)"
mapfile -t probe < <(compat_tutorial_command "$case_name" "512 512" x)
program="${probe[0]:-}"
command -v "$program" >/dev/null || compat_die "$program not found (Debian: embree-tools)"

# Renders with one library; the process's status, stdout+stderr, time in ms.
render() {
  local which="$1" on="$2" start status
  mapfile -t cmd < <(compat_tutorial_command "$case_name" "512 512" "$work/$which.tga")
  rm -f "$work/$which.tga"
  start=$(compat_now_ms)
  set +e
  (cd "$work" && compat_run_on "$on" "$work/$which.trace" "${cmd[@]}") > "$work/$which.out" 2>&1
  status=$?
  set -e
  echo "$which: ${cmd[*]} -> status $status, $(( $(compat_now_ms) - start )) ms"
  compat_check_loaded "$on" "$work/$which.trace" | sed "s/^/$which: /"
  [[ ${PIPESTATUS[0]} == 0 ]] || return 1
  if [[ $status != 0 ]]; then
    echo "$which: the program failed:"; tail -5 "$work/$which.out"; return 1
  fi
}

render real system || compat_die "real Embree could not render $case_name"
ours_ok=1
render ours "$lib" || ours_ok=0

{
  echo "case=$case_name"
  echo "tolerance=$tolerance"
  echo "max_percent=$max_percent"
  echo "ours_ran=$ours_ok"
} > "$work/summary.txt"
[[ $ours_ok == 1 ]] || { echo "FAIL: $case_name did not run on our library"; exit 1; }

if [[ "$max_percent" == text ]]; then
  # The program prints its findings; the text must be the same.
  if diff -u "$work/real.out" "$work/ours.out" > "$work/text.diff"; then
    echo "output identical ($(wc -l < "$work/real.out") lines)"
    echo "text_identical=1" >> "$work/summary.txt"
    exit 0
  fi
  echo "text_identical=0" >> "$work/summary.txt"
  echo "FAIL: the output differs from real Embree's:"; head -20 "$work/text.diff"; exit 1
fi

[[ -s "$work/ours.tga" ]] || { echo "FAIL: no picture from our library"; exit 1; }
exact="$("$image_diff" "$work/real.tga" "$work/ours.tga" --diff-image "$work/diff.tga")" || true
echo "exact: $exact"
echo "$exact" | tr ' ' '\n' | grep '=' | sed 's/^/exact_/' >> "$work/summary.txt"
set +e
judged="$("$image_diff" "$work/real.tga" "$work/ours.tga" --tolerance "$tolerance" --max-differing-percent "$max_percent")"
status=$?
set -e
echo "judged (a pixel differs when a channel is off by more than $tolerance, limit $max_percent%): $judged"
echo "$judged" | head -1 | tr ' ' '\n' | grep '=' | sed 's/^/tol_/' >> "$work/summary.txt"
echo "within_limits=$(( status == 0 ))" >> "$work/summary.txt"
[[ $status == 0 ]] || echo "FAIL: the picture differs from real Embree's beyond the limit (see $work/diff.tga)"
exit "$status"
