#!/usr/bin/env bash
# Set-up, build, then every test (unit, regression, validation and the slow validation cases).
# Extra arguments go to ctest, e.g. scripts/test.sh -L unit
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cd build
# ctest -j2 runs two tests at once on two cores, most of them with two OpenMP threads. libgomp's
# default spins at every barrier, so a thread waiting for a descheduled partner burns the core
# that partner needs: two such tests at once took 108 s, against 55.6 s with passive waiting
# (A5 cosine with the rotor blow-up test; 31.7 and 34.7 s alone), and the whole suite 1945 s
# against 1410 s (README, "Tests"). A user's setting is kept.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"
ctest --output-on-failure -j2 "$@"
