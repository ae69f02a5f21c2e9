# The project's checks. `make test` is what CI runs (via .ci/run).
CARGO ?= cargo
THUMB := thumbv7em-none-eabihf

.PHONY: test fmt clippy layout unit thumb main py-test py-sdist bench-peers browser-check bound-suite bound-figure planar-figure peak-figure

test: fmt clippy layout unit thumb py-test

fmt:
	$(CARGO) fmt --all -- --check

clippy:
	$(CARGO) clippy --workspace --all-targets -- -D warnings

unit:
	$(CARGO) test --workspace

# The layout's promises (issue 10): the Python extension pulls in no CLI or plotting crate,
# and mre-control without default features has neither std nor a QP solver. Issue 20: no
# module imports one that imports it back, in any crate or the Python package
# (tools/module_cycles.py).
layout:
	@! $(CARGO) tree -p mre-py -e normal --prefix none | grep -E '^(clap|indicatif|plotters|anyhow) ' \
	  || { echo "mre-py depends on a CLI/plotting crate"; exit 1; }
	@! $(CARGO) tree -p mre-control --no-default-features -e normal --prefix none | grep -E '^clarabel ' \
	  || { echo "mre-control without default features pulls in clarabel"; exit 1; }
	@echo "layout: mre-py has no clap/indicatif/plotters/anyhow; mre-control (no_std) has no clarabel"
	@$(PYTHON) tools/module_cycles.py .

# The no_std crates must link into Cortex-M4F firmware. If the target is missing
# (SKIP_THUMB=1, set by .ci/run when `rustup target add` failed), say so loudly.
thumb:
ifeq ($(SKIP_THUMB),1)
	@echo "!!!!!!!! WARNING: $(THUMB) target unavailable: the no_std firmware build was NOT checked !!!!!!!!"
else
	$(CARGO) build -p mre-model --no-default-features --target $(THUMB)
	$(CARGO) build -p mre-control --no-default-features --target $(THUMB)
	$(CARGO) build -p mre-ffi --target $(THUMB)
endif

# The main job: the El Centro comparison with the bundled data.
main:
	$(CARGO) run --release -p mre-sim -- compare --out out/compare

# The physical limit over the held-out suite (issue 22, DESIGN §12): clairvoyant-j1/-j2/-mix
# rows for every record and level and the gap closed of every controller; bounds are cached in
# $(BOUND_OUT)/bound-cache, so a rerun recomputes only what changed. BOUND_TIME is the wall
# time per start and stage of each bound (s).
BOUND_OUT ?= out/bound-suite
BOUND_TIME ?= 4
BOUND_THREADS ?= 2

bound-suite:
	$(CARGO) run --release -p mre-sim -- suite --set held-out --bound \
		--bound-max-time $(BOUND_TIME) --threads $(BOUND_THREADS) --out $(BOUND_OUT)

# The figure of the physical limit (issue 22): El Centro x1.0, the J2-best constant current,
# sliding-mode and the clairvoyant J2 and J1 schedules, currents and top-floor accelerations,
# into docs/figures/bound_elcentro.svg. FIGURE_TIME is the wall time per start and stage (s):
# the bounds stop on it, so the figure's ratios depend on the machine's speed and load.
FIGURE_TIME ?= 20

bound-figure:
	$(CARGO) run --release -p mre-sim -- bound-figure --record elcentro --scale 1.0 \
		--controller sliding-mode --objectives j2,j1 --starts best-constant,sliding-mode \
		--max-time $(FIGURE_TIME) --out docs/figures/bound_elcentro.svg

# The planar figure (issue 24): elcentro-pair at 0.2 g, θ(t) of the top floor and the corner
# accelerations, the best constant pad pair by J1 corner vs a pad law (PLANAR_CONTROLLER).
PLANAR_CONTROLLER ?= sliding-mode
planar-figure:
	$(CARGO) run --release -p mre-sim -- planar-figure --record elcentro-pair --pga 0.2 \
		--controller $(PLANAR_CONTROLLER) --out docs/figures/planar_theta.svg

# The peak window of issue 26: El Centro x1.0, mpc-nn before the current floor (stroke guard
# only) and after it, nmpc and the clairvoyant J1 schedule; stroke, isolator force, current and
# floor-1 acceleration into docs/figures/peak_window_elcentro.svg, the samples drawn into
# $(PEAK_CSV). The J1 bound is computed here with PEAK_BOUND_TIME s per start and stage (its
# answer then depends on the machine's speed and load), or read from PEAK_SCHEDULE, a
# schedule.csv of `mre-sim bound --objective j1 --record elcentro --scale 1.0`.
PEAK_BOUND_TIME ?= 20
PEAK_SCHEDULE ?=
PEAK_CSV ?= out/peak-figure/peak_window_elcentro.csv

