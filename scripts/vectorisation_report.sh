#!/usr/bin/env bash
# The compiler's vectorisation report for the induced-velocity kernels and the FMM: recompiles
# aero/src/kernels.cpp and aero/src/fmm.cpp with the build's own flags plus
# -fopt-info-vec-optimized (output to /dev/null) and prints which loops were vectorised.
# Usage: scripts/vectorisation_report.sh [BUILD_DIR]   (default: build)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
db="$build/compile_commands.json"
[ -f "$db" ] || { echo "no $db: build first (scripts/setup.sh)" >&2; exit 2; }
py=/usr/bin/python3
[ -x "$py" ] || py=python3
for src in aero/src/kernels.cpp aero/src/fmm.cpp; do
  cmd="$("$py" - "$db" "$root/$src" <<'PY'
import json, sys, shlex
db, src = sys.argv[1], sys.argv[2]
for e in json.load(open(db)):
    if e["file"] == src:
        args = shlex.split(e["command"])
        out = []
        skip = False
        for a in args:
            if skip:
                skip = False
                continue
            if a == "-o":
                skip = True
                continue
            out.append(a)
        print(e["directory"] + "\t" + shlex.join(out + ["-fopt-info-vec-optimized", "-o", "/dev/null"]))
        break
PY
)"
  [ -n "$cmd" ] || { echo "$src is not in $db" >&2; exit 2; }
  dir="${cmd%%$'\t'*}"
  line="${cmd#*$'\t'}"
  echo "== $src"
  (cd "$dir" && eval "$line" 2>&1) | grep -E "optimized: loop vectorized" | sed "s|$root/||" | sort -u
done
