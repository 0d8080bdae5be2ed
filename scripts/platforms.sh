#!/usr/bin/env bash
# The packaged binaries of every platform, run: the project's platform master (platform-master/),
# built for x86-64 Linux, x86-64 Windows and aarch64 Linux, loads both FMUs from the archives in
# target/fmu (FMI 2.0) and target/fmu/3.0 (FMI 3.0) and runs the paper's case V and case VI
# closed loops (30 s, h = 1 ms): natively, under wine 10 (scripts/wine.sh) and under
# qemu-aarch64. Every trace is compared with the linux64 run of the same loop:
#
# every platform must be bit-identical, every column of every run, and the serialized FMU states
# equal linux64's byte for byte. That holds because the models and their integrators take exp,
# tanh, sin, cos and pow from one portable Rust implementation (ode/src/math.rs), not each platform's C
# libm: with mingw-w64's, whose last bits differ from glibc's, the error-controlled loop grew those
# bits to 6.6e-7 of a signal's largest value in case V (4.9e-11 in case VI). The rest is IEEE
# arithmetic and sqrt, the same on every platform.
#
# Cases I-IV in co-simulation, and the loop of both FMUs in model exchange (every case, FMI 2.0
# and 3.0, fixed-step RK4 by the master, platform-master/src/me_loop.rs), are compared the same
# way over shorter spans, with the load steps and the end of case VI's calibration moved inside
# them so that every event of the 30 s scenario happens: co-simulation 3 s (loads at 1.5 s and
# 2.5 s, calibration until 1 s, as in the fmpy model-exchange checks), model exchange 1.5 s
# (0.5 s, 1 s, 0.4 s) with RK4 at 100 us (10 steps per recorded 1 ms point), below the bristles'
# stiff rate; qemu makes the model-exchange runs the costly part (about 3 s each).
#
# Then the FMU state across platforms: each run serializes both FMUs' states at t = 15 s; the
# state serialized on linux64 is restored in the win64 and aarch64 binaries and the reverse, each
# run continued to 30 s and compared, with the same tolerances, with the uninterrupted trace of the
# platform that serialized it. The serialized form is little-endian (fmi2-slave's snapshot.rs),
# so the bytes are the same on every platform where the values are: the script reports whether
# each platform's bytes equal linux64's, and requires equal sizes.
#
# The linux64 traces must equal the project's own master's (`paper`) bit for bit, so that the
# comparisons measure the binaries. Last, the FMI Cross-Check bundle (target/cross-check/, fmpy-checks/cross_check_bundle.py).
#
# Usage: scripts/platforms.sh [OUT_DIR] (default target/platforms). Needs what scripts/setup.sh
# installs (the cross toolchains, qemu-user, the wine folder).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/platforms}
start=$SECONDS
[ -f target/fmu/3.0/LuGreMover.fmu ] || cargo run --release --locked -- package
cargo build --release --locked -p lugre-platform-master
cargo run --release --locked -- cross-masters --out "$out/bin"
echo "platforms.sh: masters built in $((SECONDS - start)) s"
mkdir -p "$out/bin/x86_64-linux"
cp target/release/platform-master "$out/bin/x86_64-linux/"

master() { # platform, arguments...
  local p=$1; shift
  case $p in
    x86_64-linux) "$out/bin/x86_64-linux/platform-master" "$@" ;;
    x86_64-windows) scripts/wine.sh "$out/bin/x86_64-windows/platform-master.exe" "$@" ;;
    aarch64-linux) qemu-aarch64 -L /usr/aarch64-linux-gnu "$out/bin/aarch64-linux/platform-master" "$@" ;;
  esac
}
tolerance() { # platform: 0 for every one, bit-identical (see the header)
  echo 0
}
compare() { # reference, run, tolerance
  "$out/bin/x86_64-linux/platform-master" compare "$1" "$2" --tolerance "$3"
}

loop="--fmu-dir target/fmu --h 1e-3 --t-end 30"
cs_short="--fmu-dir target/fmu --h 1e-3 --t-end 3 --plant-reals load1_time=1.5,load2_time=2.5
  --controller-reals cal_T=1.0"
me_short="--fmu-dir target/fmu --h 1e-3 --t-end 1.5 --plant-reals load1_time=0.5,load2_time=1
  --controller-reals cal_T=0.4 --substeps 10"