peak-figure:
	$(CARGO) run --release -p mre-sim -- peak-figure --record elcentro --scale 1.0 \
		$(if $(PEAK_SCHEDULE),--bound-schedule $(PEAK_SCHEDULE),--bound-max-time $(PEAK_BOUND_TIME)) \
		--out docs/figures/peak_window_elcentro.svg --csv $(PEAK_CSV)

# The reports in a real browser (issue 23, DESIGN §15): a 20 s compare, a 2-record suite and a
# 10 s bound (two starts, 30 iterations each), each report.html loaded from its file in
# headless chromium (DevTools over a pipe): no console error, no fetch, every figure drawn with
# a non-zero size, the tables equal to table.csv / suite.csv / bound.csv, starts.csv; first the checker must reject planted defects in a copy (--self-test).
# Screenshots go to $(BROWSER_OUT)/screenshots.
# It runs the debug binary of $(SIM_BUILD) (below): the reports are the same numbers in every
# profile, the three runs take about 4 s in it, and after `make test` it is already built
# (a release build of its own cost CI about 2 min).
BROWSER_OUT ?= target/browser-check

browser-check:
	$(CARGO) $(SIM_BUILD)
	$(SIM_BIN) compare --duration 20 --quiet --out $(BROWSER_OUT)/compare > /dev/null
	$(SIM_BIN) suite --records elcentro,sylmar-090 --levels 0.2 \
	  --controllers mpc-nn,lyapunov --quiet --out $(BROWSER_OUT)/suite > /dev/null
	$(SIM_BIN) bound --duration 10 --starts best-constant,lyapunov --max-iter 30 \
	  --quiet --out $(BROWSER_OUT)/bound > /dev/null
	python3 tests/browser/check_reports.py --self-test \
	  $(BROWSER_OUT)/compare/report.html $(BROWSER_OUT)/suite/report.html \
	  $(BROWSER_OUT)/bound/report.html \
	  --screenshots $(BROWSER_OUT)/screenshots

# The Python module: build `mre` into a virtual environment and run its pytest suite
# (crates/mre-py/tests). The CLI-equality tests call the debug `mre-sim` binary; mypy checks
# the stubs (stubtest).
PY_VENV ?= target/py-venv
PYTHON ?= python3

# The debug `mre-sim` of py-test and browser-check, built by the same command as `make unit`'s
# test binaries: `cargo test --workspace` unifies the features of every member and of the
# dev-dependencies, so a `cargo build -p mre-sim` after it rebuilt mre-sim and most of its
# dependencies under other features (2 min 15 s in CI). After `make unit` this is a no-op;
# alone it builds the workspace's tests too.
SIM_BUILD ?= test --workspace --no-run
SIM_BIN := $(CURDIR)/target/debug/mre-sim

py-test:
	test -x $(PY_VENV)/bin/python || $(PYTHON) -m venv $(PY_VENV)
	$(PY_VENV)/bin/python -m pip install --quiet --disable-pip-version-check numpy pytest matplotlib pandas mypy maturin tqdm "dask[distributed]"
	$(PY_VENV)/bin/python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps ./crates/mre-py
	$(CARGO) $(SIM_BUILD)
	MRE_SIM_BIN=$(SIM_BIN) MPLBACKEND=Agg $(PY_VENV)/bin/python -m pytest crates/mre-py/tests -q

# The source distribution (issue 16 §1): `maturin sdist`, then `pip install` of the .tar.gz in
# a fresh virtual environment (a release build from the sdist alone: several minutes on two
# cores, hence not in py-test), then the main job and every bundled record from it, run
# outside the repository so that nothing but the installed package is used.
# The build from the sdist shares this repository's target dir (PY_SDIST_TARGET): the
# crates.io dependencies, compiled from the same registry sources at the same locked versions,
# profile and features by py-test's wheel build, are reused; the project's own crates have the
# sdist's paths; they are compiled again from the sdist's sources because their fingerprints
# are deleted first (maturin sets every file in the sdist to one fixed old mtime, so a
# previous sdist build's artifacts would otherwise count as fresh after a source change).
# Empty PY_SDIST_TARGET: pip's own temporary target dir, everything compiled from scratch.
PY_SDIST := target/py-sdist
PY_SDIST_TARGET ?= $(CURDIR)/target

