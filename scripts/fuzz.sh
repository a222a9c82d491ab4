#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, docs/fuzzing.md) with clang in
# build-fuzz/ and runs each for FUZZ_SECONDS on a fresh copy of its committed
# seed corpus. Fails if any target crashes, leaks, times out or runs out of
# memory, and prints the path of the input that did it.
#
#   FUZZ_SECONDS=30 bash scripts/fuzz.sh        (make fuzz; .ci/run)
#
# Variables: FUZZ_SECONDS (60), JOBS (build parallelism, 2), FUZZ_BUILD_DIR
# (build-fuzz), FUZZ_TARGETS (space-separated subset), FUZZ_KEEP_CORPUS=1
# (keep growing build-fuzz/corpus/ across runs instead of starting from the
# seeds).
set -euo pipefail

cd "$(dirname "$0")/.."
FUZZ_SECONDS=${FUZZ_SECONDS:-60}
JOBS=${JOBS:-2}
BUILD_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
ALL_TARGETS="fuzz_rays_reader fuzz_hits_reader fuzz_mesh_import_obj fuzz_mesh_import_ply fuzz_mesh_import_off
             fuzz_build_trace fuzz_scene_build fuzz_structure_load"
TARGETS=${FUZZ_TARGETS:-$ALL_TARGETS}
start=$(date +%s)

fail() {
  echo "fuzz.sh: $*" >&2
  exit 1
}

[[ "$FUZZ_SECONDS" =~ ^[1-9][0-9]*$ ]] || fail "FUZZ_SECONDS must be a positive number of seconds, got '$FUZZ_SECONDS'"
command -v clang >/dev/null && command -v clang++ >/dev/null ||
  fail "clang and clang++ are needed for libFuzzer (Debian: apt-get install clang libclang-rt-14-dev, or bash scripts/install-deps.sh)"
runtime=$(clang++ -print-file-name=libclang_rt.fuzzer-x86_64.a 2>/dev/null || true)
if [[ "$(uname -m)" == x86_64 && ! -f "$runtime" ]]; then
  fail "clang's libFuzzer runtime (libclang_rt.fuzzer-x86_64.a) is missing (Debian: apt-get install libclang-rt-14-dev)"
fi

# A build folder configured with another compiler cannot be switched to clang.
if [[ -f "$BUILD_DIR/CMakeCache.txt" ]] && ! grep -q '^CMAKE_CXX_COMPILER:.*clang++' "$BUILD_DIR/CMakeCache.txt"; then
  echo "fuzz.sh: $BUILD_DIR was configured with another compiler; starting it afresh"
  rm -rf "$BUILD_DIR"
fi
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)

# -O1 without -DNDEBUG: assertions stay on, the sanitizers stay quick.
CC=clang CXX=clang++ cmake -S . -B "$BUILD_DIR" "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" \
  -DRTACCEL_FUZZ=ON -DRTACCEL_BUILD_TESTS=OFF -DRTACCEL_BUILD_EMBREE_COMPAT=OFF >"$BUILD_DIR.configure.log" 2>&1 ||
  { cat "$BUILD_DIR.configure.log" >&2; fail "configuring $BUILD_DIR failed"; }
rm -f "$BUILD_DIR.configure.log"
# shellcheck disable=SC2086
cmake --build "$BUILD_DIR" -j "$JOBS" --target $TARGETS || fail "building the fuzz targets failed"
built=$(date +%s)

max_len() {
  case "$1" in
    fuzz_build_trace | fuzz_scene_build | fuzz_structure_load) echo 8192 ;;
    *) echo 4096 ;;
  esac
}

stat_of() {  # stat_of NAME LOG: libFuzzer's final `stat::NAME: VALUE`
  sed -n "s/^stat::$1: *\([0-9]*\).*/\1/p" "$2" | tail -n 1
}

summary="$BUILD_DIR/fuzz-summary.txt"
: >"$summary"
mkdir -p "$BUILD_DIR/corpus" "$BUILD_DIR/artifacts" "$BUILD_DIR/logs"
failures=0
for target in $TARGETS; do
  seeds="fuzz/corpus/$target"
  corpus="$BUILD_DIR/corpus/$target"
  artifacts="$BUILD_DIR/artifacts/$target"
  log="$BUILD_DIR/logs/$target.log"
  [[ -d "$seeds" ]] || fail "no seed corpus $seeds"
  if [[ "${FUZZ_KEEP_CORPUS:-0}" != 1 || ! -d "$corpus" ]]; then
    rm -rf "$corpus"
    cp -r "$seeds" "$corpus"
  fi
  rm -rf "$artifacts" && mkdir -p "$artifacts"
  seed_count=$(find "$corpus" -type f | wc -l)
  options=(-max_total_time="$FUZZ_SECONDS" -print_final_stats=1 -rss_limit_mb=2048 -timeout=10
           -max_len="$(max_len "$target")" -artifact_prefix="$artifacts/")
  dict="fuzz/dict/${target#fuzz_}.dict"
  [[ "$target" == fuzz_mesh_import_* ]] && dict="fuzz/dict/${target#fuzz_mesh_import_}.dict"
  [[ -f "$dict" ]] && options+=(-dict="$dict")

  echo "== $target: ${FUZZ_SECONDS} s from $seed_count seeds (log: $log)"
  status=0
  "$BUILD_DIR/fuzz/$target" "${options[@]}" "$corpus" >"$log" 2>&1 || status=$?
  runs=$(stat_of number_of_executed_units "$log")
  rate=$(stat_of average_exec_per_sec "$log")
  rss=$(stat_of peak_rss_mb "$log")
  corpus_count=$(find "$corpus" -type f | wc -l)
  line="$target: ${runs:-?} executions, ${rate:-?} exec/s, ${FUZZ_SECONDS} s, peak RSS ${rss:-?} MB, corpus $seed_count -> $corpus_count"
  if [[ $status -ne 0 ]]; then
    failures=$((failures + 1))
    finding=$(grep -m1 -E '^==[0-9]+==ERROR|^SUMMARY|runtime error|^fuzz_build_trace:|^fuzz_scene_build:|oracle:|harness:|bad mesh|IoError message' "$log" || true)
    crash=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -n 1)
    line="$line: FAILED (exit $status) ${finding:-see $log}; input: ${crash:-none written}"
    tail -n 40 "$log" >&2
  else
    line="$line: ok"
  fi
  echo "$line" | tee -a "$summary"
done

end=$(date +%s)
echo "fuzz.sh: build $((built - start)) s, total $((end - start)) s; summary in $summary"
if [[ $failures -ne 0 ]]; then
  echo "fuzz.sh: $failures target(s) failed; reproduce with: $BUILD_DIR/fuzz/<target> <input> (docs/fuzzing.md)" >&2
  exit 1
fi
