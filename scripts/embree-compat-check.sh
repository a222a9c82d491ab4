#!/usr/bin/env bash
# The full Embree 3 compatibility comparison of issue 6, real Embree against
# rtaccel's libembree3.so.3 on the same machine in the same run:
#   1. the library's exports and soname, and that the programs load it;
#   2. the embree_verify selection (tests/embree_compat/verify_selection.txt)
#      on both, with pass and fail counts per group and every failure listed;
#   3. every tutorial case (tests/embree_compat/tutorial_cases.txt) rendered
#      by both, with the picture difference;
#   4. the tutorials' times on both.
# Writes OUT/report.md (and the logs and pictures beside it).
#
#   scripts/embree-compat-check.sh [LIBDIR] [OUT]
#
#   LIBDIR  the folder with our libembree3.so.3 (default $EMBREE_COMPAT_LIB or build/compat)
#   OUT     default out/embree-compat
# Environment: REPEAT (timing runs per case and library, default 5),
# SKIP_VERIFY=1 (tutorials and timing only), IMAGE_DIFF (a built
# rtaccel_image_diff; otherwise it is compiled into OUT), CXX (default g++).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
harness="$root/tests/embree_compat"
source "$harness/compat_lib.sh"

lib="${1:-${EMBREE_COMPAT_LIB:-$root/build/compat}}"
out="${2:-$root/out/embree-compat}"
repeat="${REPEAT:-5}"
[[ -e "$lib/libembree3.so.3" ]] || compat_die "no libembree3.so.3 in $lib (build the rtaccel_embree3 target)"
command -v embree_verify >/dev/null || compat_die "embree_verify not found (Debian: embree-tools)"
lib="$(realpath "$lib")"
mkdir -p "$out"
out="$(realpath "$out")"
report="$out/report.md"
started_ms=$(compat_now_ms)

image_diff="${IMAGE_DIFF:-}"
if [[ -z "$image_diff" ]]; then
  image_diff="$out/rtaccel_image_diff"
  "${CXX:-g++}" -std=c++20 -O2 -o "$image_diff" "$harness/image_diff.cpp" "$harness/tga_image.cpp"
fi

seconds_since() { awk -v ms=$(( $(compat_now_ms) - $1 )) 'BEGIN {printf "%.1f", ms / 1000}'; }
field() { sed -n "s/^$2=//p" "$1" | head -1; }  # field SUMMARY KEY

{
  echo "# Embree 3 compatibility: rtaccel's libembree3.so.3 against real Embree"
  echo
  echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC'), rtaccel commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
  echo "- machine: $(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1), $(nproc) cores; load average at start $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "- real Embree: $(compat_expected_embree system) (embree-tools $(dpkg-query -W -f '${Version}' embree-tools 2>/dev/null || echo '?'))"
  echo "- ours: $lib/libembree3.so.3"
  echo "- embree_verify runs one ISA's copy of its tests: $COMPAT_ISA"
  echo
  echo "## Library"
  echo
  echo '```'
  bash "$harness/check_exports.sh" "$lib/libembree3.so.3" "${CXX:-g++}" 2>&1 || true
  bash "$harness/check_loaded_library.sh" "$lib" "$out/loaded" 2>&1 || true
  echo '```'
} > "$report"
echo "library checks done"

