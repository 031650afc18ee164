#!/usr/bin/env bash
# Run a command with the system's urdfdom, console_bridge and tinyxml out of its reach, as on a
# machine without them: in a private mount namespace, /dev/null is bound over each of their shared
# libraries (what ldconfig lists), and with --packages also an empty folder over their headers and
# CMake files and over Eigen's (the packages libeigen3-dev liburdfdom-dev liburdfdom-headers-dev
# libconsole-bridge-dev libtinyxml-dev). Nothing outside the command sees a change. Needs root and
# unshare (util-linux). Used by scripts/test_wheel.sh.
#   bash scripts/without_system_urdfdom.sh [--packages] COMMAND [ARGS...]
set -euo pipefail
packages=0
if [ "${1:-}" = --packages ]; then packages=1; shift; fi
[ $# -gt 0 ] || { echo "usage: $0 [--packages] COMMAND [ARGS...]" >&2; exit 2; }
command -v unshare >/dev/null && [ "$(id -u)" -eq 0 ] || {
  echo "$0: needs root and unshare to hide the system's libraries" >&2; exit 1; }
files=$(ldconfig -p | grep -E 'liburdfdom|libconsole_bridge|libtinyxml' | sed 's/.*=> //' | xargs -r readlink -f | sort -u)
dirs=""
if [ "$packages" = 1 ]; then
  for pkg in libeigen3-dev liburdfdom-dev liburdfdom-headers-dev libconsole-bridge-dev libtinyxml-dev; do
    dpkg -s "$pkg" >/dev/null 2>&1 || continue
    # the package's top folders of headers and CMake files (an empty folder is mounted over each)
    dirs+=" $(dpkg -L "$pkg" | grep -E '^/usr/include/[^/]+$|^/usr/(lib/[^/]+|share)/(eigen3|urdfdom[^/]*|console_bridge)$' | while read -r d; do if [ -d "$d" ]; then echo "$d"; fi; done | tr '\n' ' ')"
    files+=" $(dpkg -L "$pkg" | grep -E '^/usr/include/[^/]+\.h$|\.pc$|\.so$' | while read -r f; do if [ -f "$f" ]; then readlink -f "$f"; fi; done | tr '\n' ' ')"
  done
fi
echo "without_system_urdfdom: hiding $(echo $files $dirs | wc -w) files and folders" >&2
exec unshare --mount --propagation private bash -c '
  set -e
  for f in $1; do mount --bind /dev/null "$f"; done
  for d in $2; do mount -t tmpfs -o ro,size=4k none "$d"; done
  for f in $1; do [ ! -s "$f" ] || { echo "could not hide $f" >&2; exit 1; }; done
  shift 2; exec "$@"' bash "$files" "$dirs" "$@"
