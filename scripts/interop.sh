#!/usr/bin/env bash
# The FMUs in the reference importer, fmusim of the Modelica Association's Reference-FMUs, run
# from the packaged archives (target/fmu/):
#
# 1. each FMU alone with fmusim's default settings (its default experiment: 0-30 s, h = 1 ms);
# 2. each with the recorded inputs of the paper's case V (target/paper/case5.csv, the project's
#    own co-simulation): the plant under u(t), the controller under x, v, a; the results must
#    match the recorded run: the plant's x, v, z to 1e-6, the controller's states (z_hat,
#    theta1_hat, theta2_hat, M_hat) to 1e-6, and the outputs that feed through from the inputs
#    (the plant's a, the controller's u, e, F_hat, z_m) one sample later (fmusim records them
#    before it sets the inputs of the point, an open-loop replay lags them one sample);
# 3. the same four runs of the FMI 3.0 archives (target/fmu/3.0/): each must match the FMI 2.0
#    run of the same FMU column by column to 1e-12 (the same model code behind both);
# 4. the plant as model exchange (--interface-type me --solver cvode) under the open-loop force
#    profiles, u(t_k) held as the co-simulation holds it: x within 1e-6 m of the project's
#    co-simulation of the same profile (`open-loop`), the load steps at exactly 10 s and 20 s
#    (time events); and the same runs of the FMI 3.0 plant's model exchange, each also equal to
#    its FMI 2.0 twin to 1e-12 (the same model code, the same solver settings);
# 5. the controller as model exchange (--solver cvode), alone, in case V and in case VI (its
#    calibration ending at 5.005 s, a time event between two input events), each under x, v, a
#    of the paper's co-simulation of its case (target/paper/case5.csv, case6.csv) held over
#    10 ms for 10 s (interop.py me-controller-inputs says why held): every output equal to
#    fmpy's model exchange of the same controller under the same file (simulate_fmu, CVode) to
#    1e-9 of its largest value, the time event recorded with M_hat = M0 up to it; and the FMI
#    3.0 controller's runs equal to their FMI 2.0 twins to 1e-12.
# 6. the controller's default runs: the FMU alone with its default experiment (0-30 s, 1 ms)
#    and only the case set, every case, both standards, as model exchange with --solver euler
#    and with --solver cvode, and as co-simulation: each must exit with status 0 (fmusim stops
#    at any status but OK) and pass default_runs.py (at 30 s, finite outputs, |u| within the
#    thrust limit, every estimate within its declared min/max).
#
# Every fmusim run must exit with status 0. fmusim is not on any package registry: its path is
# $FMUSIM (point it at your build; CI sets it); its runtime libraries come from apt.
# Usage: scripts/interop.sh [OUT_DIR] (default target/interop).
set -euo pipefail
cd "$(dirname "$0")/.."
fmusim=${FMUSIM:?set FMUSIM to the path of an fmusim build (Reference-FMUs)}
out=${1:-target/interop}
if [ ! -x "$fmusim" ]; then
  echo "interop.sh: no fmusim at $fmusim (set FMUSIM to your build)" >&2
  exit 1
fi
# ldd's output is read whole before grep: with pipefail, `ldd | grep -q` fails now and then
# (grep -q exits at the first match, and ldd, still writing, dies of SIGPIPE).
ldd_out=$(ldd "$fmusim" 2>&1 || true)
if grep -q "not found" <<<"$ldd_out"; then
  echo "interop.sh: installing fmusim's runtime libraries"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq libxml2 libminizip1 libsundials-cvode6 >/dev/null
fi
{ [ -f target/fmu/LuGreMover.fmu ] && [ -f target/fmu/3.0/LuGreMover.fmu ]; } || cargo run --release --locked -- package
{ [ -f target/paper/case5.csv ] && [ -f target/paper/case6.csv ]; } || cargo run --release --locked -- paper
mkdir -p "$out"
py=fmpy-checks/.venv/bin/python
$py fmpy-checks/interop.py inputs target/paper/case5.csv "$out"

sim() { # name, fmu (path below target/fmu, without .fmu), extra args...
  sim_as cs "$@"
}
sim_as() { # interface type, name, fmu, extra args...
  local type=$1 name=$2 fmu=$3; shift 3
  echo "interop.sh: fmusim $name"
  local rc=0
  "$fmusim" --interface-type "$type" --output-file "$out/$name.csv" "$@" "target/fmu/$fmu.fmu" \
    >"$out/$name.log" 2>&1 || rc=$?
  echo "interop.sh: $name exit status $rc"
  tail -3 "$out/$name.log"
  return $rc
}
status=0
sim plant_alone LuGreMover || status=1
sim controller_alone AdaptiveController || status=1
sim plant_case5 LuGreMover --stop-time 30 --output-interval 1e-3 \
  --input-file "$out/plant_inputs.csv" || status=1