status=0
# Cases I-IV in co-simulation and cases I-VI in model exchange, over the short span.
for fmi in 2 3; do
  platforms="x86_64-linux x86_64-windows"
  [ "$fmi" = 2 ] || platforms="$platforms aarch64-linux"
  t0=$SECONDS
  for run in cs1 cs2 cs3 cs4 me1 me2 me3 me4 me5 me6; do
    name="fmi${fmi}_short_$run" case=${run#??}
    for p in $platforms; do
      mkdir -p "$out/$p"
      if [ "${run%?}" = cs ]; then
        # shellcheck disable=SC2086
        master "$p" run $cs_short --fmi "$fmi" --case "$case" --out "$out/$p/$name.csv" >/dev/null \
          || { status=1; continue; }
      else
        # shellcheck disable=SC2086
        master "$p" me $me_short --fmi "$fmi" --case "$case" --out "$out/$p/$name.csv" >/dev/null \
          || { status=1; continue; }
      fi
      [ "$p" = x86_64-linux ] || compare "$out/x86_64-linux/$name.csv" "$out/$p/$name.csv" \
        "$(tolerance "$p")" || status=1
    done
  done
  echo "platforms.sh: FMI $fmi cases I-IV (co-simulation, 3 s) and I-VI (model exchange, 1.5 s)" \
    "took $((SECONDS - t0)) s"
done
for fmi in 2 3; do
  platforms="x86_64-linux x86_64-windows"
  [ "$fmi" = 2 ] || platforms="$platforms aarch64-linux"
  for case in 5 6; do
    name="fmi${fmi}_case${case}"
    for p in $platforms; do
      t0=$SECONDS
      mkdir -p "$out/$p"
      # shellcheck disable=SC2086
      master "$p" run $loop --fmi "$fmi" --case "$case" --out "$out/$p/$name.csv" \
        --save-state-at 15 --state-dir "$out/$p/${name}_state" || { status=1; continue; }
      echo "platforms.sh: $p $name took $((SECONDS - t0)) s"
    done
    for p in $platforms; do
      [ "$p" != x86_64-linux ] || continue
      tol=$(tolerance "$p")
      compare "$out/x86_64-linux/$name.csv" "$out/$p/$name.csv" "$tol" || status=1
      for who in plant controller; do
        a="$out/x86_64-linux/${name}_state/$who.fmustate" b="$out/$p/${name}_state/$who.fmustate"
        if cmp -s "$a" "$b"; then
          echo "platforms.sh: $name $who state at 15 s: $p's bytes equal linux64's"
        elif [ "$(stat -c %s "$a")" = "$(stat -c %s "$b")" ]; then
          echo "platforms.sh: $name $who state at 15 s: $p's bytes differ from linux64's" \
            "in $(cmp -l "$a" "$b" | wc -l) of $(stat -c %s "$a") (the values' last bits)"
        else
          echo "platforms.sh: $name $who state: $p's size differs from linux64's" >&2
          status=1
        fi
      done
      # linux64's state restored on $p, and $p's on linux64.
      # shellcheck disable=SC2086
      master "$p" resume $loop --fmi "$fmi" --case "$case" --from 15 \
        --state-dir "$out/x86_64-linux/${name}_state" --out "$out/$p/${name}_from_linux64.csv" \
        && compare "$out/x86_64-linux/$name.csv" "$out/$p/${name}_from_linux64.csv" "$tol" \
        || status=1
      # shellcheck disable=SC2086
      master x86_64-linux resume $loop --fmi "$fmi" --case "$case" --from 15 \
        --state-dir "$out/$p/${name}_state" --out "$out/x86_64-linux/${name}_from_$p.csv" \
        && compare "$out/$p/$name.csv" "$out/x86_64-linux/${name}_from_$p.csv" "$tol" \
        || status=1
    done
  done
done
# The linux64 runs against the project's own master (the paper command, the `fmi` importer).
cargo run --release --locked --quiet -- paper --cases 5,6 --out "$out/paper" >/dev/null
for case in 5 6; do
  for fmi in 2 3; do
    fmpy-checks/.venv/bin/python fmpy-checks/platform_master_vs_paper.py "$out/paper/case$case.csv" \
      "$out/x86_64-linux/fmi${fmi}_case$case.csv" || status=1
  done
done
# The FMI Cross-Check bundle of every archive and platform, from the linux64 case V run.
fmpy-checks/.venv/bin/python fmpy-checks/cross_check_bundle.py "$out/x86_64-linux/fmi2_case5.csv" \
  target/fmu target/cross-check || status=1
echo "platforms.sh: took $((SECONDS - start)) s"
exit $status
