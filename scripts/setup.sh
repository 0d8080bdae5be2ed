#!/usr/bin/env bash
# Installs what a fresh Debian machine lacks for this project: libclang (fmi-sys runs bindgen at
# build time), the plot font (fonts-dejavu-core), valgrind (scripts/valgrind.sh), a headless
# Chromium (the FMUs' documentation pages are rendered in a test), the pinned
# Python venv of fmpy-checks/, and what the Windows and aarch64 binaries are built and run with:
# Debian's own Rust toolchain with the standard library's sources (rustc-web, cargo-web,
# rust-web-src: `-Zbuild-std`, as no registry here serves rustup's prebuilt targets), the mingw-w64
# and aarch64 cross linkers, qemu-user, and a Debian 13 (trixie) folder with wine 10 (bookworm's
# wine 8 lacks bcryptprimitives.dll, which Rust's std imports) in $LUGRE_CACHE (default
# /var/cache/lugre-servo), made once per machine (about 3 minutes) and reused by every checkout.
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
# tests/documentation_html.rs lays the FMUs' documentation/index.html out in a headless Chromium.
if ! dpkg-query -W -f='${Status}' chromium-headless-shell 2>/dev/null | grep -q "install ok installed"; then
  need_apt+=(chromium-headless-shell)
fi
# The cross builds and runs (src/package/cross.rs, scripts/platforms.sh).
for pkg in rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64-posix gcc-aarch64-linux-gnu \
  libc6-dev-arm64-cross qemu-user debootstrap; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need_apt+=("$pkg")
done
if ((${#need_apt[@]})); then
  echo "setup: installing ${need_apt[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi

# wine 10 in a trixie folder outside the checkout (scripts/wine.sh runs programs in it).
cache=${LUGRE_CACHE:-/var/cache/lugre-servo}
wine_root=$cache/wine-trixie
if [ ! -f "$wine_root/.complete" ]; then
  echo "setup: making $wine_root (Debian trixie with wine 10, about 3 minutes)"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO rm -rf "$wine_root.partial"
  $SUDO mkdir -p "$cache"
  # The Debian mirror this machine's apt already uses (deb822 sources or the classic list).
  mirror=$(awk '/^URIs:/ && $2 !~ /security/ {print $2; exit}' /etc/apt/sources.list.d/*.sources 2>/dev/null || true)
  [ -n "$mirror" ] || mirror=$(awk '$1 == "deb" && $0 !~ /security/ {print ($2 ~ /^\[/ ? $3 : $2); exit}' /etc/apt/sources.list 2>/dev/null || true)
  [ -n "$mirror" ] || { echo "setup: no Debian mirror found in /etc/apt/sources.list{,.d} for debootstrap" >&2; exit 1; }
  $SUDO debootstrap --variant=minbase trixie "$wine_root.partial" "$mirror" \
    >"$cache/debootstrap.log" 2>&1 || { echo "setup: debootstrap failed, see $cache/debootstrap.log" >&2; exit 1; }
  $SUDO cp /etc/ssl/certs/ca-certificates.crt "$wine_root.partial/etc/ssl/certs/" 2>/dev/null || true
  # /proc and /dev only inside a private mount namespace, so nothing stays mounted.
  $SUDO unshare --mount --propagation private sh -ec '
    root=$1
    mount -t proc proc "$root/proc"; mount --rbind /dev "$root/dev"
    chroot "$root" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive chroot "$root" apt-get install -y -qq --no-install-recommends wine64
    chroot "$root" apt-get clean' sh "$wine_root.partial" >>"$cache/debootstrap.log" 2>&1 \
    || { echo "setup: installing wine64 in trixie failed, see $cache/debootstrap.log" >&2; exit 1; }
  $SUDO touch "$wine_root.partial/.complete"
  $SUDO mv "$wine_root.partial" "$wine_root"
fi

venv=fmpy-checks/.venv
if [ ! -x "$venv/bin/python" ] || ! cmp -s fmpy-checks/requirements.txt "$venv/.requirements"; then
  echo "setup: creating $venv from fmpy-checks/requirements.txt"
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check -r fmpy-checks/requirements.txt
  cp fmpy-checks/requirements.txt "$venv/.requirements"
fi
