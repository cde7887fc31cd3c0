# flexdyn — the two commands of the README:
#   make run    set up, build, and run the main job
#   make test   set up, build, and run every test (C++ via ctest, sanitizers, Python via pytest)
# Other targets: deps, build, python, bench, fuzz, clean.
PYTHON ?= python3
JOBS ?= 2
BUILD ?= build
ASAN_BUILD ?= build-asan
CMAKE_FLAGS ?=
# the URDF fuzzer (tests/fuzz/urdf_fuzzer.py, docs/testing.md): `make fuzz` is the long run;
# FUZZ_ARGS=--resume continues an interrupted one from fuzz-findings/long/state.json
FUZZ_INPUTS ?= 1000000
FUZZ_JOBS ?= $(JOBS)
FUZZ_FINDINGS ?= fuzz-findings/long
FUZZ_ARGS ?=
FUZZ_SHORT_INPUTS ?= 1000  # under the sanitizers (the Release run in pytest takes 3000)

# ccache (installed by install-deps) keeps compiled objects between builds and between clean clones
# on one machine: paths are hashed relative to the clone (CCACHE_BASEDIR), so a new clone of the
# same sources compiles only what changed. CCACHE=none (or no ccache) compiles everything.
CCACHE ?= $(shell command -v ccache 2>/dev/null)
ifneq ($(filter-out none,$(CCACHE)),)
LAUNCHER := -DCMAKE_CXX_COMPILER_LAUNCHER=$(CCACHE)
export CCACHE_BASEDIR := $(CURDIR)
export CCACHE_SLOPPINESS := pch_defines,time_macros,include_file_mtime,include_file_ctime
endif

.PHONY: all deps build python run test test-cpp test-asan test-python bench fuzz clean

all: build

deps:
	PYTHON=$(PYTHON) bash scripts/install-deps.sh

# The Release build holds the library, tests, benches, examples and the Python extension: with
# PYTHONPATH=$(BUILD)/python it is a complete flexdyn package (what test-python imports).
build: deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLEXDYN_BUILD_PYTHON=ON \
	  -DPython_EXECUTABLE="$$(command -v $(PYTHON))" -Dpybind11_DIR="$$($(PYTHON) -m pybind11 --cmakedir)" $(LAUNCHER) $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j$(JOBS)

python: deps
	SKBUILD_CMAKE_ARGS="$(LAUNCHER)" $(PYTHON) -m pip install --no-build-isolation --disable-pip-version-check --root-user-action=ignore -q .

run: build python
	$(PYTHON) scripts/run_main.py --build $(BUILD) --out out

test-cpp: build
	cd $(BUILD) && ctest -j$(JOBS) --output-on-failure

# The sanitized build also builds the Python extension, for the short fuzz run (the interpreter is
# not instrumented: the ASan runtime the library links is preloaded, with libstdc++, without which
# ASan's __cxa_throw interceptor finds no real __cxa_throw and aborts at the first exception; leaks
# are not checked there, since CPython's own allocations at exit would be reported).
test-asan: deps
	cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-Og -g1" -DFLEXDYN_SANITIZE=ON \
	  -DFLEXDYN_BUILD_BENCH=OFF -DFLEXDYN_BUILD_EXAMPLES=OFF -DFLEXDYN_BUILD_PYTHON=ON \
	  -DPython_EXECUTABLE="$$(command -v $(PYTHON))" -Dpybind11_DIR="$$($(PYTHON) -m pybind11 --cmakedir)" $(LAUNCHER)
	cmake --build $(ASAN_BUILD) -j$(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest -j$(JOBS) --output-on-failure
	LD_PRELOAD="$$(ldd $(ASAN_BUILD)/libflexdyn.so | awk '/libasan|libstdc\+\+/ {printf "%s ", $$3}')" \
	  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  PYTHONPATH="$(abspath $(ASAN_BUILD))/python" $(PYTHON) tests/fuzz/urdf_fuzzer.py --inputs $(FUZZ_SHORT_INPUTS) \
	  --seed 14 --jobs 1 --timeout 60 --findings fuzz-findings/asan --fail-on-findings

# the package of the Release build, not a second compilation by `pip install .` (make python)
test-python: build
	PYTHONPATH="$(abspath $(BUILD))/python$${PYTHONPATH:+:$$PYTHONPATH}" $(PYTHON) -m pytest -q tests/python

test: test-cpp test-asan test-python

# the long fuzz run (>= 10^6 inputs on both cores; progress and throughput every 10 s)
fuzz: build
	PYTHONPATH="$(abspath $(BUILD))/python$${PYTHONPATH:+:$$PYTHONPATH}" $(PYTHON) tests/fuzz/urdf_fuzzer.py \
	  --inputs $(FUZZ_INPUTS) --jobs $(FUZZ_JOBS) --seed 14 --findings $(FUZZ_FINDINGS) --fail-on-findings $(FUZZ_ARGS)

bench: build python
	cmake --build $(BUILD) --target bench -j$(JOBS)
	$(PYTHON) scripts/make_benchmarks.py --build $(BUILD) --out docs/benchmarks.md

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) out
