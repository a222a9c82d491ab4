#!/usr/bin/env bash
# End-to-end tests of the rtaccel command line, one case per ctest test.
#
#   cli_test.sh CASE RTACCEL CLI_CHECK WORKDIR
#
# CASE is one of the functions named case_* below. Each runs in its own
# empty WORKDIR and exits non-zero with a FAIL line on the first problem.
set -u

[ $# -eq 4 ] || { echo "usage: $0 CASE RTACCEL CLI_CHECK WORKDIR" >&2; exit 2; }
CASE=$1
RTACCEL=$2
CHECK=$3
WORK=$4

# The programs by absolute path: the cases run inside WORKDIR.
case $RTACCEL in /*) ;; *) RTACCEL=$PWD/$RTACCEL ;; esac
case $CHECK in /*) ;; *) CHECK=$PWD/$CHECK ;; esac

rm -rf "$WORK" && mkdir -p "$WORK" && cd "$WORK" || exit 2

fail() {
  echo "FAIL: $*" >&2
  for f in out.txt err.txt; do
    [ -s "$f" ] && { echo "--- $f:" >&2; head -n 20 "$f" >&2; }
  done
  exit 1
}

# ok ARGS...: rtaccel must succeed; its stdout is left in out.txt.
ok() {
  "$RTACCEL" "$@" >out.txt 2>err.txt
  local rc=$?
  [ $rc -eq 0 ] || fail "rtaccel $* exited with $rc"
  [ -s err.txt ] && fail "rtaccel $* wrote to stderr"
  return 0
}

# expect_error CODE NEEDLE ARGS...: rtaccel must exit with CODE, print
# nothing on stdout and exactly one line on stderr, of the form
# "rtaccel: error: ...", that contains NEEDLE (the file or flag at fault).
expect_error() {
  local code=$1 needle=$2
  shift 2
  "$RTACCEL" "$@" >out.txt 2>err.txt
  local rc=$?
  [ $rc -eq "$code" ] || fail "rtaccel $* exited with $rc, expected $code"
  [ -s out.txt ] && fail "rtaccel $* wrote to stdout on error"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "rtaccel $*: stderr is not exactly one line"
  grep -q '^rtaccel: error: ' err.txt || fail "rtaccel $*: stderr does not start with 'rtaccel: error: '"
  grep -qF -- "$needle" err.txt || fail "rtaccel $*: error does not mention '$needle'"
  echo "ok ($rc): rtaccel $* -> $(cat err.txt)"
}

# file_size FILE
file_size() { wc -c <"$1" | tr -d ' '; }

MESH=uniform:2000

# make_rays KIND FILE [MESH]: 64x48 rays.
make_rays() {
  ok rays "$1" --mesh "${3:-$MESH}" --out "$2" --width 64 --height 48 --seed 5
  [ "$(file_size "$2")" -eq $((16 + 3072 * 32)) ] || fail "$2 has the wrong size"
}

case_end_to_end() {
  ok scene "$MESH" scene.obj
  [ -s scene.obj ] || fail "scene.obj not written"
  grep -q 2000 out.txt || fail "scene summary does not give the triangle count"

  ok accels
  for name in naive bvh-median bvh-sah; do
    grep -qx -- "$name" out.txt || fail "accels does not list $name"
  done

  for kind in primary diffuse shadow random; do
    make_rays "$kind" "$kind.rays"
    [ "$(wc -l <out.txt)" -eq 1 ] || fail "rays summary is not one line"
    grep -q 3072 out.txt || fail "rays summary does not give the count"
  done

  ok trace --mesh "$MESH" --rays primary.rays --out primary.hits
  "$CHECK" trace-json out.txt 3072 closest 3 || fail "trace JSON line"
  [ "$(file_size primary.hits)" -eq $((16 + 3072 * 16)) ] || fail "primary.hits has the wrong size"

  ok trace --mesh "$MESH" --rays diffuse.rays --repeat 5 --threads 1 --accel bvh-median
  "$CHECK" trace-json out.txt 3072 closest 5 || fail "trace JSON line (repeat 5)"
  grep -q '"accel":"bvh-median"' out.txt || fail "trace JSON does not name the accelerator"

  ok trace --mesh "$MESH" --rays shadow.rays --occluded --out shadow.hits
  "$CHECK" trace-json out.txt 3072 any 3 || fail "trace JSON line (occluded)"

  # The OBJ written by `scene` traces like the generated scene itself.
  ok trace --mesh scene.obj --rays primary.rays --out primary_obj.hits --repeat 1
  "$CHECK" compare-hits primary.hits primary_obj.hits || fail "OBJ and spec disagree"

  # Results do not depend on the thread count.
  ok trace --mesh "$MESH" --rays diffuse.rays --out t1.hits --threads 1 --repeat 1
  ok trace --mesh "$MESH" --rays diffuse.rays --out t2.hits --threads 2 --repeat 1
  "$CHECK" same-hits t1.hits t2.hits || fail "hits depend on the thread count"

  ok info "$MESH"
  grep -q 'triangles.*2000' out.txt || fail "info table lacks the triangle count"
  grep -qi 'bytes per triangle' out.txt || fail "info table lacks bytes per triangle"
  grep -qi 'SAH traversal cost' out.txt || fail "info table lacks the SAH constants"
  ok info "$MESH" --json
  "$CHECK" info-json out.txt 2000 || fail "info JSON"
  # --sah-leaf-size overrides --leaf-size for bvh-sah, in either order.
  ok info "$MESH" --json --accel bvh-sah --sah-leaf-size 1 --leaf-size 8
  grep -q '"max_leaf_triangles":1,' out.txt || fail "--sah-leaf-size 1 did not give single-triangle leaves"
  ok info "$MESH" --json --accel bvh-median --leaf-size 1
  grep -q '"max_leaf_triangles":1,' out.txt || fail "--leaf-size 1 did not give single-triangle leaves"
  ok info scene.obj --json --accel naive --leaf-size 2
  "$CHECK" info-json out.txt 2000 || fail "info JSON for the OBJ file"
}

# Every registered structure (bvh-median and bvh-sah at least) returns the
# naive structure's closest hits (ties aside) and exactly its any-hit answers.
hits_agree_on() {
  local mesh=$1
  ok accels
  local accels
  accels=$(grep -vx naive out.txt)
  for required in bvh-median bvh-sah; do
    grep -qx -- "$required" <<<"$accels" || fail "$required is not registered"
  done
  for kind in primary diffuse shadow random; do
    make_rays "$kind" "$kind.rays" "$mesh"
    ok trace --mesh "$mesh" --rays "$kind.rays" --accel naive --out "$kind.naive.hits" --repeat 1
    ok trace --mesh "$mesh" --rays "$kind.rays" --accel naive --occluded \
      --out "$kind.naive.any.hits" --repeat 1
    for accel in $accels; do
      ok trace --mesh "$mesh" --rays "$kind.rays" --accel "$accel" --out "$kind.$accel.hits" \
        --repeat 1
      "$CHECK" compare-hits "$kind.naive.hits" "$kind.$accel.hits" ||
        fail "$accel disagrees with naive on $kind rays of $mesh"
      ok trace --mesh "$mesh" --rays "$kind.rays" --accel "$accel" --occluded \
        --out "$kind.$accel.any.hits" --repeat 1
      "$CHECK" same-hits "$kind.naive.any.hits" "$kind.$accel.any.hits" ||
        fail "$accel disagrees with naive on occlusion of $kind rays of $mesh"
    done
  done
}
case_hits_agree_uniform() { hits_agree_on uniform:2000; }
case_hits_agree_clustered() { hits_agree_on clustered:2000:3; }
case_hits_agree_small_leaves() {
  make_rays diffuse d.rays
  ok trace --mesh "$MESH" --rays d.rays --accel naive --out naive.hits --repeat 1
  ok trace --mesh "$MESH" --rays d.rays --accel bvh-sah --leaf-size 1 --sah-bins 4 \
    --sah-traversal-cost 0.5 --out sah.hits --repeat 1
  "$CHECK" compare-hits naive.hits sah.hits || fail "bvh-sah with other options disagrees"
}

case_help() {
  ok --help
  grep -q 'trace' out.txt || fail "--help does not list the subcommands"
  for sub in scene rays trace info accels; do
    ok "$sub" --help
    grep -qi 'usage' out.txt || fail "$sub --help prints no usage"
  done
  ok trace --help
  for flag in --mesh --rays --out --accel --occluded --threads --repeat --leaf-size --max-depth \
    --sah-bins --sah-traversal-cost --sah-triangle-cost; do
    grep -qF -- "$flag" out.txt || fail "trace --help does not document $flag"
  done
}

case_error_missing_mesh() {
  make_rays primary r.rays
  expect_error 1 no-such-mesh.obj trace --mesh no-such-mesh.obj --rays r.rays
  expect_error 1 no-such-mesh.obj info no-such-mesh.obj
  expect_error 1 no-such-mesh.obj rays primary --mesh no-such-mesh.obj --out x.rays
  expect_error 1 no-such-mesh.obj scene no-such-mesh.obj x.obj
  expect_error 1 no-such.rays trace --mesh "$MESH" --rays no-such.rays
}

case_error_malformed_rays() {
  make_rays primary good.rays
  printf 'this is not a rays file at all, just some text\n' >garbage.rays
  expect_error 1 garbage.rays trace --mesh "$MESH" --rays garbage.rays
  head -c 1000 good.rays >truncated.rays
  expect_error 1 truncated.rays trace --mesh "$MESH" --rays truncated.rays
  : >empty.rays
  expect_error 1 empty.rays trace --mesh "$MESH" --rays empty.rays
  # A .hits file is no .rays file.
  ok trace --mesh "$MESH" --rays good.rays --out good.hits --repeat 1
  expect_error 1 good.hits trace --mesh "$MESH" --rays good.hits
  # A malformed mesh file.
  printf 'v 0 0 0\nv 1 0 0\nf 1 2 999\nthis is garbage\n' >broken.obj
  "$RTACCEL" info broken.obj >out.txt 2>err.txt
  local rc=$?
  # Either a clear error naming the file or, if the importer accepts it, the
  # bad index flagged; never a crash.
  if [ $rc -ne 0 ]; then
    [ $rc -eq 1 ] || fail "info broken.obj exited with $rc"
    [ "$(wc -l <err.txt)" -eq 1 ] && grep -q '^rtaccel: error: .*broken.obj' err.txt ||
      fail "info broken.obj: error is not one line naming the file"
  fi
}

case_error_unknown_accel() {
  make_rays primary r.rays
  expect_error 2 kd-tree trace --mesh "$MESH" --rays r.rays --accel kd-tree
  expect_error 2 kd-tree info "$MESH" --accel kd-tree
  expect_error 2 kd-tree rays diffuse --mesh "$MESH" --out x.rays --accel kd-tree
}

case_error_bad_flag() {
  make_rays primary r.rays
  expect_error 2 --frobnicate trace --mesh "$MESH" --rays r.rays --frobnicate
  expect_error 2 --rays trace --mesh "$MESH"
  expect_error 2 --mesh trace --rays r.rays
  expect_error 2 --repeat trace --mesh "$MESH" --rays r.rays --repeat
  expect_error 2 no-such-subcommand no-such-subcommand --mesh "$MESH"
  expect_error 2 subcommand
  expect_error 2 out scene "$MESH"
  expect_error 2 --out rays primary --mesh "$MESH"
  expect_error 2 sideways rays sideways --mesh "$MESH" --out x.rays
  expect_error 2 --width rays primary --mesh "$MESH" --out x.rays --width 0
  expect_error 2 --height rays primary --mesh "$MESH" --out x.rays --height 100000
  expect_error 2 --seed rays random --mesh "$MESH" --out x.rays --seed=-1
  expect_error 2 --seed rays random --mesh "$MESH" --out x.rays --seed 0x10
  expect_error 2 --width rays primary --mesh "$MESH" --out x.rays --width 20000 --height 20000
}

case_error_bad_scene_spec() {
  expect_error 2 uniform:abc info uniform:abc
  expect_error 2 uniform:-5 scene uniform:-5 x.obj
  expect_error 2 uniform: scene uniform: x.obj
  expect_error 2 uniform:99999999999 info uniform:99999999999
  expect_error 2 clustered:10:x rays primary --mesh clustered:10:x --out x.rays
  make_rays primary r.rays
  expect_error 2 uniform:0 trace --mesh uniform:0 --rays r.rays
  [ -e x.obj ] && fail "a file was written for a bad spec"
  return 0
}

case_error_bad_repeat() {
  make_rays primary r.rays
  expect_error 2 --repeat trace --mesh "$MESH" --rays r.rays --repeat 0
  expect_error 2 --repeat trace --mesh "$MESH" --rays r.rays --repeat -1
  expect_error 2 --repeat trace --mesh "$MESH" --rays r.rays --repeat=-3
  expect_error 2 --repeat trace --mesh "$MESH" --rays r.rays --repeat abc
  expect_error 2 --repeat trace --mesh "$MESH" --rays r.rays --repeat 1000000000
}

case_error_bad_threads() {
  make_rays primary r.rays
  expect_error 2 --threads trace --mesh "$MESH" --rays r.rays --threads 100000
  expect_error 2 --threads trace --mesh "$MESH" --rays r.rays --threads 99999999999999999999999
  expect_error 2 --threads trace --mesh "$MESH" --rays r.rays --threads -3
  expect_error 2 --threads trace --mesh "$MESH" --rays r.rays --threads=-1
  expect_error 2 --threads trace --mesh "$MESH" --rays r.rays --threads 1.5
  expect_error 2 --threads info "$MESH" --threads 5000
}

case_error_bad_build_options() {
  make_rays primary r.rays
  expect_error 2 --leaf-size trace --mesh "$MESH" --rays r.rays --leaf-size 0
  expect_error 2 --sah-bins trace --mesh "$MESH" --rays r.rays --sah-bins 1
  expect_error 2 --sah-bins info "$MESH" --sah-bins 1000
  expect_error 2 --max-depth info "$MESH" --max-depth 0
  expect_error 2 --sah-triangle-cost info "$MESH" --sah-triangle-cost nan
  expect_error 2 --sah-traversal-cost info "$MESH" --sah-traversal-cost -1
  expect_error 2 --sah-traversal-cost info "$MESH" --sah-traversal-cost inf
  expect_error 2 --triangle-test info "$MESH" --triangle-test exact
  expect_error 2 --grid-lambda info "$MESH" --accel grid --grid-lambda 0
  expect_error 2 --grid-max-cells info "$MESH" --accel grid --grid-max-cells 0
}

case_error_unwritable_output() {
  make_rays primary r.rays
  expect_error 1 no-such-dir/x.obj scene "$MESH" no-such-dir/x.obj
  expect_error 1 no-such-dir/x.rays rays primary --mesh "$MESH" --out no-such-dir/x.rays
  expect_error 1 no-such-dir/x.hits trace --mesh "$MESH" --rays r.rays --out no-such-dir/x.hits
}

if ! declare -F "case_$CASE" >/dev/null; then
  echo "unknown case $CASE" >&2
  exit 2
fi
"case_$CASE"
echo "PASS: $CASE"
