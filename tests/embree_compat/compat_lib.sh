# Shared pieces of the Embree 3 compatibility checks, sourced by the ctest
# runners next to it and by scripts/embree-compat-check.sh.
#
# "LIB" below is either a directory holding our libembree3.so.3, or the word
# "system" for the real Embree the dynamic linker finds on its own.

COMPAT_DIR="${COMPAT_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)}"
COMPAT_SELECTION="${COMPAT_SELECTION:-$COMPAT_DIR/verify_selection.txt}"
COMPAT_KNOWN_FAILURES="${COMPAT_KNOWN_FAILURES:-$COMPAT_DIR/known_failures.txt}"
COMPAT_TUTORIALS="${COMPAT_TUTORIALS:-$COMPAT_DIR/tutorial_cases.txt}"
COMPAT_MODELS="${COMPAT_MODELS:-/usr/share/doc/embree3/models}"
COMPAT_ISA="${COMPAT_ISA:-AVX2}"
# Extra libraries preloaded into processes that use OUR library only: in the
# sanitizer build the .so needs the ASan/UBSan runtimes loaded first, and the
# Embree programs are not instrumented. Real Embree runs never get them.
COMPAT_PRELOAD="${COMPAT_PRELOAD:-}"

compat_die() { echo "error: $*" >&2; exit 2; }

# Lines of a case file without comments and blank lines.
compat_entries() { grep -v -E '^[[:space:]]*(#|$)' "$1"; }

compat_selection_groups() { compat_entries "$COMPAT_SELECTION" | awk '{print $1}'; }

# The --run arguments of one group, one per line ("--run" and the pattern).
compat_group_run_args() {
  local group="$1" line pattern
  line="$(compat_entries "$COMPAT_SELECTION" | awk -v g="$group" '$1 == g')"
  [[ -n "$line" ]] || compat_die "no group '$group' in $COMPAT_SELECTION"
  while read -r pattern; do
    printf '%s\n%s\n' --run "${COMPAT_ISA}\\.${pattern}"
  done < <(echo "$line" | awk '{for (i = 3; i <= NF; ++i) print $i}')
}

# The FLAGS column of one group.
compat_group_flags() {
  compat_entries "$COMPAT_SELECTION" | awk -v g="$1" '$1 == g {print $2}'
}

# Runs "$@" on LIB with the dynamic linker tracing what it loads into
# "$trace.ld.<pid>". Returns the command's status.
# When GNU time is there, the process's CPU time goes to "$trace.time"
# (compat_cpu_seconds): on a shared machine it is steadier than the wall clock.
compat_run_on() {
  local lib="$1" trace="$2"; shift 2
  rm -f "$trace".ld.* "$trace.time"
  local timer=()
  [[ -x /usr/bin/time ]] && timer=(/usr/bin/time -q -f '%e %U %S' -o "$trace.time")
  if [[ "$lib" == system ]]; then
    "${timer[@]}" env -u LD_LIBRARY_PATH -u LD_PRELOAD LD_DEBUG=libs LD_DEBUG_OUTPUT="$trace.ld" "$@"
  else
    "${timer[@]}" env LD_LIBRARY_PATH="$lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" LD_PRELOAD="$COMPAT_PRELOAD" \
      LD_DEBUG=libs LD_DEBUG_OUTPUT="$trace.ld" "$@"
  fi
}

# User + system seconds of the last compat_run_on with this trace, or "?".
compat_cpu_seconds() {
  awk 'NF == 3 && $2 ~ /^[0-9.]+$/ {printf "%.1f", $2 + $3; found = 1} END {if (!found) print "?"}' "$1.time" 2>/dev/null ||
    echo "?"
}

# The libembree3 files the traced process initialised, one realpath a line.
compat_loaded_embree() {
  local trace="$1" path
  cat "$trace".ld.* 2>/dev/null | sed -n 's/.*calling init: \(.*libembree3\.so[^ ]*\).*/\1/p' | sort -u |
    while read -r path; do realpath "$path"; done | sort -u
}

