# waverider: `make demo` (the main job) and `make test` (the whole suite).
# Both install what they need: libclang-dev (for fmi-sys' bindgen) through apt if missing,
# and a .venv from requirements.txt; `make test` also xmllint (libxml2-utils, for the FMI-LS-REF
# manifests' schema check).

VENV    := .venv
PY      := $(VENV)/bin/python
CARGO   ?= cargo
export WAVERIDER_PYTHON := $(abspath $(PY))

.PHONY: all demo test docs fmus bench bench-campaign-large clean setup libclang venv python-package wheel paper build check-leaks zigbuild portable fmi-sim cross-check xmllint omsimulator

all: demo

setup: libclang venv

libclang:
	@if ! ls /usr/lib/llvm-*/lib/libclang.so* /usr/lib/x86_64-linux-gnu/libclang*.so* >/dev/null 2>&1; then \
		echo "installing libclang-dev (needed by bindgen)"; \
		(apt-get update -qq && apt-get install -y -qq libclang-dev) || \
		(sudo apt-get update -qq && sudo apt-get install -y -qq libclang-dev); \
	fi

# xmllint validates the FMUs' FMI-LS-REF manifests against the schema (tests/python/test_ls_ref.py).
xmllint:
	@if ! command -v xmllint >/dev/null 2>&1; then \
		echo "installing libxml2-utils (xmllint, for the FMI-LS-REF manifest check)"; \
		(apt-get update -qq && apt-get install -y -qq libxml2-utils) || \
		(sudo apt-get update -qq && sudo apt-get install -y -qq libxml2-utils); \
	fi

# The .venv with requirements.txt and the package `waverider` (editable: python/waverider plus
# the native module built by maturin into it; rebuilt by cargo when the Rust sources change).
venv: $(VENV)/.installed python-package

# An existing .venv is kept (requirements.txt changed: install what is new into it).
$(VENV)/.installed: requirements.txt
	test -x $(VENV)/bin/python || python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -r requirements.txt
	touch $@

python-package: $(VENV)/.installed libclang
	PATH="$(abspath $(VENV))/bin:$$PATH" $(VENV)/bin/pip install -q --no-build-isolation --no-deps -e .

# dist/waverider-<version>-cp3XX-cp3XX-manylinux_2_17_x86_64.whl: glibc <= 2.17 like the FMU
# binary (zig from the .venv links against the 2.17 symbols), for this interpreter. Its own
# target directory: maturin's zig environment differs from cargo-zigbuild's (`portable`), and in
# one directory each would rebuild every crate after the other.
wheel: $(VENV)/.installed libclang
	PATH="$(abspath $(VENV))/bin:$$PATH" \
	  env "BINDGEN_EXTRA_CLANG_ARGS_x86_64-unknown-linux-gnu=-I$$(ls -d /usr/lib/llvm-*/lib/clang/*/include | head -1) -I/usr/include -I/usr/include/x86_64-linux-gnu" \
	  $(VENV)/bin/maturin build --zig --compatibility manylinux2014 --target x86_64-unknown-linux-gnu \
	  --interpreter $(abspath $(PY)) --target-dir target/wheel --out dist

# The library, the CLI and fmu-build. The Python module (waverider-py) is built by
# `python-package` (its own profile, target/python) and `wheel`, not here: a release build of it
# would be a third compilation of pyo3 and the bindings that nothing uses.
build: setup
	$(CARGO) build --release --workspace --exclude waverider-py

# The FMU binary is built with cargo-zigbuild against glibc 2.17 so that it loads on older
# distributions (FMI.md); zig comes from the .venv (PyPI ziglang). bindgen (fmi-sys) is pointed
# at the host's C headers, which zig's sysroot hides from it.
ZIG_TARGET := x86_64-unknown-linux-gnu.2.17
PORTABLE_LIB := target/x86_64-unknown-linux-gnu/release/libwaverider.so

zigbuild: venv
	@command -v cargo-zigbuild >/dev/null 2>&1 || $(CARGO) install --locked cargo-zigbuild --version 0.24.1

portable: zigbuild libclang
	PATH="$(abspath $(VENV))/bin:$$PATH" \
	  env "BINDGEN_EXTRA_CLANG_ARGS_x86_64-unknown-linux-gnu=-I$$(ls -d /usr/lib/llvm-*/lib/clang/*/include | head -1) -I/usr/include -I/usr/include/x86_64-linux-gnu" \
	  $(CARGO) zigbuild --release --target $(ZIG_TARGET) -p waverider --lib

# dist/HypersonicVehicle.fmu, dist/LqrRigid.fmu, dist/LqrFlexible.fmu, dist/LqiScheduled.fmu, dist/Command.fmu
# (and dist/fmi3/, dist/ssp/, dist/osp/)
fmus: build portable
	./target/release/fmu-build --lib $(PORTABLE_LIB) --out dist
	$(PY) examples/make_container.py dist

# FMI Cross-Check artifacts (exporter and fmpy importer side) in dist/cross-check (issue 13).
cross-check: fmus
	$(PY) examples/cross_check.py --out dist/cross-check

paper: build
	./target/release/waverider paper --out out

