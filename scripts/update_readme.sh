#!/usr/bin/env bash
# Regenerates the README's case-key reference from the schema declaration (swirl schema --markdown).
set -euo pipefail
cd "$(dirname "$0")/.."
table=$(build/coupling/swirl schema --markdown)
awk -v table="$table" '
  /<!-- schema:begin -->/ { print; print table; skip = 1; next }
  /<!-- schema:end -->/ { skip = 0 }
  !skip { print }' README.md > README.md.new
mv README.md.new README.md
