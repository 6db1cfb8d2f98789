#!/usr/bin/env bash
# The Python side of rsd's tests: a virtual environment in .venv/ on Debian's python3 (so it sees
# python3-numpy and the module built for that interpreter) with Gymnasium from PyPI. Idempotent:
# an environment that already has the pinned versions is kept. Without network the step is skipped
# and the tests that need Gymnasium say so and skip.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${RSD_VENV:-.venv}
packages=(gymnasium==1.4.0)

if [ ! -x "$venv/bin/python" ]; then
  /usr/bin/python3 -m venv --system-site-packages "$venv"
fi
if "$venv/bin/python" -c "import importlib.metadata as m; assert m.version('gymnasium') == '1.4.0'" 2>/dev/null; then
  echo "setup-python: $venv has ${packages[*]}"
  exit 0
fi
if ! "$venv/bin/pip" install -q --disable-pip-version-check "${packages[@]}"; then
  echo "setup-python: could not install ${packages[*]} from PyPI; the Gymnasium checks will be skipped" >&2
fi
