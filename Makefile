# The README's commands. Each target installs what it needs first.
# Build folders: build/<preset> (release, debug, asan).
JOBS ?= $(shell nproc)
PRESET ?= release

.PHONY: all deps configure build demo test bench bench-instructions sanitize fuzz soak format clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	cmake --preset $(PRESET) >/dev/null

build: configure
	cmake --build --preset $(PRESET) -j $(JOBS)

demo: build
	@bash scripts/run-demo.sh build/$(PRESET)

test: build
	ctest --preset $(PRESET) -j $(JOBS)

bench: build
	@bash scripts/run-bench.sh build/$(PRESET)

# Instructions and rays per spider-step, in all and per stage (callgrind over tarsus-bench).
bench-instructions: build
	@bash scripts/bench-instructions.sh --build build/$(PRESET) $(if $(JSON),--json $(JSON))

sanitize:
	$(MAKE) test PRESET=asan

# libFuzzer (clang): every target for FUZZ_SECONDS (default 60) on its seed corpus.
fuzz: deps
	@FUZZ_SEED=$(FUZZ_SEED) bash scripts/fuzz.sh $(or $(FUZZ_SECONDS),60)

# tarsus-sim on the playground with moving obstacles: no NaN, nobody lost, flat memory.
soak: build
	@bash scripts/soak.sh --sim build/$(PRESET)/bin/tarsus-sim --creatures 500 --seconds 60 --no-trace

format:
	git ls-files -z '*.h' '*.hpp' '*.cpp' '*.cc' | xargs -0 -r clang-format -i

clean:
	rm -rf build
