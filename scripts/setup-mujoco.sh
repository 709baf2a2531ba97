#!/usr/bin/env bash
# Fetches MuJoCo 3.17.0's shared library from the `mujoco` wheel on PyPI into .mujoco/lib.
# Idempotent: does nothing when the library is already there. Called by ./skillchain and scripts/test.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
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