# --- 2. embree_verify -------------------------------------------------------
if [[ "${SKIP_VERIFY:-0}" != 1 ]]; then
  verify_ms=$(compat_now_ms)
  mkdir -p "$out/verify/real" "$out/verify/ours"
  rows=() selection=()
  total_cases=0 real_pass=0 real_fail=0 ours_pass=0 ours_fail=0 ours_ok=0
  for group in $(compat_selection_groups); do
    mapfile -t args < <(compat_group_run_args "$group")
    selection+=("${args[@]}")
    real_dir="$out/verify/real/$group" ours_dir="$out/verify/ours/$group"
    bash "$harness/run_verify_group.sh" system "$group" "$real_dir" > "$real_dir.txt" 2>&1 || true
    COMPAT_REAL_LOG="$real_dir/ours.log" \
      bash "$harness/run_verify_group.sh" "$lib" "$group" "$ours_dir" > "$ours_dir.txt" 2>&1 && ok=yes || ok=no
    r="$real_dir/summary.txt" o="$ours_dir/summary.txt"
    cases=$(field "$r" expected)
    rp=$(field "$r" passed); rf=$(( cases - rp ))
    op=$(field "$o" passed); of=$(( cases - op ))
    total_cases=$(( total_cases + cases )); real_pass=$(( real_pass + rp )); real_fail=$(( real_fail + rf ))
    ours_pass=$(( ours_pass + op )); ours_fail=$(( ours_fail + of ))
    [[ $ok == yes ]] && ours_ok=$(( ours_ok + 1 ))
    detail="$(field "$o" failed) failed, $(field "$o" missing) not run, $(field "$o" skipped) skipped, $(field "$o" xfail) known, $(field "$o" shared) shared with real"
    rows+=("| $group | $cases | $rp | $rf | $op | $of | $detail | $(field "$r" seconds) / $(field "$r" cpu_seconds) | $(field "$o" seconds) / $(field "$o" cpu_seconds) | $ok |")
    echo "verify $group: real $rp/$cases, ours $op/$cases ($ok)"
  done
  {
    echo
    echo "## embree_verify"
    echo
    echo "The selection, run as one command (the checks run it group by group):"
    echo
    echo '```'
    echo "embree_verify --no-colors --flatten ${selection[*]}"
    echo '```'
    echo
    echo "Totals: $total_cases cases; real Embree passes $real_pass and fails $real_fail;" \
         "ours passes $ours_pass and fails $ours_fail (failed, not run or skipped)." \
         "$ours_ok of ${#rows[@]} groups acceptable (every failure known or shared with real Embree)."
    echo
    echo "| group | cases | real passed | real failed | ours passed | ours failed | ours' failures | real s (wall / CPU) | ours s (wall / CPU) | acceptable |"
    echo "|---|---:|---:|---:|---:|---:|---|---:|---:|---|"
    printf '%s\n' "${rows[@]}"
    echo
    echo "Failures on ours, by reason (known_failures.txt, or failing on real Embree too; \"unexplained\" needs a look):"
    echo
    for group in $(compat_selection_groups); do
      grep -v '^PASSED ' "$out/verify/ours/$group/results.txt" 2>/dev/null || true
    done | sed -E 's/^(FAILED|MISSING|SKIPPED) ([^ ]+)$/\1 \2 (unexplained)/' |
      sed -E 's/^[A-Z]+ [^ ]+ \((.*)\)$/\1/' | sort | uniq -c | sort -rn | sed 's/^ *\([0-9]*\) /- \1 cases: /'
    echo
    echo "embree_verify took $(seconds_since "$verify_ms") s here for both libraries."
  } >> "$report"

  # Why: one failing case per group run again alone, with a preloaded shim
  # that writes down every error the library reports (embree_verify itself
  # discards the messages).
  shim="$out/error_trace.so"
  "${CXX:-g++}" -std=c++20 -shared -fPIC -O1 -o "$shim" "$harness/error_trace_shim.cpp" -ldl
  {
    echo
    echo "Errors our library reported in the first failing case of each group"
    echo "(that case run alone with tests/embree_compat/error_trace_shim.cpp preloaded):"
    echo
    for group in $(compat_selection_groups); do
      first="$({ grep -v '^PASSED ' "$out/verify/ours/$group/results.txt" 2>/dev/null || true; } | awk 'NR == 1 {print $2}')"
      [[ -n "$first" ]] || continue
      leaf="${first%#*}"
      rm -f "$out/verify/ours/$group/errors.txt"
      COMPAT_ERROR_LOG="$out/verify/ours/$group/errors.txt" COMPAT_PRELOAD="$shim${COMPAT_PRELOAD:+:$COMPAT_PRELOAD}" \
        compat_run_on "$lib" "$out/verify/ours/$group/diag" embree_verify --no-colors --flatten \
        --run "${COMPAT_ISA}\\.${leaf//./\\.}" > "$out/verify/ours/$group/diag.log" 2>&1 || true
      errors="$(sort "$out/verify/ours/$group/errors.txt" 2>/dev/null | uniq -c | sort -rn |
                sed -E 's/^ *([0-9]+) /\1x /' | paste -sd ';' | sed 's/;/; /g')"
      echo "- $group, $first: ${errors:-no error reported (a wrong answer, not a refusal)}"
    done
  } >> "$report"
fi

