#!/usr/bin/env bash
# Runs a Windows program under wine 10 from the Debian 13 (trixie) folder scripts/setup.sh makes
# in ${LUGRE_CACHE:-/var/cache/lugre-servo}/wine-trixie (bookworm's wine 8 cannot load what Rust's
# std imports, bcryptprimitives.dll). The checkout is bind-mounted at its own path in that folder,
# so relative paths work as in the checkout; /proc, /dev and the bind mount live in a private mount
# namespace and vanish with it. The wine prefix stays in the folder (made on the first run).
# Usage (from anywhere): scripts/wine.sh PROGRAM.exe ARGS...  (paths relative to the checkout)
set -euo pipefail
cd "$(dirname "$0")/.."
root=${LUGRE_CACHE:-/var/cache/lugre-servo}/wine-trixie
if [ ! -f "$root/.complete" ]; then
  echo "wine.sh: $root is missing: run scripts/setup.sh" >&2
  exit 1
fi
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
exec $SUDO unshare --mount --propagation private sh -ec '
  root=$1 here=$2; shift 2
  mount -t proc proc "$root/proc"
  mount --rbind /dev "$root/dev"
  mkdir -p "$root$here"
  mount --bind "$here" "$root$here"
  # No Mono or Gecko (the programs are plain Win32 console programs): no install prompt.
  exec chroot "$root" env HOME=/root WINEPREFIX=/root/.wine WINEDEBUG=-all \
    WINEDLLOVERRIDES="mscoree,mshtml=" \
    sh -c "cd \"\$0\" && exec /usr/lib/wine/wine64 \"\$@\"" "$here" "$@"
' sh "$root" "$PWD" "$@"
