# Thin wrapper over CMake presets (as PX4's Makefile is). Every target installs what is missing first.
#   make demo   build and run the main job on its embedded default (the simulator board)
#   make test   build and run the whole test suite (release, then ASan + UBSan)
#   make bench  benchmarks, with the PCL and OpenCV side-by-sides (installs libpcl-dev)
#   make fuzz   the libFuzzer targets, FUZZ_SECONDS (60) each, from the seed corpus
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
RELEASE := build/host-release
DEBUG := build/host-debug
DEMO_BUILD := build/demo
DEMO_DIR := $(DEMO_BUILD)/out

.PHONY: all deps deps-bench build build-debug demo test test-release test-debug bench fuzz gpu-test cross-deps cross-sysroot cross-build cross-test clean

all: build

deps:
	@toolchains/install-deps.sh

deps-bench:
	@toolchains/install-deps.sh --bench

build: deps
	cmake --preset host-release
	cmake --build --preset host-release -j $(JOBS)

build-debug: deps
	cmake --preset host-debug
	cmake --build --preset host-debug -j $(JOBS)

# The embedded default: the simulator board, closed loop, on the default scenario (docs/simulator.md):
# start to goal around obstacles, an obstacle appears mid-run, the robot is pushed off its path once.
# Installs only the build packages (no test, HIL or benchmark ones) and builds only the binary.
demo:
	@toolchains/install-deps.sh --demo
	cmake --preset demo
	cmake --build --preset demo --target stereonav -j $(JOBS)
	@mkdir -p $(DEMO_DIR)
	$(DEMO_BUILD)/app/stereonav run --board sim --scenario default --out $(DEMO_DIR)

test-release: build
	ctest --preset host-release -j $(JOBS)

test-debug: build-debug
	ctest --preset host-debug -j $(JOBS)

test: test-release test-debug

bench: deps-bench build
	cmake --build --preset host-release --target bench_vs_pcl -j $(JOBS) || true
	cmake --build --preset host-release --target bench_vs_opencv -j $(JOBS) || true
	cmake --build --preset host-release --target bench_disparity_vs_pcl -j $(JOBS) || true
	$(RELEASE)/tests/bench/bench_core --benchmark_min_time=0.5
	$(RELEASE)/tests/bench/bench_plan --benchmark_min_time=0.5
	@if [ -x $(RELEASE)/tests/bench/bench_teb ]; then $(RELEASE)/tests/bench/bench_teb --benchmark_min_time=0.5; fi
	@if [ -x $(RELEASE)/tests/bench/bench_vs_opencv ]; then $(RELEASE)/tests/bench/bench_vs_opencv 21; \
	else echo "bench_vs_opencv not built (OpenCV not found)"; fi
	@if [ -x $(RELEASE)/tests/bench/bench_vs_pcl ]; then $(RELEASE)/tests/bench/bench_vs_pcl --repeat 21; \
	else echo "bench_vs_pcl not built (PCL not found, or its build failed: see above)"; fi
	@if [ -x $(RELEASE)/tests/bench/bench_disparity_vs_pcl ]; then $(RELEASE)/tests/bench/bench_disparity_vs_pcl --repeat 21; \
	  $(RELEASE)/tests/bench/bench_disparity_vs_pcl --repeat 21 --width 640 --height 480; \
	else echo "bench_disparity_vs_pcl not built (PCL or OpenCV not found)"; fi

clean:
	rm -rf build

# The libFuzzer targets (tests/fuzz: the map formats, PCD + LZF, the CAN decoders and drivers, the
# config/board/scenario loaders, the calibration loader, the SocketCAN frame decoding), built with
# clang, ASan and UBSan, each run FUZZ_SECONDS from the seed corpus, or with FUZZ_RUNS for that many
# inputs from seed 1 (CI: reproducible) (docs/design.md "Fuzzing").
FUZZ := build/fuzz
FUZZ_SECONDS ?= 60
FUZZ_RUNS ?=
FUZZ_TARGETS := map_formats_fuzz pcd_fuzz can_decoders_fuzz config_files_fuzz calibration_fuzz socketcan_frame_fuzz
fuzz:
	@toolchains/install-deps.sh --fuzz
	cmake --preset fuzz
	cmake --build $(FUZZ) --target $(FUZZ_TARGETS) -j $(JOBS)
	tests/fuzz/run_fuzzers.sh $(FUZZ) $(FUZZ_SECONDS) $(FUZZ_RUNS)