# The main job: the FMUs, the three fmpy closed loops (plots, CSVs, summary in out/).
demo: fmus
	@echo "== closed loops through the FMUs (fmpy) =="
	$(PY) examples/closed_loop.py --out out
	@echo "== Monte Carlo campaign: 100 samples x 2 controllers = 200 runs (Dask) =="
	rm -rf out/results.parquet out/campaign.json  # a new campaign each demo (a campaign directory refuses a second one)
	$(PY) examples/monte_carlo.py --runs 100 --out out
	@echo "== the SSP system in libcosim =="
	$(PY) examples/cosim_ssp.py --out out
	@echo "== the climb SSP (scenario (b): Command -> LqiScheduled <-> plant) in libcosim =="
	$(PY) examples/cosim_ssp.py --ssp dist/ssp/climb-lqi-scheduled.ssp --duration 200 --out out
	@echo "== the paper's tables and figures =="
	./target/release/waverider paper --out out/paper
	@echo "== scenario (b): Ma 7.5 / 25 km to Ma 8.5 / 27 km, scheduled vs single-point LQI (native loop) =="
	$(PY) examples/scenarios.py --only b --out out/scenarios
	@echo "== summary: out/summary.txt, out/monte_carlo.csv, out/monte_carlo.png, out/libcosim_*.csv, out/paper/report.md, out/scenarios/report.md =="

# rust-fmi's simulator, a second FMI 3.0 importer (issue 13), installed once into target/tools
# (cached there; `make clean` removes it). tests/python/test_fmi_sim.py uses it when present; it
# is not a prerequisite of `make test` because 0.7.0 cannot read the FMI 3.0 descriptions yet
# (see that file), and it takes minutes to build.
FMI_SIM := target/tools/bin/fmi-sim
export WAVERIDER_FMI_SIM := $(abspath $(FMI_SIM))

fmi-sim: $(FMI_SIM)

$(FMI_SIM):
	$(CARGO) install --locked fmi-sim --version 0.7.0 --root target/tools

# OpenModelica's OMSimulator 2.1.3 (issue 24), for tests/python/test_omsimulator.py: unpacked once
# from ../shared/tools/omsimulator (or built from its source where the prebuilt tree does not run)
# into ~/.cache/waverider/ (outside the work tree: `make clean` keeps it, a second run costs
# nothing). OMSIMULATOR=/path/to/bin points the tests at a user's own installation instead.
OMS_SHARED := ../shared/tools/omsimulator

omsimulator:
	@tools/omsimulator.sh

# With ../shared/tools/omsimulator present (CI) the OMSimulator tests must run, not skip.
# cargo test leaves out waverider-py (no Rust tests; `wheel` builds it): with it, numpy's and
# pyo3's features (num-complex "default", syn's "extra-traits") would be unified into the library's
# dependencies, so the test build and `make build` (--exclude waverider-py) would each rebuild
# the waverider lib, CLI and fmu-build after the other (serde's "alloc": Cargo.toml).
test: fmus wheel xmllint
	@if [ -d $(OMS_SHARED) ]; then $(MAKE) --no-print-directory omsimulator; fi
	$(CARGO) test --workspace --exclude waverider-py --release
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --release --no-deps --lib -p waverider
	WAVERIDER_REQUIRE_WHEEL=1 WAVERIDER_REQUIRE_OMSIMULATOR=$$([ -d $(OMS_SHARED) ] && echo 1) $(PY) -m pytest -q tests/python

# valgrind memcheck, 1000 cycles of each FMU (about 5 minutes, so not part of `make test`).
check-leaks: fmus
	tests/leaks/check-leaks.sh 1000

# The benchmarks, then their one results file benches/results/bench.json (command, machine, date,
# commit) and the performance chapter's tables generated from it (tools/bench_report.py). BENCH_UTC
# is fixed once per make run: every Python benchmark's file carries it, and `collect --since` takes
# only what this run measured (criterion estimates and files older than it are listed as missing).
BENCH_UTC := $(shell date -u +%Y%m%dT%H%M%SZ)
bench: fmus python-package
	$(CARGO) bench --bench model --bench fmu
	$(PY) examples/bench_fmpy_loop.py --json-out benches/results/bench_fmpy_loop-$(BENCH_UTC).json
	$(PY) examples/bench_python.py --json-out benches/results/bench_python-$(BENCH_UTC).json
	$(PY) examples/bench_lpv.py --json-out benches/results/bench_lpv-$(BENCH_UTC).json
	$(PY) examples/bench_campaign.py --json-out benches/results/bench_campaign-$(BENCH_UTC).json
	$(PY) tools/bench_report.py collect --since $(BENCH_UTC)
	$(PY) tools/bench_report.py tables

# The book (docs/, MkDocs; docs/tooling.md) with the Rust reference (cargo doc, rustdoc warnings are
# errors) and the Python reference (mkdocstrings) into target/book/index.html, offline; any MkDocs
# warning (a broken link or anchor, a page not in the nav) fails it too.
docs: $(VENV)/.installed libclang
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps --lib -p waverider
	$(PY) -m mkdocs build --strict
	@echo "the book: target/book/index.html"

# The campaign's 10^5-run measurement (issue 27): 50 000 samples x 2 controllers, native engine, 2
# workers, peak resident memory per process; most of an hour, so not part of `make bench`. Its file
# bench_campaign_large-<UTC>.json is in its own table of the next `make bench`'s results.
bench-campaign-large: fmus python-package
	$(PY) examples/bench_campaign.py --large 50000 --json-out benches/results/bench_campaign_large-$(BENCH_UTC).json

clean:
	$(CARGO) clean
	rm -rf dist out
