# Two entry points a newcomer needs: `make demo` (the main job) and `make test` (the test suite).
# Both install dependencies (scripts/setup-deps.sh, idempotent) and build first when needed.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DRSD_WERROR=ON
ASAN_OPTIONS ?= detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0

.PHONY: deps build test test-slow test-all asan-build test-asan test-asan-all fuzz demo clean

deps:
	./scripts/setup-deps.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# Default suite: every test labelled `fast` (a few minutes on 2 cores).
test: build
	cd $(BUILD) && ctest -L fast -j $(JOBS) --output-on-failure

# Long statistical and end-to-end tests, on demand.
test-slow: build
	cd $(BUILD) && ctest -L slow -j $(JOBS) --output-on-failure

test-all: build
	cd $(BUILD) && ctest -j $(JOBS) --output-on-failure

# The fast suite built with AddressSanitizer + UndefinedBehaviorSanitizer (issue #17). Its own build
# folder, so it never disturbs the optimised one. ASAN_OPTIONS make every finding fatal.
# -Og -g1 (line tables only): reports still name file and line. The instrumented build was the
# longest part of CI (≈ 26 min on 2 Zen 3 cores at -O1): -Og compiles in 63 % of -O1's CPU time
# (agents/offline/offline_trainer.cc: 41.5 s against 66.1 s user), -O1 in half of -O2 -g's.
# test-asan leaves out the tests labelled `long` (tests/CMakeLists.txt); test-asan-all runs them too.
ASAN_BUILD ?= build-asan
ASAN_CXX_FLAGS ?= -Og -g1 -DNDEBUG
ASAN_TESTS ?= -L fast -LE long
asan-build: deps
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$(ASAN_CXX_FLAGS)" \
	  -DRSD_SANITIZE=ON -DRSD_BUILD_BENCH=OFF
	cmake --build $(ASAN_BUILD) -j $(JOBS)

test-asan: asan-build
	cd $(ASAN_BUILD) && ASAN_OPTIONS=$(ASAN_OPTIONS) UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/lsan.supp \
	  ctest $(ASAN_TESTS) -j $(JOBS) --output-on-failure

test-asan-all:
	$(MAKE) test-asan ASAN_TESTS="-L fast"

# libFuzzer on every reader of outside input (clang; FUZZ_SECONDS per harness, default 600).
fuzz:
	./scripts/fuzz.sh

demo: build
	./scripts/demo.sh $(BUILD)

clean:
	rm -rf $(BUILD)
