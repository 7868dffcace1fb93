# Thin wrapper over the CMake presets (CMakePresets.json).
#   make test   install deps, configure, build (Release), run ctest
#   make run    install deps, build, run the quick tuning campaign (it prints the comparison)
#   make bench  build with FLCTUNE_BENCH and run the benchmarks
#   make test-sanitize  the whole suite again under ASan + UBSan (clang 14) in build-sanitize/;
#               .ci/run runs it after `make test` (experiments/benchmarks/RESULTS.md, "## sanitizers")
.PHONY: all deps build test test-sanitize run bench clean

all: build

deps:
	@scripts/install-deps

build: deps
	cmake --preset release
	cmake --build --preset release

test: build
	ctest --preset release

test-sanitize: deps
	@scripts/install-deps --sanitize
	cmake --preset sanitize
	cmake --build --preset sanitize
	ctest --preset sanitize

run: build
	build/bin/flctune tune configs/campaigns/quick.toml --out runs/quick --force

bench:
	@scripts/install-deps --bench
	cmake --preset release -DFLCTUNE_BENCH=ON
	cmake --build --preset release
	build/bin/flctune-bench
	build/bin/flctune-bench optimizers
	build/bin/flctune-bench rollout

clean:
	rm -rf build build-debug build-sanitize
