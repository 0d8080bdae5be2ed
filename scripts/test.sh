#!/usr/bin/env bash
# Every test of the project, from a fresh machine: set-up, formatting and lints, the Rust unit and
# integration tests (which package the FMUs themselves), then the fmpy checks on the packaged FMUs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh

cargo fmt --all -- --check
cargo clippy --workspace --all-targets --locked -- -D warnings
cargo test --workspace --locked
cargo run --release --locked -- package
fmpy-checks/.venv/bin/python -m pytest -q fmpy-checks
