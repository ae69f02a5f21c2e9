# The project's checks. `make test` is what CI runs (via .ci/run).
CARGO ?= cargo
THUMB := thumbv7em-none-eabihf

.PHONY: test fmt clippy unit thumb main

test: fmt clippy unit thumb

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
	$(CARGO) run --release -p mre-sim -- run --controller passive --current 0
