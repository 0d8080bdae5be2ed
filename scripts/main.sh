#!/usr/bin/env bash
# The main job, from a fresh machine: set-up, then package both FMUs into target/fmu/ and
# co-simulate the paper's scenario (all six cases) into target/paper/: CSV per case, summary,
# co-simulation vs continuous loop, figures and report.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo run --release --locked -- paper "$@"