# The CUDA path (docs/cuda.md): builds the kernels (nvcc, sm_87 + sm_110), runs the gpu-labelled tests
# (skipped, not failed, without a GPU) and the benchmark with --compute cuda, then the CPU for comparison.
CUDA_BUILD := build/cuda
CUDA_JOBS ?= 1
gpu-test: deps
	cmake --preset host-cuda
	cmake --build $(CUDA_BUILD) --target stereonav_cuda -j $(CUDA_JOBS)
	cmake --build $(CUDA_BUILD) -j $(JOBS)
	ctest --test-dir $(CUDA_BUILD) -L gpu --output-on-failure
	ctest --test-dir $(CUDA_BUILD) -R cuda_library --output-on-failure
	$(CUDA_BUILD)/tests/bench/gpu/stereonav_gpu_bench --compute cuda --repeat 50
	$(CUDA_BUILD)/tests/bench/gpu/stereonav_gpu_bench --compute cuda --repeat 50 --pinned
	$(CUDA_BUILD)/tests/bench/gpu/stereonav_gpu_bench --compute cpu --repeat 20
	$(CUDA_BUILD)/tests/bench/gpu/stereonav_gpu_sgm_bench --repeat 20
	$(CUDA_BUILD)/tests/bench/gpu/stereonav_gpu_sgm_bench --repeat 20 --paths 8

# Cross-compiled deployment to Jetson (docs/deploy.md): arm64 sysroot from Debian's packages (cached),
# cross build, the unit tests under qemu-aarch64 (label cross), the .deb, and a deploy dry run.
CROSS := build/cross-aarch64
SYSROOT := build/sysroot-aarch64
VERSION := $(shell sed -n 's/^project.stereonav VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)
DEB := $(CROSS)/package/stereonav_$(VERSION)_arm64.deb
DEV_DEB := $(CROSS)/package/stereonav-dev_$(VERSION)_arm64.deb
cross-deps:
	@toolchains/install-cross-deps.sh
cross-sysroot: cross-deps
	@toolchains/make-sysroot.sh $(SYSROOT)
cross-build: cross-sysroot
	cmake -S . -B $(CROSS) -G Ninja -DCMAKE_BUILD_TYPE=Release -DSTEREONAV_BUILD_BENCH=OFF \
	  -DCMAKE_TOOLCHAIN_FILE=toolchains/aarch64-jetson.cmake -DSTEREONAV_SYSROOT=$(SYSROOT)
	cmake --build $(CROSS) -j $(JOBS)
	file $(CROSS)/app/stereonav | grep -q 'ARM aarch64'
cross-test: cross-build
	ctest --test-dir $(CROSS) -L cross -j $(JOBS) --output-on-failure
	cd $(CROSS) && cpack -G DEB
	dpkg-deb --field $(DEB) Architecture | grep -qx arm64
	@for f in usr/bin/stereonav usr/share/doc/stereonav/copyright usr/lib/systemd/system/stereonav.service \
	  usr/lib/systemd/system-generators/stereonav-can-generator usr/lib/stereonav/stereonav-rotate-runs; do \
	  dpkg-deb -c $(DEB) | grep -q " ./$$f$$" || { echo "the .deb lacks /$$f"; exit 1; }; done
	@if dpkg-deb -c $(DEB) | grep -q '/include/'; then echo "the robot's .deb carries headers"; exit 1; fi
	dpkg-deb -c $(DEV_DEB) | grep -q ' ./usr/lib/cmake/stereonav/stereonavConfig.cmake$$'
	flash/deploy.sh jetson.local --dry-run --deb $(DEB)
