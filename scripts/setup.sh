#!/usr/bin/env bash
# One-time set-up, idempotent, called by ./skillchain and scripts/test.sh:
#  1. MuJoCo 3.17.0's shared library from the `mujoco` wheel on PyPI into .mujoco/lib;
#  2. Mesa's software OpenGL (Debian libosmesa6) for headless rendering (`skillchain render`), if missing
#     and we may install packages (root or passwordless sudo); without it only `render` is unavailable;
#  3. the Python package `skillchain` (crates/python, an abi3 wheel built in release with maturin) in the
#     repository's .venv/, with numpy, gymnasium, pytest and safetensors; rebuilt when a file under crates/
#     or the Cargo manifests changed since the last build.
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
ensure_python_package() {
  local venv="$root/.venv" stamp="$root/.venv/.skillchain-wheel"
  if [ -f "$stamp" ] && [ -z "$(find "$root/crates" "$root/Cargo.toml" "$root/Cargo.lock" -newer "$stamp" -type f -not -path "*/__pycache__/*" -print -quit)" ]; then
    return 0
  fi
  echo "skillchain set-up: building the Python package into .venv/ ..." >&2
  [ -x "$venv/bin/python" ] || python3 -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "maturin>=1.7,<2" "numpy>=1.22" "gymnasium>=1.0,<2" "pytest>=7" "safetensors>=0.4" >&2
  rm -f "$root"/target/wheels/skillchain-*.whl
  # No auditwheel repair: the extension finds MuJoCo through the rpath to .mujoco/lib (and, moved
  # elsewhere, through an installed `mujoco` wheel); patchelf would also rewrite cargo's own artifact.
  local log="$root/target/maturin-build.log"
  mkdir -p "$root/target"
  if ! (cd "$root/crates/python" && "$venv/bin/maturin" build --release --auditwheel skip -o "$root/target/wheels") >"$log" 2>&1; then
    cat "$log" >&2
    echo "skillchain set-up: building the Python package failed (log: $log)" >&2
    return 1
  fi
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$root"/target/wheels/skillchain-*.whl >&2
  touch "$stamp"
}

ensure_mujoco() {
  lib_dir="$root/.mujoco/lib"
  version="3.17.0"
  if [ -f "$lib_dir/libmujoco.so.$version" ] && [ -L "$lib_dir/libmujoco.so" ]; then
    return 0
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
}

ensure_osmesa
ensure_mujoco
ensure_python_package
