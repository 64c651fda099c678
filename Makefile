# Exemplar: the two commands a newcomer needs are `make demo` and `make test`.
# Every target bootstraps what is missing first (tools/bootstrap.sh).
BUILD ?= build
JOBS  ?= $(shell nproc)
VENV  := $(CURDIR)/.venv
PY    := $(VENV)/bin/python
OUT   ?= out/demo
# make demo DEMO=data/strategies: the closed loop plans from a library (default: the shipped demonstration)
DEMO  ?=

.PHONY: all bootstrap configure build test test-all test-can-hog test-sanitize demo bench fuzz fuzz-replay clean

all: build

bootstrap:
	@tools/bootstrap.sh

configure: bootstrap
	@cmake -S . -B $(BUILD) -G Ninja -DEXEMPLAR_VENV=$(VENV) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# Two tiers (README, "Tests"). The fast one leaves out ctest's `slow` label and
# pytest's `vm` and `slow` markers (the CAN tier under QEMU, every README command).
test: build
	@ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) -LE slow
	@$(PY) -m pytest -q -m "not vm and not slow"

# test-all also replays the fuzz corpora and fuzzes each harness 3 s (build-fuzz/,
# clang: about 1 min cold), and runs the sanitized build's tests (build-sanitize/,
# about 4.5 min cold: docs/hardening.md), first, so that pytest's summary stays
# the last line.
test-all: build
	@fuzz/run.sh --replay --seconds $(or $(FUZZ_SECONDS),3)
	@JOBS=$(JOBS) tools/test_sanitize.sh
	@ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)
	@$(PY) -m pytest -q

# libFuzzer harnesses (fuzz/README.md), clang, in build-fuzz/: `make fuzz` runs
# each for FUZZ_RUNS executions or FUZZ_SECONDS (default 60 s); `make
# fuzz-replay` runs every committed input once (CI; FUZZ_SECONDS=S: then fuzzes each S s).
fuzz: bootstrap
	@fuzz/run.sh $(if $(FUZZ_RUNS),--runs $(FUZZ_RUNS)) $(if $(FUZZ_SECONDS),--seconds $(FUZZ_SECONDS))

fuzz-replay: bootstrap
	@fuzz/run.sh --replay $(if $(FUZZ_SECONDS),--seconds $(FUZZ_SECONDS))

# The CAN tier (pytest marker vm) beside a CPU hog: one busy process per core for
# the whole run (pytest --cpu-hog, tests/python/conftest.py).
test-can-hog: build
	@$(PY) -m pytest -q -m vm --cpu-hog

# Every C and C++ part under ASan + UBSan in build-sanitize/, its ctest and the
# process tests and one closed loop against it; any report fails (docs/hardening.md).
test-sanitize: bootstrap
	@JOBS=$(JOBS) tools/test_sanitize.sh

demo: build
	@tools/demo.sh $(OUT) $(DEMO)

bench: build
	@$(BUILD)/bin/exemplar-bench-regions
	@$(BUILD)/bin/exemplar-bench-plan
	@$(BUILD)/bin/exemplar-bench-coverage
	@$(BUILD)/bin/exemplar-bench-fw
	@$(BUILD)/bin/exemplar-bench-sim
	@$(PY) -m exemplar.run.bench
	@$(PY) -m exemplar.canbus.bench
	@$(PY) -m exemplar.canbus.fw_bench
	@sim/bench/bench_sim_can.sh
	@$(PY) -m exemplar.run.bench --can

clean:
	rm -rf $(BUILD) build-fuzz build-sanitize out
