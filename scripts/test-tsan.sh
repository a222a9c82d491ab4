#!/usr/bin/env bash
# The concurrent-tracing tests under ThreadSanitizer (`make test-tsan`).
#
#   JOBS=2 scripts/test-tsan.sh          (build dir: $TSAN_BUILD_DIR or build-tsan)
#
# Builds only tests/rtaccel_concurrency_tests (and the libraries it links) with
# -fsanitize=thread and runs it; any report fails the run (halt_on_error=1).
#
# What runs: every test whose tracing and building happen on std::threads
# (inline single-ray queries; the Accelerator interface with threads = 1,
# which traces on the calling thread; a second structure built with
# threads = 1 while four threads trace the first). What does not: the tests
# named *Tbb*, whose batches run on oneTBB worker threads. Debian's libtbb is
# not built with TSan, so TSan cannot see how TBB hands a task to a worker
# and the results back; it reports every write a task makes to the caller's
# hit array as a race (measured: 313 reports in those 8 tests, all of that
# kind). Suppressing them would need a pattern matching any stack through
# libtbb, which would hide real races in our task bodies as well, so those
# tests are left to the ordinary and ASan suites instead.
#
# tests/tsan.supp names only oneTBB's own code (reports whose innermost frame
# is in TBB); the script prints how many reports it matched.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TSAN_BUILD_DIR:-$root/build-tsan}"
jobs="${JOBS:-2}"
cmake="${CMAKE:-cmake}"
suppressions="$root/tests/tsan.supp"

# -O1 keeps TSan's slowdown modest; no -DNDEBUG, so assertions stay on.
"$cmake" -S "$root" -B "$build" -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" \
  "-DCMAKE_CXX_FLAGS=-fsanitize=thread -fno-omit-frame-pointer" \
  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread" \
  "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=thread" \
  -DRTACCEL_BUILD_TOOLS=ON -DRTACCEL_BUILD_TESTS=ON \
  -DRTACCEL_SANITIZE=OFF -DRTACCEL_BUILD_EMBREE_COMPAT=OFF -DRTACCEL_PYTHON=OFF
"$cmake" --build "$build" -j "$jobs" --target rtaccel_concurrency_tests

log="$build/tsan-report.txt"
# halt_on_error: the first unsuppressed report fails the run.
# print_suppressions: the count of suppressed reports goes to the log.
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:history_size=4:suppressions=$suppressions:print_suppressions=1"
status=0
"$build/tests/rtaccel_concurrency_tests" --gtest_brief=1 "--gtest_filter=-*Tbb*" 2>&1 | tee "$log" || status=$?
if [[ $status -ne 0 ]]; then
  echo "test-tsan: FAILED (exit $status); full output in $log" >&2
  exit "$status"
fi
if grep -q 'WARNING: ThreadSanitizer' "$log"; then
  echo "test-tsan: FAILED: ThreadSanitizer reported a problem (see $log)" >&2
  exit 1
fi
# TSan prints "ThreadSanitizer: Matched N suppressions (pid=...)" and one
# line per suppression ("  N race:libtbb.so") when any matched.
suppressed=$(awk '/^ *[0-9]+ [a-z_]+:/ { n += $1 } END { print n + 0 }' "$log")
tests=$(sed -n 's/^\[==========\] \([0-9]*\) tests.*/\1/p' "$log")
echo "test-tsan: passed: ${tests:-?} tests clean under ThreadSanitizer; reports suppressed as oneTBB-internal: $suppressed (tests/tsan.supp)"
