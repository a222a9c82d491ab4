#!/usr/bin/env bash
# The demo: trace primary and diffuse rays with every accelerator the CLI
# lists, on a generated scene and on each mesh fetched into MESH_DIR, and
# print the trace reports (one JSON line each) on stdout. Progress goes to
# stderr.
#
# Environment: RTACCEL_CLI (build/tools/rtaccel/rtaccel), OUT_DIR (out),
# MESH_DIR (cache/meshes), DEMO_SCENES (uniform:100000), DEMO_SIZE (image side
# of each ray set, 256), DEMO_NAIVE_SIZE (side for the naive structure, 32:
# it tests every triangle for every ray).
set -euo pipefail

cli="${RTACCEL_CLI:-build/tools/rtaccel/rtaccel}"
out="${OUT_DIR:-out}"
mesh_dir="${MESH_DIR:-cache/meshes}"
size="${DEMO_SIZE:-256}"
naive_size="${DEMO_NAIVE_SIZE:-32}"
read -r -a scenes <<<"${DEMO_SCENES:-uniform:100000}"

if [[ ! -x "$cli" ]]; then
  echo "demo: $cli not found; run 'make build' first" >&2
  exit 1
fi
mkdir -p "$out"

for mesh in bunny00.off armadillo.off refined_elephant.off; do
  [[ -s "$mesh_dir/$mesh" ]] && scenes+=("$mesh_dir/$mesh")
done

mapfile -t accels < <("$cli" accels)
if (( ${#accels[@]} == 0 )); then
  echo "demo: '$cli accels' listed no accelerators" >&2
  exit 1
fi
echo "demo: accelerators: ${accels[*]}" >&2

for scene in "${scenes[@]}"; do
  tag="$(basename "$scene")"
  tag="${tag//[^A-Za-z0-9._-]/_}"
  echo "demo: scene $scene" >&2
  declare -A made=()
  for kind in primary diffuse; do
    for accel in "${accels[@]}"; do
      side="$size"
      [[ "$accel" == naive ]] && side="$naive_size"
      rays="$out/$tag.$kind.${side}.rays"
      if [[ -z "${made[$rays]:-}" ]]; then
        "$cli" rays "$kind" --mesh "$scene" --out "$rays" --width "$side" --height "$side" --seed 1 >&2
        made[$rays]=1
      fi
      "$cli" trace --mesh "$scene" --rays "$rays" --out "$out/$tag.$kind.$accel.hits" --accel "$accel"
    done
  done
done
echo "demo: rays and hits are in $out/" >&2