py-sdist:
	rm -rf $(PY_SDIST) && mkdir -p $(PY_SDIST)
	test -x $(PY_VENV)/bin/python || $(PYTHON) -m venv $(PY_VENV)
	$(PY_VENV)/bin/python -m pip install --quiet --disable-pip-version-check maturin
	$(PY_VENV)/bin/maturin sdist --manifest-path crates/mre-py/Cargo.toml --out $(PY_SDIST)
	$(PYTHON) -m venv $(PY_SDIST)/venv
	$(PY_SDIST)/venv/bin/python -m pip install --quiet --disable-pip-version-check numpy
	$(if $(PY_SDIST_TARGET),rm -rf $(PY_SDIST_TARGET)/release/.fingerprint/mre-*)
	@start=$$(date +%s); \
	  $(if $(PY_SDIST_TARGET),CARGO_TARGET_DIR=$(PY_SDIST_TARGET)) $(PY_SDIST)/venv/bin/python -m pip install --quiet --disable-pip-version-check $(PY_SDIST)/mre-*.tar.gz \
	  && echo "== sdist built and installed in $$(( $$(date +%s) - start )) s"
	cd /tmp && $(CURDIR)/$(PY_SDIST)/venv/bin/python $(CURDIR)/crates/mre-py/tests/sdist_smoke.py

# Peer comparison (BENCHMARKS.md): the exported El Centro MPC QPs against OSQP, the NN against
# numpy, LM training against scipy, side-by-side tables. Reuses the py-test environment if it
# exists; the script itself installs nothing. PEERS_ARGS passes options (e.g. --duration 10).
PEERS_ARGS ?=

bench-peers:
	test -x $(PY_VENV)/bin/python || $(PYTHON) -m venv $(PY_VENV)
	$(PY_VENV)/bin/python -m pip install --quiet --disable-pip-version-check numpy scipy osqp
	$(CARGO) build --release -p mre-sim -p mre-benches --bin mre-sim --bin mre-peers
	$(PY_VENV)/bin/python benches/peers/peers.py --json target/peers/results.json $(PEERS_ARGS)

# Regenerates the shipped network byte for byte (issue 12): the wide campaign (seed 1), one LM
# training per seed 1..10 on the whole-test split (training / early stopping / test), the seed
# with the lowest early-stopping error stored, the per-seed table in data/nn_training/, and the
# compiled-in constants. About 5 min on 2 cores.
.PHONY: nn-weights nn-weights-wide
# The shipped network: the article-sized campaign, ten seeds on its whole-test split, the best
# early-stopping seed (README "Network"; chosen over the wide one in the loop, on the tuning
# records).
nn-weights:
	$(CARGO) build --release -p mre-sim
	target/release/mre-sim campaign --preset article --out target/campaign-article --seed 1
	target/release/mre-sim train --data target/campaign-article/inverse.csv --out data/nn_inverse.json --seeds 1..10 --report data/nn_training --quiet
	target/release/mre-sim gen-weights --weights data/nn_inverse.json --out crates/mre-control/src/nn/default_weights.rs

# The alternative network on the wide campaign (strokes to 15 mm), selectable with
# `[controllers.nn] weights = "data/nn_inverse_wide.json"`.
nn-weights-wide:
	$(CARGO) build --release -p mre-sim
	target/release/mre-sim campaign --preset wide --out target/campaign-wide --seed 1
	target/release/mre-sim train --data target/campaign-wide/inverse.csv --out data/nn_inverse_wide.json --seeds 1..10 --report data/nn_training_wide --quiet

# ---- Firmware (README "Firmware") -------------------------------------------------------
# firmware/qemu-m4f is its own workspace (target thumbv7em-none-eabihf, QEMU runner, LTO,
# panic = abort). `make firmware`: builds the demo and the controller-only firmware of both
# controllers (mpc-nn: demo, controller-only; nmpc: nmpc-demo, nmpc-only; its fast variant:
# nmpc-fast-demo), builds them again
# with the panic handler as an undefined symbol (links only if no panic is reachable), runs
# them on QEMU mps2-an386, requires each demo's summary and hash to be the committed ones
# (expected-summary.txt, expected-summary-nmpc.txt), runs the host twins (same no_std code:
# the same summary and hash; mpc-nn with std and nmpc in f64: within the stated tolerances)
# and checks the budgets (and reports nmpc's issue targets, met or missed).
FW := firmware/qemu-m4f
FW_BIN := $(FW)/target/thumbv7em-none-eabihf/release
FW_OUT := target/firmware
HOST_TRIPLE := $(shell rustc -vV | sed -n 's/host: //p')
QEMU := qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -icount shift=0 -semihosting-config enable=on,target=native -kernel

