# SPDX-License-Identifier: MIT
# sidiff: the two commands (`make demo`, `make test`) and the rest.
# Everything is built with Debian's packages and Debian's /usr/bin/python3.

PYTHON   ?= /usr/bin/python3
BUILD    ?= build
JOBS     ?= 2
APT_PACKAGES := make cmake ninja-build g++ libeigen3-dev pybind11-dev catch2 \
                python3-dev python3-numpy python3-scipy python3-pytest python3-pytest-xdist \
                python3-hypothesis python3-matplotlib python3-numba python3-tqdm \
                python3-distributed python3-venv python3-mypy

.PHONY: all deps configure build check test sanitize mcu cross-aarch64 demo tune bench compare truth-free generalise invariances designs golden schema lanes package memcheck fuzz soak lint clean

all: build

# Install the Debian packages that are missing (quick when none is).
deps:
	@missing=""; \
	for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "sidiff: installing Debian packages:$$missing"; \
	  if [ "$$(id -u)" != 0 ]; then echo "sidiff: run as root (or install:$$missing)" >&2; exit 1; fi; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing; \
	fi

# Every tree is generated for Ninja: the main tree builds in 374 s of CPU with it and 445 s with
# CMake's Makefile generator (GCC 12, 2 cores, one machine, the same sources).
GENERATOR ?= -G Ninja

# The main tree: the library, its tools, the Python module, the golden files, the C API, the
# examples, the packages and the Python tests. The C++ unit and real-time test programs are built
# in the sanitizer tree below, and run there (SIDIFF_BUILD_UNIT_TESTS=OFF here: compiled once).
$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) $(GENERATOR) -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=$(PYTHON) \
	  -DSIDIFF_BUILD_UNIT_TESTS=OFF

configure: deps $(BUILD)/CMakeCache.txt

# Builds the library's tools, tests and the sidiff._core module (into python/sidiff).
build: configure
	cmake --build $(BUILD) -j$(JOBS)

# The fast subset a developer runs between edits (under 2 minutes on 2 cores once built): the C++
# unit tests (in the sanitizer tree), the golden files through sidiff_stream and the C API, and the
# Python tests of the library's core (reference, bindings, configuration, state, inputs); `make test`
# runs everything, the real-time checks too (18 s under the sanitizers since their step counts were
# shortened, 72 s before).
CHECK_PYTESTS := reference cascade config scaled_law standstill_and_bursts defects_inputs state_fingerprints bank golden_regenerate
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
PYTEST_ENV = PYTHONPATH=python:$(abspath $(BUILD))/python_testing SIDIFF_STREAM=$(abspath $(BUILD))/sidiff_stream \
  SIDIFF_BUILD_DIR=$(abspath $(BUILD)) OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
check: build sanitize
	cd $(SAN_BUILD) && $(SAN_ENV) ctest --output-on-failure -j$(JOBS) -R '^(cpp|bank)\.'
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS) -R '^(golden|c_api)\.'
	$(PYTEST_ENV) $(PYTHON) -m pytest -q -p no:cacheprovider -n $(JOBS) --dist loadfile $(CHECK_PYTESTS:%=tests/python/test_%.py)

# The main tree's ctest (golden files, C API, examples, packages, the Python tests); the sanitizer
# tree's (the C++ unit and real-time tests, the golden files and the C API under AddressSanitizer
# and UBSan); the Cortex-M4F's and aarch64's (in their targets below).
test: build sanitize mcu cross-aarch64
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)
	cd $(SAN_BUILD) && $(SAN_ENV) ctest --output-on-failure -j$(JOBS)

# The sanitizer tree (CMake preset asan-ubsan: no Python module, benchmark, example or package test).
SAN_BUILD ?= $(BUILD)/asan-ubsan
sanitize: deps
	@test -f $(SAN_BUILD)/CMakeCache.txt || cmake -S . -B $(SAN_BUILD) --preset asan-ubsan $(GENERATOR) > /dev/null
	cmake --build $(SAN_BUILD) -j$(JOBS)

# The Cortex-M4F target (tests/mcu): the `firmware` C API and test programs
# cross-built with arm-none-eabi-gcc and newlib-nano (CMake preset
# firmware-cortex-m4f), run under QEMU's mps2-an386 board: the golden files
# against the double reference, then the cost figures (build/mcu/mcu.json).
MCU_BUILD ?= $(BUILD)/mcu
MCU_PACKAGES := gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
mcu: build
	$(call need,$(MCU_PACKAGES))
	@test -f $(MCU_BUILD)/CMakeCache.txt || cmake -S . -B $(MCU_BUILD) --preset firmware-cortex-m4f $(GENERATOR) \
	  -DSIDIFF_HOST_STREAM=$(abspath $(BUILD))/sidiff_stream -DSIDIFF_HOST_IMAGE=$(abspath $(BUILD))/sidiff_image \
	  -DSIDIFF_PYTHON=$(PYTHON) > /dev/null
	cmake --build $(MCU_BUILD) -j$(JOBS)
	cd $(MCU_BUILD) && ctest --output-on-failure