# --- 3. tutorial pictures ---------------------------------------------------
rows=()
mkdir -p "$out/tutorial"
for case_name in $(compat_tutorial_names); do
  dir="$out/tutorial/$case_name"
  bash "$harness/run_tutorial_case.sh" "$lib" "$case_name" "$dir" "$image_diff" > "$dir.txt" 2>&1 && ok=yes || ok=no
  s="$dir/summary.txt"
  if [[ "$(field "$s" max_percent)" == text ]]; then
    rows+=("| $case_name | text output | $( [[ "$(field "$s" text_identical)" == 1 ]] && echo identical || echo differs ) | | | | $ok |")
  else
    rows+=("| $case_name | $(field "$s" exact_differing) | $(field "$s" exact_differing_percent)% | $(field "$s" exact_max_channel_diff) | $(field "$s" tol_differing) (> $(field "$s" tolerance)) | $(field "$s" max_percent)% | $ok |")
  fi
  echo "tutorial $case_name: $ok"
done
{
  echo
  echo "## Tutorial pictures (512x512, ours against real Embree's, rendered in this run)"
  echo
  echo "| case | pixels differing | of all | largest channel difference | differing by more than the tolerance | limit | within limit |"
  echo "|---|---:|---:|---:|---:|---:|---|"
  printf '%s\n' "${rows[@]}"
  echo
  echo "The pictures and their difference pictures (diff.tga) are in $out/tutorial/."
} >> "$report"

# --- 4. timing --------------------------------------------------------------
# Embree 3.13's tutorials have no benchmark option (only --print-frame-rate,
# which needs the interactive window), so the whole process is timed: once at
# 512x512 and once at 1x1, whose difference is the time of the frame itself
# (set-up, scene loading and the acceleration structure build are in both).
# Median of REPEAT runs each, the two libraries alternating so that a change
# in the machine's load hits both alike.
median() { sort -n | awk '{v[NR] = $1} END {print (NR % 2 ? v[(NR + 1) / 2] : int((v[NR / 2] + v[NR / 2 + 1]) / 2))}'; }
time_once() {  # time_once LIB CASE SIZE -> ms
  local on="$1" case_name="$2" size="$3" start
  mapfile -t cmd < <(compat_tutorial_command "$case_name" "$size" "$out/timing/frame.tga")
  start=$(compat_now_ms)
  (cd "$out/timing" && compat_run_on "$on" "$out/timing/trace" "${cmd[@]}") > /dev/null 2>&1 || echo "failed" >&2
  echo $(( $(compat_now_ms) - start ))
}
mkdir -p "$out/timing"
rows=()
for case_name in $(compat_tutorial_names); do
  declare -A samples=()
  for (( i = 0; i < repeat; ++i )); do
    for on in system "$lib"; do
      key="${on##*/}"
      samples[$key.full]+="$(time_once "$on" "$case_name" "512 512") "
      if [[ "$(compat_tutorial_field "$case_name" 3)" != text ]]; then
        samples[$key.tiny]+="$(time_once "$on" "$case_name" "1 1") "
      fi
    done
  done
  rf=$(echo ${samples[system.full]} | tr ' ' '\n' | median)
  of=$(echo ${samples[${lib##*/}.full]} | tr ' ' '\n' | median)
  if [[ -n "${samples[system.tiny]:-}" ]]; then
    rt=$(echo ${samples[system.tiny]} | tr ' ' '\n' | median)
    ot=$(echo ${samples[${lib##*/}.tiny]} | tr ' ' '\n' | median)
    rframe=$(( rf - rt )) oframe=$(( of - ot ))
    ratio=$(awk -v a="$oframe" -v b="$rframe" 'BEGIN {if (b > 0) printf "%.2f", a / b; else print "-"}')
    rows+=("| $case_name | $rf | $of | $rframe | $oframe | $ratio |")
  else
    rows+=("| $case_name | $rf | $of | - | - | - |")
  fi
  unset samples
  echo "timing $case_name: real $rf ms, ours $of ms"
done
{
  echo
  echo "## Tutorial times (ms, median of $repeat runs each, same machine, same run)"
  echo
  echo "Whole process at 512x512, and the frame alone: the 512x512 time less the 1x1 time"
  echo "(Embree 3.13's tutorials have no benchmark option; see docs/embree-compat.md)."
  echo
  echo "| case | real process | ours process | real frame | ours frame | ours / real (frame) |"
  echo "|---|---:|---:|---:|---:|---:|"
  printf '%s\n' "${rows[@]}"
  echo
  echo "The whole check took $(seconds_since "$started_ms") s; load average at the end $(cut -d' ' -f1-3 /proc/loadavg)."
} >> "$report"
echo "wrote $report"
