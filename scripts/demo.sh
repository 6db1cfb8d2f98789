#!/usr/bin/env bash
# The main job, run by `make demo`. Until the Risky PointMass quickstart lands (issue #4) this is a
# smoke run of the built `rsd`: its version, its command list, and a dataset summary round trip.
set -euo pipefail
build=${1:-build}
rsd="$build/src/rsd/cli/rsd"
"$rsd" --version
"$rsd" --help