# A second architecture: sidiff_stream, the C API and the golden files cross-built for 64-bit Arm
# Linux (Debian's g++-aarch64-linux-gnu, -O2) and run by ctest under QEMU user mode; with them the
# cross.identical tests, the aarch64 sidiff_stream against this machine's on every golden input, in
# double and float, and the determinism of -O0 against -O2 there. `make cross-aarch64
# CROSS_UNIT_TESTS=ON` builds and runs the C++ unit and real-time tests there too (240 s more on 2
# cores, building and running under QEMU: `make test` runs them in the sanitizer tree).
CROSS_BUILD ?= $(BUILD)/aarch64
CROSS_PACKAGES := g++-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user
CROSS_HOST_STREAM ?= $(abspath $(BUILD))/sidiff_stream
CROSS_UNIT_TESTS ?= OFF
cross-aarch64: build
	$(call need,$(CROSS_PACKAGES))
	@if test -f $(CROSS_BUILD)/CMakeCache.txt; then \
	  cmake $(CROSS_BUILD) -DSIDIFF_BUILD_UNIT_TESTS=$(CROSS_UNIT_TESTS) > /dev/null; \
	else \
	  cmake -S . -B $(CROSS_BUILD) $(GENERATOR) \
	    --toolchain cmake/toolchains/aarch64-linux-gnu.cmake -DCMAKE_BUILD_TYPE=Release \
	    "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" "-DCMAKE_C_FLAGS_RELEASE=-O2 -DNDEBUG" \
	    -DSIDIFF_BUILD_PYTHON=OFF -DSIDIFF_BUILD_BENCH=OFF -DSIDIFF_BUILD_UNIT_TESTS=$(CROSS_UNIT_TESTS) \
	    -DSIDIFF_HOST_STREAM=$(CROSS_HOST_STREAM) > /dev/null; \
	fi
	cmake --build $(CROSS_BUILD) -j$(JOBS)
	cd $(CROSS_BUILD) && ctest --output-on-failure -j$(JOBS)

# Install the Debian tools an optional target needs.
define need
	@for p in $(1); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q "install ok installed" \
	  || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$p; }; done
endef

# valgrind memcheck on the C++ test programs (not in CI: minutes), built without sanitizers in a
# tree of their own (the main tree does not build them, the sanitizer tree's cannot run under valgrind).
MEMCHECK_BUILD ?= $(BUILD)/memcheck
MEMCHECK_PROGRAMS := tests/sidiff_tests tests/bank_tests tests/test_no_exceptions tests/test_c_api
memcheck: deps
	$(call need,valgrind)
	@test -f $(MEMCHECK_BUILD)/CMakeCache.txt || cmake -S . -B $(MEMCHECK_BUILD) $(GENERATOR) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DSIDIFF_BUILD_PYTHON=OFF -DSIDIFF_BUILD_BENCH=OFF -DSIDIFF_BUILD_EXAMPLES=OFF -DSIDIFF_PACKAGE_TESTS=OFF > /dev/null
	cmake --build $(MEMCHECK_BUILD) -j$(JOBS) --target $(notdir $(MEMCHECK_PROGRAMS))
	@for t in $(MEMCHECK_PROGRAMS); do \
	  echo "valgrind $$t"; \
	  valgrind --tool=memcheck --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite -q \
	    $(MEMCHECK_BUILD)/$$t > /dev/null || exit 1; \
	done; echo "memcheck: clean"

# A long seeded fuzz run under the sanitizers (make test runs a short one).
FUZZ_ITERATIONS ?= 1000000
FUZZ_SEED ?= 7
fuzz: sanitize
	$(SAN_BUILD)/tests/fuzz_cascade $(FUZZ_ITERATIONS) $(FUZZ_SEED)

# 10^9 steps of the adaptive cascade: error statistics and time per block.
soak: build
	cmake --build $(BUILD) -j$(JOBS) --target sidiff_benchmarks
	$(BUILD)/sidiff_soak 1e9 10

# clang-format and clang-tidy (Debian's clang 14); warnings are errors.
LINT_FILES = $(shell git ls-files '*.hpp' '*.cpp' '*.h' '*.c')
lint: build
	$(call need,clang-format-14 clang-tidy-14)
	clang-format-14 --dry-run --Werror $(LINT_FILES)
	clang-tidy-14 -p $(BUILD) --quiet src/sidiff_c.cpp src/sidiff_stream.cpp bench/bench.cpp
	@echo "lint: clean"

# The main job: the paper's experiment on the simulated bench (figures,
# SSE tables and CSV in results/paper, summary printed), by the sidiff-lab package.
demo: build
	PYTHONPATH=python:lab $(PYTHON) -m sidiff_lab reproduce --out results/paper

# SSE-based tuning of the adaptation (best configuration in results/tune).
tune: build
	PYTHONPATH=python:lab $(PYTHON) -m sidiff_lab tune --out results/tune/best.json