# The file LIB stands for: ours in the directory, or the one ld.so.cache names.
compat_expected_embree() {
  local lib="$1"
  if [[ "$lib" == system ]]; then
    local cached
    cached="$(/sbin/ldconfig -p 2>/dev/null | awk '$1 == "libembree3.so.3" {print $NF; exit}')"
    [[ -n "$cached" ]] || compat_die "no libembree3.so.3 in ld.so.cache (is libembree3-3 installed?)"
    realpath "$cached"
  else
    [[ -e "$lib/libembree3.so.3" ]] || compat_die "no libembree3.so.3 in $lib"
    realpath "$lib/libembree3.so.3"
  fi
}

# Fails (status 1, with a message) unless the traced process loaded exactly
# the libembree3 that LIB stands for: a run that silently fell back to the
# system library would otherwise "pass" by testing real Embree against itself.
compat_check_loaded() {
  local lib="$1" trace="$2" expected loaded
  expected="$(compat_expected_embree "$lib")"
  loaded="$(compat_loaded_embree "$trace")"
  if [[ "$loaded" != "$expected" ]]; then
    echo "FAIL: expected the process to load $expected, it loaded: ${loaded:-no libembree3 at all}"
    return 1
  fi
  echo "loaded $loaded"
}

# Leaf results of an embree_verify --flatten log: "PASSED name" or
# "FAILED name". A case line is "NAME ..." then, for some, progress dots or a
# figure, then the verdict in brackets. A name seen a second time in the log gets "#2" (and so on).
compat_verify_results() {
  sed -n -E 's/^[[:space:]]*([^[:space:]]+) \.\.\..*\[(PASSED|FAILED|SKIPPED)\]( \(ignored\))?[[:space:]]*$/\2 \1/p' "$1" |
    sed "s/^\([A-Z]*\) ${COMPAT_ISA}\\./\\1 /" |
    awk '{n = ++seen[$2]; print $1, (n > 1 ? $2 "#" n : $2)}'
}

# The leaf names embree_verify on real Embree runs for these --run arguments,
# numbered as in compat_verify_results. (--print-tests exits with status 1
# even when it lists tests; an empty list is what tells a bad pattern.)
compat_expected_leaves() {
  { env -u LD_LIBRARY_PATH -u LD_PRELOAD embree_verify "$@" --print-tests || true; } |
    grep -v -E '[{}][[:space:]]*$' | sed -E 's/^[[:space:]]+//' | grep -v '^$' |
    sed "s/^${COMPAT_ISA}\\.//" | awk '{n = ++seen[$1]; print (n > 1 ? $1 "#" n : $1)}'
}

# The reason a leaf is a known failure, or nothing.
compat_known_failure_reason() {
  local leaf="$1" pattern reason
  while read -r pattern reason; do
    if [[ "$leaf" =~ ^(${pattern})$ ]]; then echo "$reason"; return 0; fi
  done < <(compat_entries "$COMPAT_KNOWN_FAILURES")
  return 0
}

# Milliseconds since the epoch.
compat_now_ms() { echo $(( $(date +%s%N) / 1000000 )); }

compat_tutorial_names() { compat_entries "$COMPAT_TUTORIALS" | awk '{print $1}'; }

# Field N (2 TOLERANCE, 3 MAX_PERCENT, 4 FLAGS) of one tutorial case.
compat_tutorial_field() {
  local value
  value="$(compat_entries "$COMPAT_TUTORIALS" | awk -v c="$1" -v n="$2" '$1 == c {print $n}')"
  [[ -n "$value" ]] || compat_die "no tutorial case '$1' in $COMPAT_TUTORIALS"
  echo "$value"
}

# The command of one tutorial case, one argument a line, placeholders filled:
#   compat_tutorial_command CASE "512 512" OUT.tga
compat_tutorial_command() {
  local case_name="$1" size="$2" out="$3" arg
  while read -r arg; do
    case "$arg" in
      '{SIZE}') echo "${size% *}"; echo "${size#* }" ;;
      *) arg="${arg//\{OUT\}/$out}"; echo "${arg//\{MODELS\}/$COMPAT_MODELS}" ;;
    esac
  done < <(compat_entries "$COMPAT_TUTORIALS" | awk -v c="$case_name" '$1 == c {for (i = 5; i <= NF; ++i) print $i}')
}
