#!/usr/bin/env bash
# rtaccel_image_diff tells pictures apart: hand-made 4x2 TGA files with known
# differences, both row orders, a size mismatch and a truncated file.
#
#   image_diff_selftest.sh IMAGE_DIFF WORKDIR
set -euo pipefail
tool="$1" work="$2"
mkdir -p "$work"
cd "$work"

byte() { printf "\\$(printf '%03o' "$1")"; }
# tga FILE DESCRIPTOR WIDTH PIXELS...: 2 rows; PIXELS are "b g r" octal escapes.
tga() {
  local file="$1" descriptor="$2" width="$3"; shift 3
  { printf '\0\0\2\0\0\0\0\0\0\0\0\0'; byte "$width"; printf '\0\2\0\30'; byte "$descriptor"; } > "$file"
  local pixel
  for pixel in "$@"; do printf "$pixel" >> "$file"; done
}
# Rows top first: red green blue white / black grey yellow cyan.
row0=('\0\0\377' '\0\377\0' '\377\0\0' '\377\377\377')
row1=('\0\0\0' '\200\200\200' '\0\377\377' '\377\377\0')
tga a.tga 32 4 "${row0[@]}" "${row1[@]}"
tga bottom_first.tga 0 4 "${row1[@]}" "${row0[@]}"
changed=("${row1[@]}"); changed[1]='\212\200\200'   # grey's blue +10
tga b.tga 32 4 "${row0[@]}" "${changed[@]}"
tga wide.tga 32 2 '\0\0\0' '\0\0\0' '\0\0\0' '\0\0\0'
head -c 30 a.tga > truncated.tga

status=0
expect() {  # expect WHAT WANTED_STATUS WANTED_TEXT ARGS...
  local what="$1" wanted_status="$2" wanted_text="$3" out got; shift 3
  set +e; out="$("$tool" "$@" 2>&1)"; got=$?; set -e
  if [[ $got != "$wanted_status" || "$out" != *"$wanted_text"* ]]; then
    echo "FAIL: $what: status $got, output: $out (wanted status $wanted_status and '$wanted_text')"; status=1
  else
    echo "ok: $what"
  fi
}
expect "identical pictures" 0 "differing=0 differing_percent=0.0000 max_channel_diff=0" a.tga a.tga
expect "the same picture stored bottom row first" 0 "differing=0 " a.tga bottom_first.tga
expect "one channel off by 10" 0 "pixels=8 differing=1 differing_percent=12.5000 max_channel_diff=10" a.tga b.tga
expect "within a tolerance of 10" 0 "differing=0 " a.tga b.tga --tolerance 10
expect "over a 10% limit" 1 "over limit" a.tga b.tga --max-differing-percent 10
expect "under a 20% limit" 0 "differing=1 " a.tga b.tga --max-differing-percent 20
expect "over a channel limit" 1 "a channel differs by 10" a.tga b.tga --max-channel-diff 9
expect "different sizes" 1 "size_mismatch" a.tga wide.tga
expect "a truncated file" 2 "truncated" a.tga truncated.tga
expect "a missing file" 2 "cannot open" a.tga missing.tga
"$tool" a.tga b.tga --diff-image diff.tga > /dev/null
expect "the difference picture is a picture of the same size" 0 "pixels=8 " a.tga diff.tga
exit $status
