# rtaccel developer entry points. Everything goes through CMake; this file only
# strings the steps together.
#
#   make demo            deps, Release build of the CLI, meshes, then `rtaccel bench` (out/bench/)
#   make demo-trace      the CLI's trace JSON lines for every accelerator (scripts/demo.sh)
#   make build           deps, Release build in build/
#   make test            make build and meshes, then the whole ctest suite
#   make test-sanitize   the suite again under ASan + UBSan, in build-asan/
#   make test-tsan       the concurrent-tracing tests under ThreadSanitizer, in build-tsan/
#   make fuzz            each libFuzzer target for FUZZ_SECONDS (clang), in build-fuzz/
#   make install PREFIX=/opt/rtaccel
#   make clean           remove the build folders and out/ (distclean: cache/ too)
#
# Variables: BUILD_DIR, ASAN_BUILD_DIR, JOBS, PREFIX, CMAKE_ARGS, OUT_DIR, MESH_DIR,
# FUZZ_SECONDS.

BUILD_DIR      ?= build
ASAN_BUILD_DIR ?= build-asan
JOBS           ?= 2
PREFIX         ?= /usr/local
OUT_DIR        ?= out
MESH_DIR       ?= cache/meshes
CMAKE          ?= cmake
CTEST          ?= ctest
GENERATOR      ?= Ninja
CMAKE_ARGS     ?=
FUZZ_SECONDS   ?= 60

# The sanitizer build: RelWithDebInfo at -O1 without -DNDEBUG, so it is quick
# enough for the whole suite and still checks assertions.
ASAN_CMAKE_ARGS = -DCMAKE_BUILD_TYPE=RelWithDebInfo \
                  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" \
                  -DRTACCEL_SANITIZE=ON
# Any finding fails the test that made it.
SANITIZER_ENV = ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:print_stacktrace=1 \
                UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1

CTEST_ARGS = --output-on-failure --no-tests=error -j$(JOBS)

.PHONY: all deps configure build test configure-sanitize build-sanitize test-sanitize \
        meshes demo demo-trace build-cli install clean distclean help \
        test-tsan fuzz

all: build

help:
	@sed -n '3,15s/^# \{0,1\}//p' Makefile

deps:
	@bash scripts/install-deps.sh

configure: deps
	$(CMAKE) -S . -B $(BUILD_DIR) -G $(GENERATOR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS)

build: configure
	$(CMAKE) --build $(BUILD_DIR) -j $(JOBS)

# meshes first: the leak test traces the fetched real closed meshes (it skips
# them, by name, where the download failed).
test: build meshes
	$(CTEST) --test-dir $(BUILD_DIR) $(CTEST_ARGS)

configure-sanitize: deps
	$(CMAKE) -S . -B $(ASAN_BUILD_DIR) -G $(GENERATOR) $(ASAN_CMAKE_ARGS) $(CMAKE_ARGS)

build-sanitize: configure-sanitize
	$(CMAKE) --build $(ASAN_BUILD_DIR) -j $(JOBS)

test-sanitize: build-sanitize meshes
	$(SANITIZER_ENV) $(CTEST) --test-dir $(ASAN_BUILD_DIR) $(CTEST_ARGS)

test-tsan: deps
	JOBS=$(JOBS) bash scripts/test-tsan.sh

fuzz: deps
	JOBS=$(JOBS) FUZZ_SECONDS=$(FUZZ_SECONDS) bash scripts/fuzz.sh

# Never fails: without network the demo runs on generated scenes only.
meshes:
	-@bash scripts/fetch-meshes.sh $(MESH_DIR)

# The main job needs only the command-line tool, not the test suite.
build-cli: configure
	$(CMAKE) --build $(BUILD_DIR) -j $(JOBS) --target rtaccel_cli

demo: build-cli meshes
	$(BUILD_DIR)/tools/rtaccel/rtaccel bench --mesh-dir $(MESH_DIR) --out $(OUT_DIR)/bench

demo-trace: build-cli meshes
	RTACCEL_CLI=$(BUILD_DIR)/tools/rtaccel/rtaccel OUT_DIR=$(OUT_DIR) MESH_DIR=$(MESH_DIR) \
	  bash scripts/demo.sh

install: build
	$(CMAKE) --install $(BUILD_DIR) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD_DIR) $(ASAN_BUILD_DIR) build-tsan build-fuzz $(OUT_DIR)

distclean: clean
	rm -rf cache
