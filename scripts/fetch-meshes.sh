#!/usr/bin/env bash
# Fetches the benchmark meshes from Debian's libcgal-demo package (CGAL's
# demo and example data, LGPL/GPL data files shipped by Debian):
#   bunny00.off (75,408 triangles), armadillo.off (52,000),
#   refined_elephant.off (88,928).
# The package holds usr/share/doc/libcgal-dev/{data,demo,examples}.tar.gz;
# the meshes are data/meshes/*.off inside data.tar.gz.
#
#   scripts/fetch-meshes.sh [DIR]      (default: $RTACCEL_MESH_DIR or ./cache/meshes)
#
# Idempotent: does nothing when the meshes are already there. Never fails:
# without network or apt it says so and exits 0, so `make demo` goes on.
set -uo pipefail

meshes=(bunny00.off armadillo.off refined_elephant.off)
dir="${1:-${RTACCEL_MESH_DIR:-./cache/meshes}}"
package=libcgal-demo

say() { echo "fetch-meshes: $*"; }
give_up() { say "$* -- skipping the mesh download (not an error)"; exit 0; }

# Prints "N triangles" from an OFF header (counts may follow "OFF" on its line).
off_faces() {
  awk '
    { sub(/#.*/, "") }
    NF == 0 { next }
    !seen_magic { seen_magic = 1; if ($1 ~ /OFF$/) { $1 = ""; $0 = $0; if (NF == 0) next } }
    { print $2; exit }
  ' "$1"
}

report() {
  local m found=0
  for m in "${meshes[@]}"; do
    if [[ -s "$dir/$m" ]]; then
      say "$dir/$m ($(off_faces "$dir/$m") faces)"
      found=1
    else
      say "$m: not in $package"
    fi
  done
  (( found )) && say "meshes are in $(cd "$dir" && pwd)"
}

mkdir -p "$dir" || give_up "cannot create $dir"

have_all=1
for m in "${meshes[@]}"; do [[ -s "$dir/$m" ]] || have_all=0; done
if (( have_all )) || [[ -e "$dir/.fetched" ]]; then
  report
  exit 0
fi

command -v apt-get >/dev/null 2>&1 || give_up "apt-get not found"
command -v dpkg-deb >/dev/null 2>&1 || give_up "dpkg-deb not found"

work="$(mktemp -d "$dir/.fetch.XXXXXX")" || give_up "cannot create a work folder in $dir"
trap 'rm -rf "$work"' EXIT
log="$work/apt.log"

download() {
  # -o APT::Sandbox::User=root: the work folder is not readable by _apt.
  local sandbox=()
  [[ "$(id -u)" == 0 ]] && sandbox=(-o APT::Sandbox::User=root)
  (cd "$work" && apt-get -q -o Acquire::Retries=0 -o Acquire::http::Timeout=20 "${sandbox[@]}" download "$package") >>"$log" 2>&1
}

say "downloading $package with apt-get ..."
if ! download; then
  # A fresh machine may have no package lists yet: update them once, if allowed.
  sudo_cmd=()
  [[ "$(id -u)" != 0 ]] && sudo_cmd=(sudo -n)
  if "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -q -o Acquire::Retries=0 -o Acquire::http::Timeout=20 update >>"$log" 2>&1 && download; then
    :
  else
    sed 's/^/  /' "$log" | tail -5
    give_up "apt-get download $package failed (no network?)"
  fi
fi

deb="$(ls "$work"/*.deb 2>/dev/null | head -1)"
[[ -n "$deb" ]] || give_up "apt-get download left no .deb"
mkdir -p "$work/pkg"
dpkg-deb -x "$deb" "$work/pkg" || give_up "cannot unpack $deb"

# Look for each mesh in every tarball the package ships.
found_any=0
while IFS= read -r -d '' archive; do
  members="$(tar -tzf "$archive" 2>/dev/null)" || continue
  for m in "${meshes[@]}"; do
    [[ -s "$dir/$m" ]] && continue
    member="$(grep -E "(^|/)${m//./\\.}\$" <<<"$members" | head -1)"
    [[ -n "$member" ]] || continue
    if tar -xzf "$archive" -O -- "$member" >"$work/$m" && [[ -s "$work/$m" ]]; then
      mv -f "$work/$m" "$dir/$m"
      found_any=1
    fi
  done
done < <(find "$work/pkg" -name '*.tar.gz' -print0)

(( found_any )) || give_up "none of ${meshes[*]} found in $package"
# Remember that this package was searched, so that a mesh it lacks is not
# downloaded for again and again.
dpkg-deb -f "$deb" Version >"$dir/.fetched" 2>/dev/null || : >"$dir/.fetched"
report
exit 0
