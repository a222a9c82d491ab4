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

# build --out S.rtaccel, then trace --structure S: the same hits as tracing
# the mesh (and as naive); a saved file that is not a structure, is cut
# short or was changed is one clear error naming it.
case_saved_structure() {
  make_rays diffuse d.rays
  ok trace --mesh "$MESH" --rays d.rays --accel naive --out naive.hits --repeat 1
  for accel in bvh4 bvh8; do
    ok build --mesh "$MESH" --accel "$accel" --out "$accel.rtaccel"
    grep -q "\"accel\":\"$accel\"" out.txt || fail "build does not report $accel"
    grep -q '"structure_bytes":[1-9]' out.txt || fail "build does not report the structure's bytes"
    ok trace --structure "$accel.rtaccel" --rays d.rays --out "$accel.hits" --repeat 1 --threads 1
    grep -q '"load_ms"' out.txt || fail "trace --structure reports no load time"
    "$CHECK" compare-hits naive.hits "$accel.hits" || fail "the loaded $accel disagrees with naive"
    ok trace --structure "$accel.rtaccel" --rays d.rays --occluded --repeat 1 --wide-isa portable
  done
  head -c 100 bvh8.rtaccel >cut.rtaccel
  expect_error 1 cut.rtaccel trace --structure cut.rtaccel --rays d.rays
  cp bvh8.rtaccel changed.rtaccel
  printf '\377' | dd of=changed.rtaccel bs=1 seek=200 conv=notrunc 2>/dev/null
  expect_error 1 checksum trace --structure changed.rtaccel --rays d.rays
  expect_error 1 'RTAS' trace --structure d.rays --rays d.rays
  expect_error 1 no-such.rtaccel trace --structure no-such.rtaccel --rays d.rays
  expect_error 2 'cannot be saved' build --mesh "$MESH" --accel grid --out grid.rtaccel
  expect_error 2 --structure trace --structure bvh8.rtaccel --mesh "$MESH" --rays d.rays
  expect_error 1 no-such-dir build --mesh "$MESH" --out no-such-dir/s.rtaccel
}

case_help() {
  ok --help
  grep -q 'trace' out.txt || fail "--help does not list the subcommands"
  for sub in scene rays trace build info accels; do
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

# A JSON scene of two placed copies of one soup; mesh 0 has no instance, so
# geom (the file's mesh index, 1) differs from the bottom level's geometry id
# (0), and the ids are not the instances' indices.
write_scene_json() {
  cat >scene.json <<'EOF'
{"meshes": [{"spec": "clustered:50"}, {"spec": "uniform:1500:7"}],
 "instances": [
   {"mesh": 1, "id": 3},
   {"mesh": 1, "id": 11, "transform": [0,0,1,1.25, 0,1,0,0.125, -1,0,0,1], "mask": 4294967295}]}
EOF
}

case_scene_trace() {
  write_scene_json
  for kind in primary diffuse shadow; do
    ok rays "$kind" --scene scene.json --out "$kind.rays" --width 64 --height 48 --seed 5
    grep -q '3000 triangles in 2 instances' out.txt || fail "rays summary does not describe the scene"
  done

  ok trace --scene scene.json --rays primary.rays --out primary.hits --repeat 1
  "$CHECK" trace-json out.txt 3072 closest 1 || fail "trace --scene JSON line"
  grep -q '"scene":"scene.json"' out.txt || fail "trace --scene JSON does not name the scene"
  grep -q '"instances":2,"triangles":1500,"instanced_triangles":3000' out.txt ||
    fail "trace --scene JSON does not count instances and triangles"
  "$CHECK" scene-hits scene.json primary.rays primary.hits closest || fail "primary hits disagree with naive"
  ok trace --scene scene.json --rays diffuse.rays --out diffuse.hits --repeat 1 --accel bvh-sah
  "$CHECK" scene-hits scene.json diffuse.rays diffuse.hits closest || fail "diffuse hits disagree with naive"
  ok trace --scene scene.json --rays shadow.rays --occluded --out shadow.hits --repeat 1
  "$CHECK" trace-json out.txt 3072 any 1 || fail "trace --scene --occluded JSON line"
  "$CHECK" scene-hits scene.json shadow.rays shadow.hits any || fail "occlusion disagrees with naive"

  # The same rays on a mesh: still version 1.
  ok trace --mesh uniform:1500:7 --rays primary.rays --out mesh.hits --repeat 1
  "$CHECK" hits-version mesh.hits 1 || fail "trace --mesh no longer writes version 1"
  [ "$(file_size mesh.hits)" -eq $((16 + 3072 * 16)) ] || fail "mesh.hits has the wrong size"
}

case_scene_info_render() {
  write_scene_json
  ok info --scene scene.json
  grep -q 'instances  *2$' out.txt || fail "info --scene lacks the instance count"
  grep -q 'instanced triangles  *3000$' out.txt || fail "info --scene lacks the instanced triangles"
  ok info --scene scene.json --json
  grep -q '"meshes_in_file":2,"instances_in_file":2' out.txt || fail "info --scene --json file counts"
  grep -q '"meshes":1,"instances":2,"triangles":1500,"instanced_triangles":3000' out.txt ||
    fail "info --scene --json stats"
  ok render --scene scene.json --out shaded.png --width 64 --height 48
  [ -s shaded.png ] || fail "render --scene wrote no PNG"
  grep -q '2 instances of 1 meshes' out.txt || fail "render --scene summary"
  ok render --scene scene.json --mode depth --out depth.png --width 32 --height 32
  expect_error 2 heatmap render --scene scene.json --mode heatmap --out heat.png
  [ -e heat.png ] && fail "a heat map was written for a scene"
  return 0
}

case_error_scene_file() {
  write_scene_json
  make_rays primary r.rays
  expect_error 2 --mesh trace --rays r.rays
  expect_error 2 --scene trace --mesh "$MESH" --scene scene.json --rays r.rays
  expect_error 2 --scene info "$MESH" --scene scene.json
  expect_error 1 no-such.json trace --scene no-such.json --rays r.rays
  printf '{"meshes": [{"spec": "uniform:10"}], "instances": [{"mesh": 1}]}' >bad_index.json
  expect_error 1 'bad_index.json: instances[0].mesh: 1 is out of range' trace --scene bad_index.json --rays r.rays
  printf '{"meshes": [{"spec": "uniform:10"}], "instances": [{"mesh": 0, "transform": [1,0,0,0, 0,1,0,0, 0,0,0,0]}]}' \
    >singular.json
  expect_error 1 'singular.json: instances[0].transform: is singular' info --scene singular.json
  printf '{"meshes": [{"file": "missing.ply"}], "instances": []}' >missing_mesh.json
  expect_error 1 'missing_mesh.json: meshes[0].file: missing.ply' render --scene missing_mesh.json --out x.png
  printf '{"meshes": [], "instances": [], "extra": 1}' >unknown_key.json
  expect_error 1 'unknown key "extra"' rays primary --scene unknown_key.json --out x.rays
  expect_error 2 --leaf-size trace --scene scene.json --rays r.rays --leaf-size 0
  if [ -e x.png ] || [ -e x.rays ]; then fail "a file was written for a bad scene"; fi
  return 0
}

if ! declare -F "case_$CASE" >/dev/null; then
  echo "unknown case $CASE" >&2
  exit 2
fi
"case_$CASE"
echo "PASS: $CASE"
