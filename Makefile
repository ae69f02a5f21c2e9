# The project's checks. `make test` is what CI runs (via .ci/run).
CARGO ?= cargo
THUMB := thumbv7em-none-eabihf

.PHONY: test fmt clippy layout unit thumb main py-test bench-peers

test: fmt clippy layout unit thumb py-test

fmt:
	$(CARGO) fmt --all -- --check

clippy:
	$(CARGO) clippy --workspace --all-targets -- -D warnings

unit:
	$(CARGO) test --workspace

# The layout's promises (issue 10): the Python extension pulls in no CLI or plotting crate,
# and mre-control without default features has neither std nor a QP solver.
layout:
	@! $(CARGO) tree -p mre-py -e normal --prefix none | grep -E '^(clap|indicatif|plotters|anyhow) ' \
	  || { echo "mre-py depends on a CLI/plotting crate"; exit 1; }
	@! $(CARGO) tree -p mre-control --no-default-features -e normal --prefix none | grep -E '^clarabel ' \
	  || { echo "mre-control without default features pulls in clarabel"; exit 1; }
	@echo "layout: mre-py has no clap/indicatif/plotters/anyhow; mre-control (no_std) has no clarabel"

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
