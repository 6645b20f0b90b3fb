#!/usr/bin/env bash
# python-ik-baseline.sh: our IK and the Robotics Toolbox for Python's ik_LM on the same random
# reachable poses, in one run.
#
#   scripts/python-ik-baseline.sh [N] [OUTDIR]
#
# 1. makes a throwaway venv (VENV, default OUTDIR/venv) and installs roboticstoolbox-python
#    from PyPI into it (once);
# 2. `nullspace bench --suite ik --samples N --write-problems` for builtin:panda (fingers
#    locked, panda_hand), builtin:ur5 (tool0) and the xArm7 of example-robot-data
#    (crates/nullspace/tests/data/ik/xarm7.urdf, link_eef): N poses each (default 1000), FK of
#    q uniform within the limits, seeds likewise, up to RESTARTS (default 30) restarts of at most
#    MAX_ITERATIONS (default 100) iterations each;
# 3. scripts/python-ik-baseline.py on the same file: ik_LM from the same seeds, default
#    budget (30 iterations × up to 100 searches) and, with SLIMIT set, that many searches.
#
# Environment: NULLSPACE (default target/release/nullspace), VENV, RESTARTS, MAX_ITERATIONS, SLIMIT.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
N="${1:-1000}"
OUT="${2:-ik-baseline-out}"
NS="${NULLSPACE:-$HERE/../target/release/nullspace}"
VENV="${VENV:-$OUT/venv}"
RESTARTS="${RESTARTS:-30}"
MAX_ITERATIONS="${MAX_ITERATIONS:-100}"
mkdir -p "$OUT"
if ! "$VENV/bin/python" -c "import roboticstoolbox" 2>/dev/null; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q roboticstoolbox-python
fi
P="$OUT/poses.jsonl"
"$NS" bench --suite ik --samples "$N" --restarts "$RESTARTS" --max-iterations "$MAX_ITERATIONS" --write-problems "$P"
"$NS" bench "$HERE/../crates/nullspace/tests/data/ik/xarm7.urdf" --suite ik --frame link_eef \
  --samples "$N" --restarts "$RESTARTS" --max-iterations "$MAX_ITERATIONS" --write-problems "$P.xarm7"
cat "$P.xarm7" >> "$P" && rm "$P.xarm7"
"$VENV/bin/python" -W ignore "$HERE/python-ik-baseline.py" "$P"
if [ -n "${SLIMIT:-}" ]; then
  "$VENV/bin/python" -W ignore "$HERE/python-ik-baseline.py" "$P" --slimit "$SLIMIT"
fi
