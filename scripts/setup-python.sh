#!/usr/bin/env bash
# The Python side of rsd's tests: a virtual environment in .venv/ on Debian's python3 (so it sees
# the module built for that interpreter) with Gymnasium, Minari (with its recording extras) and h5py
# from PyPI; they bring a numpy 2 of their own, so h5py comes from PyPI too, and so does pybind11
# (the build uses the venv's: Debian's 2.10 predates numpy 2). Run before the build (make deps does). Idempotent:
# an environment that already has the pinned versions is kept. Without network the step is skipped
# and the tests that need Gymnasium say so and skip.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${RSD_VENV:-.venv}
packages=(gymnasium==1.4.0 "minari[create]==0.5.4" h5py==3.16.0 pybind11==2.13.6 mujoco==3.2.7 imageio)

if [ ! -x "$venv/bin/python" ]; then
  /usr/bin/python3 -m venv --system-site-packages "$venv"
fi
if "$venv/bin/python" -c "
import importlib.metadata as m
assert m.version('gymnasium') == '1.4.0' and m.version('minari') == '0.5.4' and m.version('h5py') == '3.16.0'
assert m.version('pybind11') == '2.13.6' and m.version('mujoco') == '3.2.7'
import imageio
import jax" 2>/dev/null; then
  echo "setup-python: $venv has ${packages[*]}"
  exit 0
fi
if ! "$venv/bin/pip" install -q --disable-pip-version-check "${packages[@]}"; then
  echo "setup-python: could not install ${packages[*]} from PyPI; the Gymnasium and Minari checks will be skipped" >&2
fi