# Benchmarks (not tests): figures printed and written to build/bench.json.
bench: build mcu
	cmake --build $(BUILD) -j$(JOBS) --target sidiff_benchmarks
	PYTHONPATH=python $(PYTHON) bench/bench.py --build $(BUILD)

# The comparison lab (the sidiff-lab package, lab/): sidiff, the baselines and the peer libraries users
# pick (pynumdiff, derivative, filterpy, pykalman, OneEuroFilter) on the same data (report, CSV and
# figures in results/compare).
# The peers get their own virtual environment, .venv-peers, without Debian's
# packages (pynumdiff 0.3 needs NumPy 2 and SciPy >= 1.15), and run in their
# own process (lab/sidiff_lab/peer_worker.py) that the lab, on Debian's
# Python, talks to through a pipe. A failed pip install only leaves the peers
# out of the comparison.
PEER_VENV ?= .venv-peers
compare: build
	@test -x $(PEER_VENV)/bin/python || $(PYTHON) -m venv $(PEER_VENV) \
	  || echo "sidiff: could not create $(PEER_VENV): comparing without the peer packages" >&2
	@if test -x $(PEER_VENV)/bin/python; then \
	  if $(PEER_VENV)/bin/python -m pip install -q --disable-pip-version-check --upgrade pynumdiff derivative filterpy pykalman OneEuroFilter; then \
	    echo "sidiff: peer packages in $(PEER_VENV): $$($(PEER_VENV)/bin/python -c "import importlib.metadata as m; print(', '.join(p + ' ' + m.version(p) for p in ('pynumdiff', 'derivative', 'filterpy', 'pykalman', 'OneEuroFilter', 'numpy', 'scipy')))")"; \
	  else echo "sidiff: pip could not install the peer packages into $(PEER_VENV): comparing without them" >&2; fi; \
	fi
	PYTHONPATH=python:lab $(PYTHON) -m sidiff_lab compare --out results/compare --peer-python $(PEER_VENV)/bin/python

# The lab's check of `tune --data`: truth-free against truth-tuned J on the synthetic scenarios.
truth-free: build
	PYTHONPATH=python:lab $(PYTHON) -m sidiff_lab truth-free --out results/truth_free

# The scaled preset on signals and sampling periods it was not tuned on, against oracle-tuned references.
generalise: build
	PYTHONPATH=python:lab $(PYTHON) -m sidiff_lab generalise --out results/generalise

# The untuned configurations' invariances (scale, sine response, standstill): results/invariances.
invariances: build
	PYTHONPATH=python:lab $(PYTHON) -m sidiff_lab invariances --out results/invariances

# Candidate untuned designs (banks of Kalman lanes) on generalise's held-out runs: results/designs.
# Needs results/generalise/generalise.csv from a full make generalise; scores the lab's grid too where
# results/compare/results.csv (a full make compare) exists.
designs: build
	PYTHONPATH=python:lab $(PYTHON) -m sidiff_lab designs --out results/designs --lab-h 0.002,0.02,0.2 \
	  $$(test -f results/compare/results.csv && echo --grid results/compare/results.csv)

# Regenerate the committed golden files with the NumPy reference.
golden: deps
	PYTHONPATH=python $(PYTHON) tests/data/generate_golden.py

# Regenerate python/sidiff/_schema.py (the Python configuration's fields, defaults and presets) from
# the C++ tables, through the built module (tests/python/test_schema_file.py checks it).
schema: build
	PYTHONPATH=python $(PYTHON) tests/data/generate_schema.py

# Regenerate the lanes of kalman_bank (include/sidiff/baselines/kalman_bank_lanes.hpp) from SciPy's Riccati
# solution; then make schema.
lanes: deps
	PYTHONPATH=python $(PYTHON) tests/data/generate_lanes.py

# The distributables, built and checked. Debian packages by CPack, into $(BUILD): libsidiff-dev
# (headers, CMake package configs, the C library; Depends on libeigen3-dev) and sidiff-tools
# (sidiff_stream, sidiff_image, their manual pages). make test checks them too (ctest package.deb:
# unpacked, a consumer built against them; linted where lintian is installed). Here lintian is
# installed when missing (128 Debian packages with its Perl modules, which is why make test does not
# ask for it) and any error or warning fails the target. Then the Python wheels as pip builds them
# (tests/python/test_wheel.py: `pip wheel .` in a fresh virtual environment with scikit-build-core and
# pybind11 from PyPI, the core tests against the installed wheel, the lab's wheel on it), which make
# test leaves out: it compiles the module a second time, a sixth of make test's CPU.
package: build
	$(call need,lintian)
	cd $(BUILD) && cpack -G DEB
	lintian --fail-on error,warning $(BUILD)/*.deb
	$(PYTEST_ENV) $(PYTHON) -m pytest -q -p no:cacheprovider tests/python/test_wheel.py

clean:
	rm -rf $(BUILD) python/sidiff/_core*.so
