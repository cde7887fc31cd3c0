# flexdyn — the two commands of the README:
#   make run    set up, build, and run the main job
#   make test   set up, build, and run every test (C++ via ctest, sanitizers, Python via pytest)
# Other targets: deps, build, python, bench, clean.
PYTHON ?= python3
JOBS ?= 2
BUILD ?= build
ASAN_BUILD ?= build-asan
CMAKE_FLAGS ?=

.PHONY: all deps build python run test test-cpp test-asan test-python bench clean

all: build

deps:
	PYTHON=$(PYTHON) bash scripts/install-deps.sh

# The Release build holds the library, tests, benches, examples and the Python extension: with
# PYTHONPATH=$(BUILD)/python it is a complete flexdyn package (what test-python imports).
build: deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLEXDYN_BUILD_PYTHON=ON \
	  -DPython_EXECUTABLE="$$(command -v $(PYTHON))" -Dpybind11_DIR="$$($(PYTHON) -m pybind11 --cmakedir)" $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j$(JOBS)

python: deps
	$(PYTHON) -m pip install --no-build-isolation --disable-pip-version-check --root-user-action=ignore -q .

run: build python
	$(PYTHON) scripts/run_main.py --build $(BUILD) --out out

test-cpp: build
	cd $(BUILD) && ctest -j$(JOBS) --output-on-failure

test-asan: deps
	cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-Og -g1" -DFLEXDYN_SANITIZE=ON \
	  -DFLEXDYN_BUILD_BENCH=OFF -DFLEXDYN_BUILD_EXAMPLES=OFF
	cmake --build $(ASAN_BUILD) -j$(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest -j$(JOBS) --output-on-failure

# the package of the Release build, not a second compilation by `pip install .` (make python)
test-python: build
	PYTHONPATH="$(abspath $(BUILD))/python$${PYTHONPATH:+:$$PYTHONPATH}" $(PYTHON) -m pytest -q tests/python

test: test-cpp test-asan test-python

bench: build python
	cmake --build $(BUILD) --target bench -j$(JOBS)
	$(PYTHON) scripts/make_benchmarks.py --build $(BUILD) --out docs/benchmarks.md

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) out
