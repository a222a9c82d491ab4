#!/usr/bin/env bash
# Scaling measurements (issue 5): build time and trace time per ray of each
# accelerator at about 100k, 1M and 4M triangles, on the uniform soup and on
# a subdivided real mesh. Runs `rtaccel bench` once per scene, reads its
# bench.json and writes one Markdown table to OUT/scaling.md (also printed).
#
# Usage: scripts/scaling.sh [options] [-- extra rtaccel bench options]
#   --rtaccel PATH   the CLI (default build/tools/rtaccel/rtaccel; $RTACCEL_CLI)
#   --accels LIST    comma-separated accelerators (default bvh-sah,bvh8,embree)
#   --scenes LIST    comma-separated scene specs, replacing the default six:
#                    uniform:100000,uniform:1000000,uniform:4000000 and
#                    subdivided:L:MESH for each L of --levels
#   --mesh FILE      the real mesh to subdivide (default cache/meshes/bunny00.off,
#                    75,408 triangles; `make meshes` fetches it)
#   --levels LIST    subdivision levels (default 0,2,3: 75k, 1.2M, 4.8M triangles)
#   --rays LIST      ray kinds (default primary,diffuse,shadow)
#   --width W, --height H   rays per kind W x H (default 256 x 256)
#   --repeat N       timed runs per ray kind, median reported (default 3)
#   --threads T      build and trace threads (default 0: all)
#   --out DIR        output folder (default out/scaling); each scene's bench
#                    output goes to DIR/runs/NAME/
# Relative paths are taken from the directory the script is started in.
# Trace ns/ray is 1000 / (Mrays/s): wall-clock time per ray with all the
# threads tracing, not per-thread latency. Never put naive in --accels:
# it tests every triangle for every ray.
set -euo pipefail

die() { echo "scaling: $*" >&2; exit 1; }

cli="${RTACCEL_CLI:-build/tools/rtaccel/rtaccel}"
accels="bvh-sah,bvh8,embree"
scenes=""
mesh="cache/meshes/bunny00.off"
levels="0,2,3"
rays="primary,diffuse,shadow"
width=256
height=256
repeat=3
threads=0
out="out/scaling"
extra=()

while (( $# > 0 )); do
  case "$1" in
    --rtaccel) cli="${2:?--rtaccel needs a value}"; shift 2 ;;
    --accels) accels="${2:?--accels needs a value}"; shift 2 ;;
    --scenes) scenes="${2:?--scenes needs a value}"; shift 2 ;;
    --mesh) mesh="${2:?--mesh needs a value}"; shift 2 ;;
    --levels) levels="${2:?--levels needs a value}"; shift 2 ;;
    --rays) rays="${2:?--rays needs a value}"; shift 2 ;;
    --width) width="${2:?--width needs a value}"; shift 2 ;;
    --height) height="${2:?--height needs a value}"; shift 2 ;;
    --repeat) repeat="${2:?--repeat needs a value}"; shift 2 ;;
    --threads) threads="${2:?--threads needs a value}"; shift 2 ;;
    --out) out="${2:?--out needs a value}"; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done

[[ -x "$cli" ]] || die "$cli not found or not executable; build it (make build) or pass --rtaccel PATH"
case ",$accels," in *,naive,*) die "naive is not for scaling runs (it tests every triangle per ray)" ;; esac

if [[ -n "$scenes" ]]; then
  IFS=',' read -r -a scene_list <<<"$scenes"
else
  [[ -s "$mesh" ]] || die "$mesh not found; run 'make meshes' (scripts/fetch-meshes.sh), pass --mesh FILE, or --scenes"
  scene_list=(uniform:100000 uniform:1000000 uniform:4000000)
  IFS=',' read -r -a level_list <<<"$levels"
  for level in "${level_list[@]}"; do scene_list+=("subdivided:$level:$mesh"); done
