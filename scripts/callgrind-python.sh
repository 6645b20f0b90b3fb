#!/usr/bin/env bash
# Instructions per call from Python, nullspace against Pinocchio (callgrind, one process):
# runs scripts/callgrind-python.py under callgrind and prints, per robot and kernel, each
# library's instructions per call ((count over 2N calls − count over N) / N) and the ratio.
#
#   scripts/callgrind-python.sh [--calls 2000] [--kernels rnea,crba] [--robots panda]
#
# KEEP=dir keeps the callgrind profiles. Use the venv's python (nullspace and pin installed): PYTHON=/path/to/python, default python3.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file="$out/cg.%p" \
    "${PYTHON:-python3}" "$here/callgrind-python.py" "$@" >"$out/log" 2>&1 || { cat "$out/log"; exit 1; }
[ -n "${KEEP:-}" ] && cp -r "$out" "$KEEP"  # KEEP=dir keeps the profiles (callgrind_annotate)
for f in $(ls -v "$out"/cg.*); do
    desc=$(sed -n 's/^desc: Trigger: Client Request: //p' "$f")
    total=$(sed -n 's/^totals: //p; s/^summary: //p' "$f" | head -1)
    [ -n "$desc" ] && echo "$desc $total"
done | awk '
    { split($1, k, "/"); key = k[1] " " k[2]; n = k[4]; ir[key, k[3], n] = $2;
      if (!(key in seen)) { seen[key] = 1; order[++m] = key }
      if (!(key SUBSEP k[3] in small) || n < small[key, k[3]]) small[key, k[3]] = n }
    END {
      printf "%-6s %-15s %12s %12s %7s\n", "robot", "kernel", "nullspace", "pinocchio", "ratio"
      for (i = 1; i <= m; i++) {
        key = order[i]
        for (j = 0; j < 2; j++) {
          lib = j ? "pinocchio" : "nullspace"; n = small[key, lib]
          per[lib] = (ir[key, lib, 2 * n] - ir[key, lib, n]) / n
        }
        split(key, kk, " ")
        printf "%-6s %-15s %12.0f %12.0f %7.3f\n", kk[1], kk[2], per["nullspace"], per["pinocchio"], per["nullspace"] / per["pinocchio"]
      }
    }'