.PHONY: firmware firmware-build firmware-run firmware-host firmware-bless ffi-header ffi-header-check ffi-c

firmware: firmware-build firmware-run firmware-host
	python3 firmware/check_budgets.py firmware/budgets.toml demo $(FW_BIN)/demo $(FW_OUT)/demo.out controller $(FW_BIN)/controller-only $(FW_OUT)/controller.out \
	  nmpc_demo $(FW_BIN)/nmpc-demo $(FW_OUT)/nmpc-demo.out nmpc_controller $(FW_BIN)/nmpc-only $(FW_OUT)/nmpc-controller.out \
	  nmpc_fast_demo $(FW_BIN)/nmpc-fast-demo $(FW_OUT)/nmpc-fast-demo.out

firmware-build:
	cd $(FW) && $(CARGO) build --release --bins --features no-panic
	@echo "== no-panic builds linked: no panic is reachable from construction or step"
	cd $(FW) && $(CARGO) build --release --bins

firmware-run: firmware-build
	mkdir -p $(FW_OUT)
	$(QEMU) $(FW_BIN)/demo | tee $(FW_OUT)/demo.out
	$(QEMU) $(FW_BIN)/controller-only | tee $(FW_OUT)/controller.out
	head -n $$(wc -l < $(FW)/expected-summary.txt) $(FW_OUT)/demo.out | diff -u $(FW)/expected-summary.txt - \
	  || { echo "!!! the MCU's summary/hash differs from $(FW)/expected-summary.txt (make firmware-bless after a deliberate change)"; exit 1; }
	@echo "== MCU summary and hash identical to $(FW)/expected-summary.txt"
	$(QEMU) $(FW_BIN)/nmpc-demo | tee $(FW_OUT)/nmpc-demo.out
	$(QEMU) $(FW_BIN)/nmpc-only | tee $(FW_OUT)/nmpc-controller.out
	head -n $$(wc -l < $(FW)/expected-summary-nmpc.txt) $(FW_OUT)/nmpc-demo.out | diff -u $(FW)/expected-summary-nmpc.txt - \
	  || { echo "!!! the MCU's nmpc summary/hash differs from $(FW)/expected-summary-nmpc.txt (make firmware-bless after a deliberate change)"; exit 1; }
	@echo "== MCU nmpc summary and hash identical to $(FW)/expected-summary-nmpc.txt"
	$(QEMU) $(FW_BIN)/nmpc-fast-demo | tee $(FW_OUT)/nmpc-fast-demo.out
	head -n $$(wc -l < $(FW)/expected-summary-nmpc-fast.txt) $(FW_OUT)/nmpc-fast-demo.out | diff -u $(FW)/expected-summary-nmpc-fast.txt - \
	  || { echo "!!! the MCU's fast nmpc summary/hash differs from $(FW)/expected-summary-nmpc-fast.txt (make firmware-bless after a deliberate change)"; exit 1; }
	@echo "== MCU fast nmpc summary and hash identical to $(FW)/expected-summary-nmpc-fast.txt"

firmware-host:
	cd $(FW) && $(CARGO) test --release --target $(HOST_TRIPLE) -- --nocapture
	cd $(FW) && $(CARGO) test --release --target $(HOST_TRIPLE) --features std -- --nocapture

firmware-bless: firmware-build
	mkdir -p $(FW_OUT)
	$(QEMU) $(FW_BIN)/demo > $(FW_OUT)/demo.out
	head -n 7 $(FW_OUT)/demo.out > $(FW)/expected-summary.txt
	cat $(FW)/expected-summary.txt
	$(QEMU) $(FW_BIN)/nmpc-demo > $(FW_OUT)/nmpc-demo.out
	head -n 7 $(FW_OUT)/nmpc-demo.out > $(FW)/expected-summary-nmpc.txt
	cat $(FW)/expected-summary-nmpc.txt
	$(QEMU) $(FW_BIN)/nmpc-fast-demo > $(FW_OUT)/nmpc-fast-demo.out
	head -n 7 $(FW_OUT)/nmpc-fast-demo.out > $(FW)/expected-summary-nmpc-fast.txt
	cat $(FW)/expected-summary-nmpc-fast.txt

# The C API: header generation and its check, the C example on QEMU and the host C test.
FFI := crates/mre-ffi
FFI_OUT := target/ffi-c
ARM_CFLAGS := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2 -ffp-contract=off -ffunction-sections -fdata-sections -std=c11 -Wall -Wextra -Werror

ffi-header:
	cbindgen --config $(FFI)/cbindgen.toml --crate mre-ffi --output $(FFI)/include/mre.h --quiet