fi
(( ${#scene_list[@]} > 0 )) || die "no scenes"

# bench.json is read with python3, else jq; SCALING_READER=jq forces jq.
if [[ -n "${SCALING_READER:-}" ]]; then
  reader="$SCALING_READER"
  [[ "$reader" == python3 || "$reader" == jq ]] || die "SCALING_READER must be python3 or jq"
  command -v "$reader" >/dev/null 2>&1 || die "$reader not found"
elif command -v python3 >/dev/null 2>&1; then
  reader=python3
elif command -v jq >/dev/null 2>&1; then
  reader=jq
else
  die "needs python3 or jq to read bench.json"
fi

# One tab-separated line per accelerator of a bench.json: spec, triangles,
# accel, build ms, MB (- where unknown), then ns/ray for each ray kind.
read_rows() {
  local json="$1"
  if [[ "$reader" == python3 ]]; then
    python3 - "$json" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
kinds = doc["config"]["ray_kinds"]
for scene in doc["scenes"]:
    for r in scene["results"]:
        accel = r["accel"] + (" (" + r["device_config"] + ")" if r.get("device_config") else "")
        total = (r.get("stats") or {}).get("total_bytes")
        row = [scene["spec"], str(scene["triangles"]), accel, "%.6f" % r["build_ms"],
               "-" if total is None else "%.6f" % (total / 1e6)]
        for kind in kinds:
            m = ((r.get("rays") or {}).get(kind) or {}).get("mrays_per_s")
            row.append("-" if not m else "%.6f" % (1e3 / m))
        print("\t".join(row))
PY
  else
    jq -r '.config.ray_kinds as $kinds | .scenes[] as $s | $s.results[] |
      [$s.spec, ($s.triangles | tostring),
       (.accel + (if .device_config then " (" + .device_config + ")" else "" end)),
       (.build_ms | tostring),
       (if .stats.total_bytes then (.stats.total_bytes / 1e6 | tostring) else "-" end)] +
      [ . as $r | $kinds[] | ($r.rays[.].mrays_per_s // null) |
        if . == null or . == 0 then "-" else (1e3 / . | tostring) end ] | @tsv' "$json"
  fi
}

mkdir -p "$out/runs"
rows="$out/rows.tsv"
: >"$rows"
start=$SECONDS
for i in "${!scene_list[@]}"; do
  scene="${scene_list[$i]}"
  name="${scene//[^A-Za-z0-9._]/-}"
  dir="$out/runs/$name"
  echo "scaling: [$((i + 1))/${#scene_list[@]}] $scene ($accels)" >&2
  scene_start=$SECONDS
  if ! "$cli" bench --scenes "$scene" --accels "$accels" --rays "$rays" --width "$width" --height "$height" \
      --repeat "$repeat" --threads "$threads" --out "$dir" ${extra[@]+"${extra[@]}"} >"$dir.txt" 2>&1; then
    cat "$dir.txt" >&2
    die "rtaccel bench failed on $scene (output above, also in $dir.txt)"
  fi
  mv "$dir.txt" "$dir/bench.txt"
  read_rows "$dir/bench.json" >>"$rows"
  echo "scaling:   done in $((SECONDS - scene_start)) s" >&2
done

# Machine and run settings for the table's heading, from the last bench.json.
last="$out/runs/${scene_list[-1]//[^A-Za-z0-9._]/-}/bench.json"
if [[ "$reader" == python3 ]]; then
  setting=$(python3 - "$last" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
machine, config = doc.get("machine", {}), doc["config"]
print("%s, %s threads; %s rays per kind (%sx%s), median of up to %s runs" % (
    machine.get("cpu_model", "unknown CPU"), config["threads"], config["rays_per_kind"],
    config["width"], config["height"], config["repeat"]))
PY
)
else
  setting=$(jq -r '"\(.machine.cpu_model // "unknown CPU"), \(.config.threads) threads; " +
    "\(.config.rays_per_kind) rays per kind (\(.config.width)x\(.config.height)), " +
    "median of up to \(.config.repeat) runs"' "$last")
fi

IFS=',' read -r -a kind_list <<<"$rays"
{
  echo "# Scaling: build time and trace time per ray"
  echo
  echo "$setting. Trace ns/ray = 1000 / (Mrays/s), wall-clock per ray with all threads tracing."
  echo "Written by scripts/scaling.sh from \`rtaccel bench\` (bench.json of each scene in runs/)."
  echo
  awk -F'\t' -v kinds="${kind_list[*]}" '
    function group(n,   s) {  # 1234567 -> 1,234,567
      s = sprintf("%d", n)
      while (s ~ /[0-9][0-9][0-9][0-9]/) sub(/[0-9][0-9][0-9]($|,)/, ",&", s)
      return s
    }
    function num(x) {
      if (x == "-") return "-"
      if (x + 0 >= 100) return sprintf("%.0f", x)
      if (x + 0 >= 10) return sprintf("%.1f", x)
      return sprintf("%.2f", x)
    }
    BEGIN {
      k = split(kinds, kind, " ")
      head = "| scene | triangles | accel | build ms | MB |"
      rule = "|---|---:|---|---:|---:|"
      for (i = 1; i <= k; ++i) { head = head " " kind[i] " ns/ray |"; rule = rule "---:|" }
      print head; print rule
    }
    {
      line = "| `" $1 "` | " group($2) " | " $3 " | " num($4) " | " num($5) " |"
      for (i = 1; i <= k; ++i) line = line " " num($(5 + i)) " |"
      print line
    }' "$rows"
} >"$out/scaling.md"

cat "$out/scaling.md"
echo "scaling: wrote $out/scaling.md in $((SECONDS - start)) s" >&2
