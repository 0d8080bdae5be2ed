#!/usr/bin/env bash
# Memory checks of both FMUs under valgrind memcheck (run by scripts/test.sh after packaging):
#
# 1. `lugre-servo soak` (src/soak.rs) natively: the 30 s co-simulation of case V from the packaged .fmu files,
#    10,000 instantiate/setup/init/doStep/free cycles of each FMU and 10,000 model-exchange
#    lifetimes (init, event iteration, ten integrator steps) with the binary kept loaded, and
#    1,000 with it loaded and unloaded every cycle; fails if the resident set grows by more
#    than 1 MiB between the readings.
# 2. The same under valgrind (full co-simulation, 1,000 cycles of each kind: memcheck judges each
#    allocation, not their number, and a controller cycle costs 6 ms there; 20 load/unload cycles, each of
#    which makes valgrind read the FMU binary's debug information again): any memcheck error or
#    definitely lost block fails. RSS is valgrind's own there: printed, not judged.
# 3. The FMI 3.0 layer's test (tests/fmi3_abi.rs: refusals, FMU states, 50 instance cycles that
#    leave their states to fmi3FreeInstance) under valgrind: any memcheck error or definitely
#    lost block fails; its hostile-input fuzz test (tests/fuzz_fmi3.rs), 24 cases per FMU and
#    24 model-exchange sequences of the plant; and the FMI 3.0 model-exchange test of both FMUs
#    (tests/fmi3_me.rs) but the plant's two long loops, native only: the 200,000-evaluation
#    no-allocation loop and the 23 s RODAS4 master run twice (~80 s and ~65 s under valgrind
#    with the debug test build), whose calls the other tests of the file make too.
# 4. The hostile-input fuzz test (tests/fuzz_abi.rs) under valgrind for 24 cases per FMU: invalid
#    reads or writes behind the pointer guards of the C ABI would show here.
# 5. The plant's model-exchange test (tests/plant_me.rs) under valgrind: a model-exchange
#    master over 23 s through the C functions, the directional derivative, the call-order and
#    argument errors and the FMU states of model exchange; and the controller's
#    (tests/controller_me.rs) but its closed loop (native only): the dependency probe over every
#    case, FMU states, refusals. Any memcheck error or definitely lost block fails.
#
# No suppression file: the only non-definite report (the main thread's handle in Rust's std,
# "possibly lost") does not fail the run. Usage: scripts/valgrind.sh [FMU_DIR] (default
# target/fmu, as `cargo run --release -- package` writes it).
set -euo pipefail
cd "$(dirname "$0")/.."
fmu_dir=${1:-target/fmu}
[ -f "$fmu_dir/LuGreMover.fmu" ] || cargo run --release --locked -- package --out "$fmu_dir"

cargo build --release --locked
soak="target/release/lugre-servo soak"

echo "valgrind.sh: soak, native"
$soak --fmu-dir "$fmu_dir" --t-end 30 --cycles 10000 --load-cycles 1000

echo "valgrind.sh: soak under valgrind memcheck"
valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
  $soak --fmu-dir "$fmu_dir" --t-end 30 --cycles 1000 --load-cycles 20 --rss-limit-kib 0

echo "valgrind.sh: fmi3_abi (the FMI 3.0 layer) under valgrind memcheck"
CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite -q" \
  cargo test --release --locked --test fmi3_abi
CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="valgrind --error-exitcode=1 --leak-check=no -q" \
  PROPTEST_CASES=${VALGRIND_FUZZ_CASES:-24} cargo test --release --locked --test fuzz_fmi3
CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite -q" \
  cargo test --release --locked --test fmi3_me -- --skip the_integrators_path_does_not_allocate \
  --skip fmi3_model_exchange_is_fmi2_model_exchange_bit_for_bit

echo "valgrind.sh: fuzz_abi under valgrind memcheck"
CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="valgrind --error-exitcode=1 --leak-check=no -q" \
  PROPTEST_CASES=${VALGRIND_FUZZ_CASES:-24} FUZZ_CALL_BUDGET=120 \
  cargo test --release --locked --test fuzz_abi -- --nocapture hostile

echo "valgrind.sh: plant_me and controller_me (model exchange) under valgrind memcheck"
CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite -q" \
  cargo test --release --locked --test plant_me
CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite -q" \
  cargo test --release --locked --test controller_me -- --skip the_closed_loop
