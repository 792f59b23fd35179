# graspd: the two commands of the README are `make demo` and `make test`.
# Every step is idempotent; stamps under .venv/ and build*/ skip finished work.

PYTHON      ?= python3
VENV        := .venv
VPY         := $(VENV)/bin/python
JOBS        ?= $(shell nproc 2>/dev/null || echo 2)
# ccache: the wheel's build (install-py) compiles the same objects as build/, flag for flag;
# CMakeLists.txt compiles through ccache when it is installed (-DGRASPD_CCACHE=OFF: never).
# ccache tells compilers apart by name, and scikit-build-core takes CC and CXX from Python's
# sysconfig (g++, where CMake alone would pick c++): build/ and build-asan/ use the same ones
# (or CC and CXX from the environment, as the wheel's build would).
# (The words before the first flag, as scikit-build-core keeps them: "ccache gcc -pthread" -> "ccache gcc".)
SYS_TOOL     = $(shell $(PYTHON) -c "import itertools, shlex, sysconfig;   print(' '.join(itertools.takewhile(lambda w: not w.startswith('-'), shlex.split(sysconfig.get_config_var('$(1)') or '$(2)'))))" 2>/dev/null)
BUILD_CC    := $(if $(filter default undefined,$(origin CC)),$(or $(call SYS_TOOL,CC,cc),cc),$(CC))
BUILD_CXX   := $(if $(filter default undefined,$(origin CXX)),$(or $(call SYS_TOOL,CXX,c++),c++),$(CXX))
DEB_PKGS    := build-essential cmake ninja-build ccache libeigen3-dev libassimp-dev libtinyxml2-dev nlohmann-json3-dev \
               python3-venv chromium
PY_DEPS     := numpy trimesh manifold3d pybullet scipy rtree pytest pin example-robot-data \
               scikit-build-core ninja mujoco coacd viser
# The plot and torch extras (tests_py/test_plot.py, test_torch.py). torch==2.13.0: on the project's machines
# pip takes it from a CPU build on local disk (about 70 s, 0.9 GB in the venv); elsewhere PyPI's is a CUDA build
# of several GB (make PY_TORCH= to leave it out: test_torch.py then skips).
PY_TORCH    ?= torch==2.13.0
PY_DEPS     += matplotlib $(PY_TORCH)
PY_DEPS     += pyarrow rich dask distributed  # graspd.dataset (the dataset extra)
SUDO        := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all setup deps-debian venv build build-asan install-py test test-cpp test-asan test-py \
        demo bench results example-cpp clean

all: build

## ---- setup ----------------------------------------------------------------
setup: deps-debian venv

deps-debian:
	@missing=""; for p in $(DEB_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $$missing; \
	fi

$(VENV)/.deps-stamp: Makefile
	@[ -x $(VPY) ] || $(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip
	$(VPY) -m pip install -q $(PY_DEPS)
	@touch $@

venv: $(VENV)/.deps-stamp

## ---- C++ ------------------------------------------------------------------
build/build.ninja: CMakeLists.txt
	CC='$(BUILD_CC)' CXX='$(BUILD_CXX)' cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release

build: deps-debian build/build.ninja
	cmake --build build -j $(JOBS)

# The sanitizer build at -O1 with line tables only (-g1): stack traces keep their files and
# lines, and it compiles in half the time of -O2 -g.
build-asan/build.ninja: CMakeLists.txt Makefile
	CC='$(BUILD_CC)' CXX='$(BUILD_CXX)' cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
	  -DGRASPD_SANITIZE=ON -DGRASPD_BUILD_CLI=OFF

build-asan: deps-debian build-asan/build.ninja
	cmake --build build-asan -j $(JOBS)

## ---- Python package (the real wheel build, installed into .venv) ------------
install-py: setup
	$(VPY) -m pip install -q --no-build-isolation --no-deps .

## ---- tests ----------------------------------------------------------------
test-cpp: build
	cd build && ctest --output-on-failure -j $(JOBS)

test-asan: build-asan
	cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS)

test-py: install-py
	cd tests_py && ../$(VPY) -m pytest -q -p no:cacheprovider .

test: setup test-cpp test-asan test-py example-cpp

## ---- demo, examples, benchmarks ------------------------------------------
demo: install-py
	$(VPY) examples/demo.py
	$(VPY) examples/synthesize_mug.py --out out/synth_mug

example-cpp: build install-py
	cmake --install build --prefix build/prefix >/dev/null
	cmake -S examples/cpp -B build/example-cpp -G Ninja -DCMAKE_PREFIX_PATH=$(CURDIR)/build/prefix >/dev/null
	cmake --build build/example-cpp
	build/example-cpp/plan "$$($(VPY) -c 'import graspd; print(graspd.assets.allegro_right_hand_urdf())')" \
	  "$$($(VPY) -c 'import graspd; print(graspd.assets.example_robot_data_share())')"

bench: install-py
	$(VPY) benchmarks/bench_sdf.py
	$(VPY) benchmarks/bench_contact.py
	$(VPY) benchmarks/bench_synth.py
	$(VPY) benchmarks/bench_hold.py
	$(VPY) benchmarks/bench_dataset.py

# docs/results.md: Grasp'D and its ablations on four objects (about 30 minutes on 2 cores).
results: install-py
	$(VPY) examples/results_table.py --out docs/results.md

clean:
	rm -rf build build-asan