ffi-header-check:
	mkdir -p $(FFI_OUT)
	cbindgen --config $(FFI)/cbindgen.toml --crate mre-ffi --output $(FFI_OUT)/mre.h --quiet
	diff -u $(FFI)/include/mre.h $(FFI_OUT)/mre.h || { echo "!!! $(FFI)/include/mre.h is stale: run make ffi-header"; exit 1; }
	@echo "== include/mre.h is what cbindgen generates"

ffi-c:
	mkdir -p $(FFI_OUT)
	$(CARGO) build -p mre-ffi --release --target $(THUMB)
	$(CARGO) build -p mre-ffi
	$(FFI)/examples/c/gen_record.sh data/elcentro/RSN6_IMPVALL.I_I-ELC180-hor1.AT2 > $(FFI_OUT)/elcentro.h
	arm-none-eabi-gcc $(ARM_CFLAGS) -I$(FFI)/include -I$(FFI_OUT) $(FFI)/examples/c/qemu_demo.c $(FFI)/examples/c/startup.c \
	  -T $(FFI)/examples/c/mps2-an386.ld -Wl,--gc-sections -Wl,--no-warn-rwx-segments --specs=rdimon.specs \
	  target/$(THUMB)/release/libmre_ffi.a -lm -o $(FFI_OUT)/qemu_demo.elf
	qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -semihosting-config enable=on,target=native -kernel $(FFI_OUT)/qemu_demo.elf | tee $(FFI_OUT)/qemu_demo.out
	grep -qx "$$(grep '^hash=' $(FW)/expected-summary.txt)" $(FFI_OUT)/qemu_demo.out \
	  || { echo "!!! the C example's hash differs from the Rust firmware's ($(FW)/expected-summary.txt)"; exit 1; }
	@echo "== C example on QEMU: same hash as the Rust firmware"
	arm-none-eabi-gcc $(ARM_CFLAGS) -DMRE_DEMO_NMPC -I$(FFI)/include -I$(FFI_OUT) $(FFI)/examples/c/qemu_demo.c $(FFI)/examples/c/startup.c \
	  -T $(FFI)/examples/c/mps2-an386.ld -Wl,--gc-sections -Wl,--no-warn-rwx-segments --specs=rdimon.specs \
	  target/$(THUMB)/release/libmre_ffi.a -lm -o $(FFI_OUT)/qemu_demo_nmpc.elf
	qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -semihosting-config enable=on,target=native -kernel $(FFI_OUT)/qemu_demo_nmpc.elf | tee $(FFI_OUT)/qemu_demo_nmpc.out
	grep -qx "$$(grep '^hash=' $(FW)/expected-summary-nmpc.txt)" $(FFI_OUT)/qemu_demo_nmpc.out \
	  || { echo "!!! the C nmpc example's hash differs from the Rust nmpc firmware's ($(FW)/expected-summary-nmpc.txt)"; exit 1; }
	@echo "== C nmpc example on QEMU: same hash as the Rust nmpc firmware"
	cc -std=c11 -O2 -Wall -Wextra -Werror -I$(FFI)/include $(FFI)/tests/c/test_host.c target/debug/libmre_ffi.a -lpthread -ldl -lm -o $(FFI_OUT)/test_host
	$(FFI_OUT)/test_host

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

.PHONY: fuzz fuzz-build fuzz-smoke fuzz-long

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

# The long campaign (issue 21): every target runs FUZZ_RUNS executions (default 10^7) with no
# time limit, release build with ASan. Hours per target on two shared cores: not part of CI
# (the smoke above is); run it with `nohup make fuzz-long &` on an idle machine.
FUZZ_RUNS ?= 10000000

fuzz-long: fuzz-build
	@set -e; for t in $(FUZZ_TARGETS); do \
	  mkdir -p fuzz/corpus/$$t; \
	  echo "== fuzz $$t ($(FUZZ_RUNS) executions)"; \
	  if ! ( $(FUZZ_CARGO) run -a $(FUZZ_PROFILE) $$t corpus/$$t seeds/$$t -- -runs=$(FUZZ_RUNS) $(FUZZ_FLAGS) > target/fuzz-long-$$t.log 2>&1 ); then \
	    tail -n 40 fuzz/target/fuzz-long-$$t.log; echo "!!! fuzz target $$t FAILED (log fuzz/target/fuzz-long-$$t.log)"; exit 1; \
	  fi; \
	  grep -E "^Done [0-9]+ runs" fuzz/target/fuzz-long-$$t.log | tail -n 1; \
	done
