# waverider: `make demo` (the main job) and `make test` (the whole suite).
# Both install what they need: libclang-dev (for fmi-sys' bindgen) through apt if missing,
# and a .venv from requirements.txt.

VENV    := .venv
PY      := $(VENV)/bin/python
CARGO   ?= cargo
export WAVERIDER_PYTHON := $(abspath $(PY))

.PHONY: all demo test fmus bench clean setup libclang venv paper build check-leaks

all: demo

setup: libclang venv

libclang:
	@if ! ls /usr/lib/llvm-*/lib/libclang.so* /usr/lib/x86_64-linux-gnu/libclang*.so* >/dev/null 2>&1; then \
		echo "installing libclang-dev (needed by bindgen)"; \
		(apt-get update -qq && apt-get install -y -qq libclang-dev) || \
		(sudo apt-get update -qq && sudo apt-get install -y -qq libclang-dev); \
	fi

venv: $(VENV)/.installed

$(VENV)/.installed: requirements.txt
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -r requirements.txt
	touch $@

build: setup
	$(CARGO) build --release --workspace

# dist/HypersonicVehicle.fmu, dist/LqrRigid.fmu, dist/LqrFlexible.fmu
fmus: build
	./target/release/fmu-build --lib target/release/libwaverider.so --out dist

paper: build
	./target/release/waverider paper --out out

# The main job: the FMUs, the three fmpy closed loops (plots, CSVs, summary in out/).
demo: fmus
	$(PY) examples/closed_loop.py --out out

test: fmus
	$(CARGO) test --workspace --release
	$(PY) -m pytest -q tests/python

# valgrind memcheck, 1000 cycles of each FMU (about 5 minutes, so not part of `make test`).
check-leaks: fmus
	tests/leaks/check-leaks.sh 1000

bench: setup
	$(CARGO) bench --bench model

clean:
	$(CARGO) clean
	rm -rf dist out
