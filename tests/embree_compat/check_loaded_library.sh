#!/usr/bin/env bash
# The process under test really runs on OUR libembree3.so.3, not the system's.
#
#   check_loaded_library.sh LIBDIR WORKDIR
#
# Every compat run already checks this from the dynamic linker's trace
# (LD_DEBUG=libs names each library it initialises); this test shows the check
# itself works: embree_verify and a tutorial on LIBDIR load LIBDIR's file, and
# the same programs run without LD_LIBRARY_PATH load the system's, which the
# check must reject as "not ours".
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/compat_lib.sh"

[[ $# -eq 2 ]] || compat_die "usage: check_loaded_library.sh LIBDIR WORKDIR"
lib="$(realpath "$1")" work="$2"
mkdir -p "$work"
ours="$(compat_expected_embree "$lib")"
system="$(compat_expected_embree system)"
[[ "$ours" != "$system" ]] || compat_die "LIBDIR's library is the system's ($system)"

status=0
for program in "embree_verify --run ${COMPAT_ISA}\\.get_user_data" minimal; do
  read -r -a cmd <<< "$program"
  compat_run_on "$lib" "$work/ours" "${cmd[@]}" > "$work/ours.out" 2>&1 || true
  if ! compat_check_loaded "$lib" "$work/ours"; then
    echo "FAIL: ${cmd[0]} with LD_LIBRARY_PATH=$lib did not run on $ours"; status=1
  fi
  compat_run_on system "$work/system" "${cmd[@]}" > "$work/system.out" 2>&1 || true
  if ! compat_check_loaded system "$work/system"; then
    echo "FAIL: ${cmd[0]} without LD_LIBRARY_PATH did not run on $system"; status=1
  fi
  # The negative control: a system run must not pass for ours.
  if compat_check_loaded "$lib" "$work/system" > /dev/null; then
    echo "FAIL: the check accepted a run on $system as one on ours"; status=1
  else
    echo "${cmd[0]}: a run on the system library is told apart from one on ours"
  fi
done
exit $status
