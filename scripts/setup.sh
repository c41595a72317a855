#!/usr/bin/env bash
# Installs every Debian package Swirl needs (non-interactive, idempotent), then configures and
# builds in build/ with two jobs. Usage: scripts/setup.sh [extra cmake arguments]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake git
  libeigen3-dev libsimbody-dev libsundials-dev
  libyaml-cpp-dev libcli11-dev libfmt-dev nlohmann-json3-dev catch2
  python3 python3-numpy python3-matplotlib
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j2 -- --no-print-directory | grep -v "^\[" || true
