#!/usr/bin/env bash
# Installs the Debian packages rtaccel needs to build, test and benchmark,
# but only those that are missing. Quiet and quick when nothing is missing.
#
#   scripts/install-deps.sh            required + optional packages
#   RTACCEL_SKIP_OPTIONAL=1 scripts/install-deps.sh   required only
#
# Optional packages (clang and its runtime, for the fuzz targets; Embree's
# embree_verify and tutorials, for the compat library's checks; Open3D, the
# Python tests' oracle for distances; chromium, whose headless screenshot
# checks report.html) never make the script fail: a failure to install them
# is reported and ignored.
set -euo pipefail

required=(
  cmake ninja-build g++
  libassimp-dev libtbb-dev libcli11-dev nlohmann-json3-dev libstb-dev
  libgtest-dev libbenchmark-dev libembree-dev
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest
)
optional=(clang libclang-rt-14-dev embree-tools python3-open3d chromium)

is_installed() {
  [[ "$(dpkg-query -W -f='${db:Status-Status}' "$1" 2>/dev/null)" == installed ]]
}

missing_of() {
  local p
  for p in "$@"; do
    is_installed "$p" || printf '%s\n' "$p"
  done
}

mapfile -t missing_required < <(missing_of "${required[@]}")
missing_optional=()
if [[ "${RTACCEL_SKIP_OPTIONAL:-0}" != 1 ]]; then
  mapfile -t missing_optional < <(missing_of "${optional[@]}")
fi

if (( ${#missing_required[@]} == 0 && ${#missing_optional[@]} == 0 )); then
  exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
  echo "install-deps: apt-get not found; install these by hand: ${missing_required[*]} ${missing_optional[*]}" >&2
  if (( ${#missing_required[@]} > 0 )); then exit 1; fi
  exit 0
fi

sudo_cmd=()
if [[ "$(id -u)" != 0 ]]; then
  sudo_cmd=(sudo)
fi
apt_get() {
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -y -q \
    -o Dpkg::Use-Pty=0 --no-install-recommends "$@"
}

echo "install-deps: missing: ${missing_required[*]} ${missing_optional[*]}"
"${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q -o Dpkg::Use-Pty=0 >/dev/null

if (( ${#missing_required[@]} > 0 )); then
  apt_get install "${missing_required[@]}"
fi
if (( ${#missing_optional[@]} > 0 )); then
  apt_get install "${missing_optional[@]}" ||
    echo "install-deps: optional packages not installed (${missing_optional[*]}); fuzzing or the Embree compat checks will be unavailable" >&2
fi
