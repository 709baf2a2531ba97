#!/usr/bin/env bash
# One-time set-up, idempotent, called by ./skillchain and scripts/test.sh:
#  1. MuJoCo 3.17.0's shared library from the `mujoco` wheel on PyPI into .mujoco/lib;
#  2. Mesa's software OpenGL (Debian libosmesa6) for headless rendering (`skillchain render`), if missing
#     and we may install packages (root or passwordless sudo); without it only `render` is unavailable.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

ensure_osmesa() {
  # grep reads all of ldconfig's output: with -q it could exit first, and under pipefail the SIGPIPE
  # that ldconfig then gets made the check fail (and re-run apt-get) on machines that have the library.
  if ldconfig -p 2>/dev/null | grep 'libOSMesa\.so' >/dev/null; then return 0; fi
  local sudo=""
  if [ "$(id -u)" != 0 ]; then
    if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then sudo="sudo -n"; else
      echo "skillchain set-up: libOSMesa missing; 'skillchain render' needs: apt-get install libosmesa6" >&2; return 0
    fi
  fi
  echo "skillchain set-up: installing libosmesa6 (software OpenGL for offscreen rendering)..." >&2
  if ! { $sudo apt-get install -y -q libosmesa6 >/dev/null 2>&1 || { $sudo apt-get update -q >/dev/null 2>&1 && $sudo apt-get install -y -q libosmesa6 >/dev/null 2>&1; }; }; then
    echo "skillchain set-up: could not install libosmesa6; 'skillchain render' will say what is missing" >&2
  fi
}
ensure_osmesa
lib_dir="$root/.mujoco/lib"
version="3.17.0"
if [ -f "$lib_dir/libmujoco.so.$version" ] && [ -L "$lib_dir/libmujoco.so" ]; then
  exit 0
fi
mkdir -p "$lib_dir"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "skillchain set-up: downloading mujoco==$version wheel from PyPI (once)..." >&2
python3 -m pip download --quiet --no-deps --only-binary=:all: --dest "$tmp" "mujoco==$version" >&2
wheel="$(ls "$tmp"/mujoco-"$version"-*.whl | head -n 1)"
python3 - "$wheel" "$lib_dir" "$version" <<'PY'
import sys, zipfile, os
wheel, lib_dir, version = sys.argv[1:]
name = f"mujoco/libmujoco.so.{version}"
with zipfile.ZipFile(wheel) as z:
    data = z.read(name)
tmp = os.path.join(lib_dir, f"libmujoco.so.{version}.part")
with open(tmp, "wb") as f:
    f.write(data)
os.replace(tmp, os.path.join(lib_dir, f"libmujoco.so.{version}"))
PY
ln -sfn "libmujoco.so.$version" "$lib_dir/libmujoco.so"
echo "skillchain set-up: MuJoCo $version ready in $lib_dir" >&2