sim controller_case5 AdaptiveController --stop-time 30 --output-interval 1e-3 \
  --input-file "$out/controller_inputs.csv" || status=1
$py fmpy-checks/interop.py compare target/paper/case5.csv "$out" || status=1
# FMI 3.0: the same runs, each compared with its FMI 2.0 twin.
sim plant_alone_fmi3 3.0/LuGreMover || status=1
sim controller_alone_fmi3 3.0/AdaptiveController || status=1
sim plant_case5_fmi3 3.0/LuGreMover --stop-time 30 --output-interval 1e-3 \
  --input-file "$out/plant_inputs.csv" || status=1
sim controller_case5_fmi3 3.0/AdaptiveController --stop-time 30 --output-interval 1e-3 \
  --input-file "$out/controller_inputs.csv" || status=1
for run in plant_alone controller_alone plant_case5 controller_case5; do
  $py fmpy-checks/interop.py same "$out/$run.csv" "$out/${run}_fmi3.csv" || status=1
done
# CVode's tolerance: every input step restarts it (see fmpy-checks/test_plant_me.py).
for run in "sine 1e-2 6" "ramp 1e-2 16" "loaded 1e-2 30" "loaded 1e-3 23"; do
  read -r profile h t_end <<<"$run"
  name="plant_me_${profile}_$h"
  cargo run --release --locked --quiet -- open-loop --profile "$profile" --h "$h" --t-end "$t_end" \
    --out "$out/${name}_cs.csv"
  $py fmpy-checks/interop.py me-inputs "$out/${name}_cs.csv" "$out/${name}_inputs.csv"
  sim_as me "$name" LuGreMover --solver cvode --tolerance 1e-11 --stop-time "$t_end" \
    --output-interval "$h" --input-file "$out/${name}_inputs.csv" || status=1
  $py fmpy-checks/interop.py me-compare "$out/${name}_cs.csv" "$out/$name.csv" || status=1
  sim_as me "${name}_fmi3" 3.0/LuGreMover --solver cvode --tolerance 1e-11 --stop-time "$t_end" \
    --output-interval "$h" --input-file "$out/${name}_inputs.csv" || status=1
  $py fmpy-checks/interop.py me-compare "$out/${name}_cs.csv" "$out/${name}_fmi3.csv" || status=1
  $py fmpy-checks/interop.py same "$out/$name.csv" "$out/${name}_fmi3.csv" || status=1
done
# The controller's model exchange; span, interval and tolerance as CTRL_ME_* in interop.py.
for starts in "case 5" "case 6 cal_T 5.005"; do
  read -r -a kv <<<"$starts"
  args=()
  for ((i = 0; i < ${#kv[@]}; i += 2)); do args+=(--start-value "${kv[i]}" "${kv[i + 1]}"); done
  name="controller_me_case${kv[1]}"
  inputs="$out/${name}_inputs.csv"
  $py fmpy-checks/interop.py me-controller-inputs "target/paper/case${kv[1]}.csv" "$inputs"
  for fmu in AdaptiveController 3.0/AdaptiveController; do
    run=$name; [ "$fmu" = AdaptiveController ] || run="${name}_fmi3"
    sim_as me "$run" "$fmu" --solver cvode --tolerance 1e-10 --stop-time 10 --output-interval 1e-2 \
      "${args[@]}" --input-file "$inputs" || status=1
  done
  $py fmpy-checks/interop.py me-controller-compare "$out/$name.csv" "$inputs" "${kv[@]}" \
    || status=1
  $py fmpy-checks/interop.py same "$out/$name.csv" "$out/${name}_fmi3.csv" || status=1
done
# The controller's default runs (README, "The default runs").
for fmu in AdaptiveController 3.0/AdaptiveController; do
  std=fmi2; [ "$fmu" = AdaptiveController ] || std=fmi3
  for case in 1 2 3 4 5 6; do
    for run in "me --solver euler" "me --solver cvode" "cs"; do
      read -r -a how <<<"$run"
      name="default_${std}_case${case}_${how[0]}${how[2]:+_${how[2]}}"
      sim_as "${how[0]}" "$name" "$fmu" "${how[@]:1}" --start-value case "$case" || status=1
      $py fmpy-checks/default_runs.py check "target/fmu/$fmu.fmu" "$out/$name.csv" "fmusim $name" \
        || status=1
    done
  done
done
exit $status
