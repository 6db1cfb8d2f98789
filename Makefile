# Two entry points a newcomer needs: `make demo` (the main job) and `make test` (the test suite).
# Both install dependencies (scripts/setup-deps.sh, idempotent) and build first when needed.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DRSD_WERROR=ON

.PHONY: deps build test test-slow test-all demo clean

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

demo: build
	./scripts/demo.sh $(BUILD)

clean:
	rm -rf $(BUILD)
