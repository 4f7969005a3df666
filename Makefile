# sidiff: the two commands (`make demo`, `make test`) and the rest.
# Everything is built with Debian's packages and Debian's /usr/bin/python3.

PYTHON   ?= /usr/bin/python3
BUILD    ?= build
JOBS     ?= 2
APT_PACKAGES := make cmake g++ libeigen3-dev pybind11-dev catch2 \
                python3-dev python3-numpy python3-scipy python3-pytest \
                python3-hypothesis python3-matplotlib python3-numba python3-tqdm \
                python3-distributed python3-venv

.PHONY: all deps configure build test demo tune bench compare golden clean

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

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=$(PYTHON)

configure: deps $(BUILD)/CMakeCache.txt

# Builds the library's tools, tests and the sidiff._core module (into python/sidiff).
build: configure
	cmake --build $(BUILD) -j$(JOBS)

# C++ tests, golden files and pytest, all through ctest.
test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

# The main job: the paper's experiment on the simulated bench (figures,
# SSE tables and CSV in results/paper, summary printed).
demo: build
	PYTHONPATH=python $(PYTHON) -m sidiff reproduce --out results/paper

# SSE-based tuning of the adaptation (best configuration in results/tune).
tune: build
	PYTHONPATH=python $(PYTHON) -m sidiff tune --out results/tune/best.json

# Benchmarks (not tests): figures printed and written to build/bench.json.
bench: build
	PYTHONPATH=python $(PYTHON) bench/bench.py --build $(BUILD)

# The comparison lab: sidiff, the baselines and the peer libraries pynumdiff
# and derivative on the same data (report, CSV and figures in results/compare).
# The peers go into .venv, which sees Debian's packages; numpy and scipy are
# pinned to Debian's (numba and the compiled module need them), and a failed
# pip install only leaves the peers out of the comparison.
VENV ?= .venv
compare: build
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv --system-site-packages $(VENV) \
	  || echo "sidiff: could not create $(VENV): comparing without the peer packages" >&2
	@if test -x $(VENV)/bin/python; then \
	  $(PYTHON) -c "import numpy, scipy; print('numpy==' + numpy.__version__); print('scipy==' + scipy.__version__)" \
	    > $(VENV)/constraints.txt; \
	  if $(VENV)/bin/pip install -q --disable-pip-version-check -c $(VENV)/constraints.txt pynumdiff derivative; then \
	    echo "sidiff: peer packages in $(VENV): $$($(VENV)/bin/python -c "import importlib.metadata as m; print(', '.join(p + ' ' + m.version(p) for p in ('pynumdiff', 'derivative')))")"; \
	  else echo "sidiff: pip could not install pynumdiff and derivative: comparing without them" >&2; fi; \
	fi
	@py=$(PYTHON); test -x $(VENV)/bin/python && py=$(VENV)/bin/python; \
	  echo "PYTHONPATH=python $$py -m sidiff compare --out results/compare"; \
	  PYTHONPATH=python $$py -m sidiff compare --out results/compare

# Regenerate the committed golden files with the NumPy reference.
golden: deps
	PYTHONPATH=python $(PYTHON) tests/data/generate_golden.py

clean:
	rm -rf $(BUILD) python/sidiff/_core*.so
