#!/usr/bin/env bash
# Installs what a fresh Debian machine lacks for this project: libclang (fmi-sys runs bindgen at
# build time), the plot font (fonts-dejavu-core), valgrind (scripts/valgrind.sh) and the pinned
# Python venv of fmpy-checks/.
# Safe to run again: it skips what is there.
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
# bindgen (run by fmi-sys at every build) loads libclang.so.
if ! dpkg-query -W -f='${Status}' libclang-dev 2>/dev/null | grep -q "install ok installed"; then
  need_apt+=(libclang-dev)
fi
# The paper command's figures draw their text with DejaVu Sans, read at run time (src/plots.rs).
if ! dpkg-query -W -f='${Status}' fonts-dejavu-core 2>/dev/null | grep -q "install ok installed"; then
  need_apt+=(fonts-dejavu-core)
fi
command -v cc >/dev/null 2>&1 || need_apt+=(gcc)
# scripts/valgrind.sh: memcheck of the co-simulation, the instance cycles and the fuzz test.
if ! dpkg-query -W -f='${Status}' valgrind 2>/dev/null | grep -q "install ok installed"; then
  need_apt+=(valgrind)
fi
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need_apt+=(python3-venv)
if ((${#need_apt[@]})); then
  echo "setup: installing ${need_apt[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi

venv=fmpy-checks/.venv
if [ ! -x "$venv/bin/python" ] || ! cmp -s fmpy-checks/requirements.txt "$venv/.requirements"; then
  echo "setup: creating $venv from fmpy-checks/requirements.txt"
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check -r fmpy-checks/requirements.txt
  cp fmpy-checks/requirements.txt "$venv/.requirements"
fi
