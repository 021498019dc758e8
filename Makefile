# Thin wrapper over CMake presets (as PX4's Makefile is). Every target installs what is missing first.
#   make demo   build and run the main job on its embedded default (synthetic scene)
#   make test   build and run the whole test suite (release, then ASan + UBSan)
#   make bench  benchmarks, with the PCL and OpenCV side-by-sides (installs libpcl-dev)
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
RELEASE := build/host-release
DEBUG := build/host-debug
DEMO_DIR := $(RELEASE)/demo

.PHONY: all deps deps-bench build build-debug demo test test-release test-debug bench gpu-test clean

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
demo: build
	@mkdir -p $(DEMO_DIR)
	$(RELEASE)/app/stereonav run --board sim --scenario default --out $(DEMO_DIR)

test-release: build
	ctest --preset host-release -j $(JOBS)

test-debug: build-debug
	ctest --preset host-debug -j $(JOBS)

test: test-release test-debug

bench: deps-bench build
	cmake --build --preset host-release --target bench_vs_pcl -j $(JOBS) || true
	cmake --build --preset host-release --target bench_vs_opencv -j $(JOBS) || true
	$(RELEASE)/tests/bench/bench_core --benchmark_min_time=0.5
	$(RELEASE)/tests/bench/bench_plan --benchmark_min_time=0.5
	@if [ -x $(RELEASE)/tests/bench/bench_teb ]; then $(RELEASE)/tests/bench/bench_teb --benchmark_min_time=0.5; fi
	@if [ -x $(RELEASE)/tests/bench/bench_vs_opencv ]; then $(RELEASE)/tests/bench/bench_vs_opencv 21; \
	else echo "bench_vs_opencv not built (OpenCV not found)"; fi
	@if [ -x $(RELEASE)/tests/bench/bench_vs_pcl ]; then $(RELEASE)/tests/bench/bench_vs_pcl --repeat 21; \
	else echo "bench_vs_pcl not built (PCL not found, or its build failed: see above)"; fi

clean:
	rm -rf build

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
	$(CUDA_BUILD)/cuda/stereonav_gpu_bench --compute cuda --repeat 50
	$(CUDA_BUILD)/cuda/stereonav_gpu_bench --compute cuda --repeat 50 --pinned
	$(CUDA_BUILD)/cuda/stereonav_gpu_bench --compute cpu --repeat 20
