#!/usr/bin/env bash
# Every test of the project, from a fresh machine: set-up, formatting and lints, the Rust unit and
# integration tests (which package the FMUs themselves), then the fmpy checks on the packaged FMUs.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each stage's wall time, so that a slow CI run says where the time went.
stage() { # name, command...
  local name=$1 start=$SECONDS; shift
  "$@"
  echo "test.sh: $name took $((SECONDS - start)) s (total $SECONDS s)"
}
stage setup scripts/setup.sh

stage fmt cargo fmt --all -- --check
stage clippy cargo clippy --workspace --all-targets --locked -- -D warnings
# --no-fail-fast: one run reports every failing test binary, not only the first. --release: the
# dependency graph is then compiled once for the tests, the packaging and the tools below (a
# debug graph as well cost about 3 minutes more), and the tests drive optimized code as users do.
stage cargo-test cargo test --workspace --release --locked --no-fail-fast
stage package cargo run --release --locked -- package
# The pages: every relative link and anchor, then every bash, python and rust block run as a
# reader runs it (scripts/docs_check.py; docs/testing.md says how a block is marked no-ci).
stage docs-links sh -c 'fmpy-checks/.venv/bin/python -m pytest -q scripts/test_docs_check.py && fmpy-checks/.venv/bin/python scripts/docs_check.py links'
stage docs-examples fmpy-checks/.venv/bin/python scripts/docs_check.py examples
# The Windows and aarch64 binaries run (wine, qemu-user) by the project's platform master against
# linux64, the FMU state across platforms, and the FMI Cross-Check bundle.
stage platforms scripts/platforms.sh
# valgrind memcheck of the packaged FMUs (co-simulation, instance cycles, RSS) and of the fuzz test.
stage valgrind scripts/valgrind.sh target/fmu
# The criterion benches must build; the comparison harness runs in its short mode (figures only,
# it fails on errors, never on speed).
stage bench-build cargo bench -p lugre-perf --no-run --locked
stage bench-compare cargo run --release --locked -p lugre-perf -- bench-compare --short
# The real-time loop as the README's HIL quick start runs it (fixed-cost stepping, 1 s).
stage hil cargo run --release --locked -p lugre-perf -- hil --period 1e-3 --seconds 1 --solver fixed --fixed-substeps 2 --repeats 1
# The study driver: the shipped example spec is accepted (by the descriptions and by the FMUs),
# and the engines' benchmark runs in a short mode (figures only, never judged on speed).
stage study-check env PYTHONPATH=study fmpy-checks/.venv/bin/python -m lugre_study check study/examples/friction_load.toml
stage study-bench env PYTHONPATH=study fmpy-checks/.venv/bin/python -m lugre_study bench --samples 8 --t-end 2 --repeats 1 \
  --out target/study-bench-short.md
stage pytest-fmpy fmpy-checks/.venv/bin/python -m pytest -q fmpy-checks
# Separate runs: the fmpy checks import their conftest by name.
stage pytest-study fmpy-checks/.venv/bin/python -m pytest -q study/tests
