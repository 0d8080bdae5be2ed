#!/usr/bin/env bash
# A Monte Carlo study or sweep of the closed loop, from a fresh machine: set-up, the release
# runner and the packaged FMUs, then the study driver (python -m lugre_study; `--help` lists its
# commands). Example: scripts/study.sh run study/examples/friction_load.toml --dask-local 2
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh >&2
cargo build --release --locked >&2
cargo run --release --locked -- package >&2
PYTHONPATH="$PWD/study${PYTHONPATH:+:$PYTHONPATH}" exec fmpy-checks/.venv/bin/python -m lugre_study "$@"
