#!/usr/bin/env bash
# Set-up, build, then every test (unit, regression, validation and the slow validation cases).
# Extra arguments go to ctest, e.g. scripts/test.sh -L unit
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cd build
ctest --output-on-failure -j2 "$@"
