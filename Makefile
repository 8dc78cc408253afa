# The two set-up commands (see README): `make demo` and `make test`.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build test demo bench clean pcl-bench config-files test-asan fuzz fuzz-ci soak soak-short

all: build

deps:
	@scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > /dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

demo: build
	@scripts/demo.sh $(BUILD_DIR)/tidewatch out/demo

bench: build
	@for b in $(BUILD_DIR)/bench_*; do echo "== $$b"; $$b --benchmark_min_time=0.2; done

# Long runs with resident memory sampled (scripts/soak.py): growth after warm-up must stay under 1 MB.
soak: build
	/usr/bin/python3 scripts/soak.py --cli $(BUILD_DIR)/tidewatch $(SOAK_ARGS)

# CI's version, under a minute: 1,000 + 30 frames, the first quarter warm-up, sampled twice a second.
soak-short: build
	/usr/bin/python3 scripts/soak.py --cli $(BUILD_DIR)/tidewatch --avoid-frames 1000 --detect-frames 30 \
	  --warmup-frac 0.25 --interval-s 0.5 $(SOAK_ARGS)

# The surface detector against PCL; a separate build tree, so the default one never needs PCL.
pcl-bench:
	@scripts/install-deps.sh --with-pcl
	@cmake -S . -B $(BUILD_DIR)-pcl -DCMAKE_BUILD_TYPE=Release -DTIDEWATCH_WITH_PCL=ON > /dev/null
	@cmake --build $(BUILD_DIR)-pcl -j $(JOBS) --target bench_surface_pcl
	$(BUILD_DIR)-pcl/bench_surface_pcl --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

# config/NAME.yaml and docs/config/NAME.md are generated from the config structs' describe(); a test
# fails when a committed file differs from what this writes. config/track.yaml includes the files of its
# parts (`surface: !include surface.yaml`, ...).
config-files: build
	@mkdir -p docs/config
	@for name in $$($(BUILD_DIR)/tidewatch config --list); do \
	  $(BUILD_DIR)/tidewatch config --dump $$name --composed > config/$$name.yaml; \
	  $(BUILD_DIR)/tidewatch config --markdown $$name > docs/config/$$name.md; \
	done

# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer, in its own tree (no benchmarks), one
# process per test binary, without the long statistical sweeps (scripts/test-asan.sh says which and why).
# -g1: line tables are all a sanitizer report needs, and the tree builds faster than with -g.
# Third-party leaks that are not ours are listed, with reasons, in scripts/lsan.supp. GCC 12 reports
# -Wmaybe-uninitialized inside libstdc++'s <regex> when it instruments the code (a false positive of the
# sanitizer build only), so TIDEWATCH_SANITIZED keeps that one warning from being an error.
ASAN_FLAGS = -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all -O1 -g1
test-asan: deps
	@cmake -S . -B $(BUILD_DIR)-asan -DCMAKE_BUILD_TYPE= -DTIDEWATCH_BUILD_BENCH=OFF -DTIDEWATCH_SANITIZED=ON \
	  -DCMAKE_CXX_FLAGS="$(ASAN_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > /dev/null
	@cmake --build $(BUILD_DIR)-asan -j $(JOBS)
	ASAN_BUILD_DIR=$(BUILD_DIR)-asan JOBS=$(JOBS) scripts/test-asan.sh

# libFuzzer targets of fuzz/ (clang-14, own tree build-fuzz/): each runs FUZZ_SECONDS from its seed corpus;
# fails on a crash, leak, timeout or oversized allocation. fuzz-ci: 20 s each, two at a time.
FUZZ_SECONDS ?= 60
fuzz:
	@scripts/install-deps.sh --with-fuzz
	FUZZ_SECONDS=$(FUZZ_SECONDS) JOBS=$(JOBS) scripts/fuzz.sh

fuzz-ci:
	@scripts/install-deps.sh --with-fuzz
	FUZZ_SECONDS=20 FUZZ_PARALLEL=2 JOBS=$(JOBS) scripts/fuzz.sh

clean:
	rm -rf $(BUILD_DIR) $(BUILD_DIR)-pcl $(BUILD_DIR)-asan build-fuzz
