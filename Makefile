# One command runs every check: `make test`. CI (.ci/run) calls exactly this.
CARGO ?= cargo

.PHONY: test check fmt lint unit render doc

test: fmt lint unit doc

fmt:
	$(CARGO) fmt --all -- --check

lint:
	$(CARGO) clippy --workspace --all-targets -- -D warnings

unit:
	$(CARGO) test --workspace

doc:
	RUSTDOCFLAGS=-Dwarnings $(CARGO) doc --workspace --no-deps

# Renders the default scene (the lecture's room) to render.png.
render:
	$(CARGO) run --release -- render
