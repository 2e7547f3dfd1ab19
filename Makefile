# One command runs every check: `make test`. CI (.ci/run) calls exactly this.
CARGO ?= cargo

.PHONY: test check fmt lint unit render doc browser python service

test: fmt lint unit doc python browser service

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

# `litpipe serve --api` under load and faults for 20 s (32 connections, good and bad requests,
# slow clients, disconnects; status codes, memory, counts back to rest). Uses the test
# profile's binary that `make unit` builds. A longer run: scripts/load-test.py --seconds 300.
service:
	$(CARGO) test --workspace --no-run
	python3 scripts/load-test.py --bin target/debug/litpipe --seconds 20

# Renders the default scene (the lecture's room) to render.png.
render:
	$(CARGO) run --release -- render
