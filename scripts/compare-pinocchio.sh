#!/usr/bin/env bash
# scripts/compare-pinocchio.sh [ROUNDS]
#
# Times nullspace against C++ Pinocchio on this machine, in the same run, and prints the
# table of ratios (ours / Pinocchio) that the README shows.
#
# Needs the Pinocchio timing harness (the project's shared/bench/pinocchio; set
# PINOCCHIO_HARNESS if it is elsewhere). Runs are interleaved (Pinocchio, ours, Pinocchio,
# ours, ...) because the machine is shared and noisy; each figure is the median over ROUNDS
# (default 3) of the per-run medians.
#
# Pairs compared:
#   native:   harness `native` (g++ -march=native)  vs  nullspace built with -C target-cpu=native
#   portable: harness `generic` (plain x86-64)     vs  nullspace default build (portable)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
HARNESS="${PINOCCHIO_HARNESS:-$ROOT/../shared/bench/pinocchio}"
BENCH_HOME="${BENCH_HOME:-${XDG_CACHE_HOME:-$HOME/.cache}/nullspace-pinocchio-bench}"
ROUNDS="${1:-3}"
ALGS="${ALGS:-fk,fk_frames,jacobians,frame_jacobian,rnea,crba,nle,gravity,aba,minv,constrained_fd_full}"
# Pinocchio's maintained sparse constraint API, compared with our constrained_fd_full
PIN_ALGS="$ALGS,constraint_dynamics"
OUT="${OUT:-$ROOT/target/compare-pinocchio}"
mkdir -p "$OUT"
rm -f "$OUT"/*.txt

[ -x "$HARNESS/run.sh" ] || { echo "Pinocchio harness not found at $HARNESS (set PINOCCHIO_HARNESS)" >&2; exit 2; }
BENCH_HOME="$BENCH_HOME" BENCH_BUILD_ONLY=1 BENCH_VARIANTS="native generic" "$HARNESS/run.sh" >&2
PIN="$BENCH_HOME/build"

echo "# building nullspace (portable and target-cpu=native)" >&2
(cd "$ROOT" && cargo build --release --quiet -p nullspace-cli)
(cd "$ROOT" && RUSTFLAGS="-C target-cpu=native" cargo build --release --quiet -p nullspace-cli --target-dir "$ROOT/target/native")
OURS_PORTABLE="$ROOT/target/release/nullspace"
OURS_NATIVE="$ROOT/target/native/release/nullspace"

# name|urdf|frame|lock
MODELS=(
  "panda_arm7|$ROOT/examples/urdf/panda.urdf|panda_hand_tcp|panda_finger_joint1,panda_finger_joint2"
  "ur5|$ROOT/examples/urdf/ur5_robot.urdf|tool0|"
)

for round in $(seq 1 "$ROUNDS"); do
  for entry in "${MODELS[@]}"; do
    IFS='|' read -r name urdf frame lock <<< "$entry"
    lockp=(); lockn=()
    if [ -n "$lock" ]; then lockp=(--lock "$lock"); lockn=(--lock "$lock"); fi
    echo "# round $round/$ROUNDS: $name" >&2
    "$PIN/bench_native" --urdf "$urdf" --name "$name" --frame "$frame" "${lockp[@]}" --only "$PIN_ALGS" | grep -v '^#' >> "$OUT/pinocchio_native.txt"
    "$OURS_NATIVE" bench "$urdf" --name "$name" --frame "$frame" "${lockn[@]}" --only "$ALGS" | grep -v '^#' >> "$OUT/nullspace_native.txt"
    "$PIN/bench_generic" --urdf "$urdf" --name "$name" --frame "$frame" "${lockp[@]}" --only "$PIN_ALGS" | grep -v '^#' >> "$OUT/pinocchio_generic.txt"
    "$OURS_PORTABLE" bench "$urdf" --name "$name" --frame "$frame" "${lockn[@]}" --only "$ALGS" | grep -v '^#' >> "$OUT/nullspace_portable.txt"
  done
  # the task-priority baseline: hand-written fixed-size Eigen, random 3×7 and 1×7 Jacobians
  echo "# round $round/$ROUNDS: task priority" >&2
  "$PIN/bench_native" --taskprio | grep -v '^#' >> "$OUT/pinocchio_native.txt"
  "$OURS_NATIVE" bench "$ROOT/examples/urdf/panda.urdf" --name panda_arm7 --frame panda_hand_tcp --lock panda_finger_joint1,panda_finger_joint2 --only priority_2task,priority_3task | grep -v '^#' >> "$OUT/nullspace_native.txt"
  "$PIN/bench_generic" --taskprio | grep -v '^#' >> "$OUT/pinocchio_generic.txt"
  "$OURS_PORTABLE" bench "$ROOT/examples/urdf/panda.urdf" --name panda_arm7 --frame panda_hand_tcp --lock panda_finger_joint1,panda_finger_joint2 --only priority_2task,priority_3task | grep -v '^#' >> "$OUT/nullspace_portable.txt"
done

python3 - "$OUT" <<'PY'
import collections, statistics, sys, os
out = sys.argv[1]
def load(f):
    d = collections.defaultdict(list)
    for line in open(os.path.join(out, f)):
        p = line.split()
        if len(p) == 4:
            d[(p[0], p[1], p[2])].append(float(p[3]))
    return {k: statistics.median(v) for k, v in d.items()}
pn, on = load("pinocchio_native.txt"), load("nullspace_native.txt")
pg, og = load("pinocchio_generic.txt"), load("nullspace_portable.txt")
print("| model | dof | algorithm | Pinocchio native ns | nullspace native ns | ratio | Pinocchio generic ns | nullspace portable ns | ratio |")
print("|---|---|---|---|---|---|---|---|---|")
# the same work under different names: Eigen's two-task baseline and our priority_2task
pairs = {("eigen_taskprio", "7", "tp2_cod_fixed"): ("panda_arm7", "7", "priority_2task"),
         ("panda_arm7", "7", "constraint_dynamics"): ("panda_arm7", "7", "constrained_fd_full"),
         ("ur5", "6", "constraint_dynamics"): ("ur5", "6", "constrained_fd_full")}
for k in pn:
    ko = pairs.get(k, k)
    if ko in on and k in pg and ko in og:
        label = f"{ko[2]} (vs {k[2]})" if ko != k else k[2]
        print(f"| {ko[0]} | {k[1]} | {label} | {pn[k]:.1f} | {on[ko]:.1f} | **{on[ko]/pn[k]:.2f}** | {pg[k]:.1f} | {og[ko]:.1f} | **{og[ko]/pg[k]:.2f}** |")
PY
