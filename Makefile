# The README's commands. Each target installs what it needs first.
# Build folders: build/<preset> (release, debug, asan).
JOBS ?= $(shell nproc)
PRESET ?= release

.PHONY: all deps configure build demo test bench sanitize format clean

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

sanitize:
	$(MAKE) test PRESET=asan

format:
	git ls-files -z '*.h' '*.hpp' '*.cpp' '*.cc' | xargs -0 -r clang-format -i

clean:
	rm -rf build
