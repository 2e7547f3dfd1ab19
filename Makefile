# One command runs every check: `make test`. CI (.ci/run) calls exactly this.
CARGO ?= cargo

.PHONY: test check fmt lint unit render doc browser python

test: fmt lint unit doc python browser

fmt:
	$(CARGO) fmt --all -- --check

lint:
	$(CARGO) clippy --workspace --all-targets -- -D warnings

unit:
	$(CARGO) test --workspace

doc:
	RUSTDOCFLAGS=-Dwarnings $(CARGO) doc --workspace --no-deps

# The Python package: builds it into a venv (target/py-venv) and runs its pytest suite.
python:
	bash scripts/test-python.sh

# The browser page in headless Chromium against native renders (installs chromium and
# playwright-core if missing).
browser:
	bash scripts/test-browser.sh

# Renders the default scene (the lecture's room) to render.png.
render:
	$(CARGO) run --release -- render
