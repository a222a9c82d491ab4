#!/usr/bin/env bash
# Our libembree3.so.3 offers what a program built against Embree 3 links to:
#   - every rtc* function the system's Embree 3 headers declare with RTC_API
#     is a defined dynamic symbol of the library, and
#   - the library's soname is libembree3.so.3, so programs that record that
#     name (all of them) pick it up through LD_LIBRARY_PATH.
#
#   check_exports.sh LIBRARY_FILE CXX_COMPILER [HEADER_DIR]
#
# The declarations are read from the preprocessed header, not with a text
# search: RTC_API is a macro that expands to extern "C" with default
# visibility when RTC_EXPORT_API is defined, which tells an exported
# declaration from the header's inline helpers (rtcInitIntersectContext, ...)
# and copes with declarations split over several lines.
set -euo pipefail

[[ $# -ge 2 ]] || { echo "usage: check_exports.sh LIBRARY_FILE CXX_COMPILER [HEADER_DIR]" >&2; exit 2; }
library="$1" cxx="$2" header_dir="${3:-/usr/include}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

echo '#include <embree3/rtcore.h>' |
  "$cxx" -x c++ -E -P -DRTC_EXPORT_API -I"$header_dir" - > "$work/rtcore.i"
# Join the whole unit into one line, cut it at ';' and '{' so each piece is at
# most one declaration, keep the pieces with the export attribute.
tr '\n' ' ' < "$work/rtcore.i" | tr ';{' '\n\n' |
  grep -E 'visibility *\( *"default" *\)' |
  grep -o -E '\brtc[A-Za-z0-9_]+ *\(' | tr -d ' (' | sort -u > "$work/declared.txt"
declared=$(wc -l < "$work/declared.txt")
# A parse that finds almost nothing would make this check pass vacuously.
[[ $declared -ge 50 ]] || { echo "FAIL: only $declared rtc* declarations found in the headers"; exit 1; }

nm -D --defined-only "$library" | awk '$2 ~ /^[TtWiV]$/ {print $3}' | { grep -E '^rtc' || true; } | sort -u > "$work/exported.txt"
missing="$(comm -23 "$work/declared.txt" "$work/exported.txt")"
extra="$(comm -13 "$work/declared.txt" "$work/exported.txt")"
echo "$declared rtc* functions declared in $header_dir/embree3, $(wc -l < "$work/exported.txt") exported by $library"
[[ -z "$extra" ]] || echo "exported but not declared (allowed): $(echo $extra)"

soname="$(readelf -d "$library" | sed -n 's/.*(SONAME).*\[\(.*\)\].*/\1/p')"
echo "soname: ${soname:-none}"

status=0
if [[ -n "$missing" ]]; then
  echo "FAIL: declared but not exported:"; echo "$missing" | sed 's/^/  /'; status=1
fi
if [[ "$soname" != libembree3.so.3 ]]; then
  echo "FAIL: the soname is '${soname:-none}', not libembree3.so.3"; status=1
fi
exit $status
