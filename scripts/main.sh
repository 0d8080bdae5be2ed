#!/usr/bin/env bash
# The main job, from a fresh machine: set-up, then build and package both FMUs into target/fmu/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo run --release --locked -- package "$@"
