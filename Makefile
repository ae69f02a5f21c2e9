# The project's checks. `make test` is what CI runs (via .ci/run).
CARGO ?= cargo
THUMB := thumbv7em-none-eabihf

.PHONY: test fmt clippy unit thumb main py-test bench-peers

test: fmt clippy unit thumb py-test

fmt:
	$(CARGO) fmt --all -- --check

clippy:
	$(CARGO) clippy --workspace --all-targets -- -D warnings

unit:
	$(CARGO) test --workspace

# The no_std crates must link into Cortex-M4F firmware. If the target is missing
# (SKIP_THUMB=1, set by .ci/run when `rustup target add` failed), say so loudly.
thumb:
ifeq ($(SKIP_THUMB),1)
	@echo "!!!!!!!! WARNING: $(THUMB) target unavailable: the no_std firmware build was NOT checked !!!!!!!!"
else
	$(CARGO) build -p mre-model --no-default-features --target $(THUMB)
	$(CARGO) build -p mre-control --no-default-features --target $(THUMB)
endif

# The main job: the El Centro comparison with the bundled data.
main:
	$(CARGO) run --release -p mre-sim -- compare --out out/compare

# The Python module: build `mre` into a virtual environment and run its pytest suite
# (crates/mre-py/tests). The CLI-equality tests call the debug `mre-sim` binary; mypy checks
# the stubs (stubtest).
PY_VENV ?= target/py-venv
PYTHON ?= python3

py-test:
	test -x $(PY_VENV)/bin/python || $(PYTHON) -m venv $(PY_VENV)
	$(PY_VENV)/bin/python -m pip install --quiet --disable-pip-version-check numpy pytest matplotlib pandas mypy
	$(PY_VENV)/bin/python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps ./crates/mre-py
	$(CARGO) build -p mre-sim
	MRE_SIM_BIN=$(CURDIR)/target/debug/mre-sim MPLBACKEND=Agg $(PY_VENV)/bin/python -m pytest crates/mre-py/tests -q

# Peer comparison (BENCHMARKS.md): the exported El Centro MPC QPs against OSQP, the NN against
# numpy, LM training against scipy, side-by-side tables. Reuses the py-test environment if it
# exists; the script itself installs nothing. PEERS_ARGS passes options (e.g. --duration 10).
PEERS_ARGS ?=

bench-peers:
	test -x $(PY_VENV)/bin/python || $(PYTHON) -m venv $(PY_VENV)
	$(PY_VENV)/bin/python -m pip install --quiet --disable-pip-version-check numpy scipy osqp
	$(CARGO) build --release -p mre-sim -p mre-benches --bin mre-sim --bin mre-peers
	$(PY_VENV)/bin/python benches/peers/peers.py --json target/peers/results.json $(PEERS_ARGS)

# Regenerates the shipped network byte for byte: campaign (seed 1), LM training (seed 6),
# and the compiled-in constants.
.PHONY: nn-weights
nn-weights:
	$(CARGO) build --release -p mre-sim
	target/release/mre-sim campaign --out target/campaign --seed 1
	target/release/mre-sim train --data target/campaign/inverse.csv --out data/nn_inverse.json --seed 6 --quiet
	target/release/mre-sim gen-weights --weights data/nn_inverse.json --out crates/mre-control/src/nn/default_weights.rs

# Coverage-guided fuzzing of every parser (fuzz/README.md): libFuzzer through cargo-fuzz, on
# the stable toolchain with RUSTC_BOOTSTRAP=1 (the sanitizer flags are nightly-only options;
# no nightly can be fetched on a fresh machine). FUZZ_TIME seconds per target; each target
# asserts no panic, and libFuzzer's -rss_limit_mb / -malloc_limit_mb make an unbounded
# allocation a crash. New inputs go to fuzz/corpus/<target> (not committed); fuzz/seeds are
# the committed starting points. `make fuzz-smoke` (CI) runs each target for a few seconds.
FUZZ_TARGETS := at2 csv_record config_toml params weights_json campaign_csv
FUZZ_TIME ?= 300
FUZZ_FLAGS ?= -rss_limit_mb=2048 -malloc_limit_mb=512 -timeout=10
FUZZ_CARGO := cd fuzz && RUSTC_BOOTSTRAP=1 $(CARGO) fuzz
# Build profile flag: empty (release, for real runs) or --dev (the smoke: builds from scratch
# in under two minutes on two cores, against about fifteen for release with ASan).
FUZZ_PROFILE ?=

.PHONY: fuzz fuzz-build fuzz-smoke

fuzz-build:
	$(FUZZ_CARGO) build -a $(FUZZ_PROFILE)

fuzz: fuzz-build
	@set -e; for t in $(FUZZ_TARGETS); do \
	  mkdir -p fuzz/corpus/$$t; \
	  echo "== fuzz $$t ($(FUZZ_TIME) s)"; \
	  if ! ( $(FUZZ_CARGO) run -a $(FUZZ_PROFILE) $$t corpus/$$t seeds/$$t -- -max_total_time=$(FUZZ_TIME) $(FUZZ_FLAGS) > target/fuzz-$$t.log 2>&1 ); then \
	    tail -n 40 fuzz/target/fuzz-$$t.log; echo "!!! fuzz target $$t FAILED (log fuzz/target/fuzz-$$t.log)"; exit 1; \
	  fi; \
	  grep -E "^#[0-9]+.*(DONE|pulse)|^Done [0-9]+ runs" fuzz/target/fuzz-$$t.log | tail -n 2; \
	done

fuzz-smoke:
	$(MAKE) fuzz FUZZ_TIME=$(or $(FUZZ_SMOKE_TIME),5) FUZZ_PROFILE=--dev
