#!/usr/bin/env bash
# scripts/compare-pinocchio.sh [ROUNDS] -- nullspace against C++ Pinocchio on this machine, the
# same kernels on the same models in the same run; prints (and writes) the markdown table of
# ratios ours / Pinocchio that the README shows. docs/benchmarks.md explains every line.
#
# Method:
#   * Pinocchio is timed by our own driver, scripts/pinocchio/driver.cpp (Pinocchio 4.1.0 from
#     the PyPI wheel `pin`, header-only, g++ -O3), built by scripts/pinocchio/build.sh into
#     $BENCH_HOME/build/ (the first build takes several minutes per variant); ours by
#     `nullspace bench`. Both print "<model> <dof> <kernel> <median_ns>" (median over BATCHES
#     interleaved batches of ~BATCH_MS ms, SAMPLES random states cycled).
#   * Every process is pinned to one core (taskset -c $CPU).
#   * ROUNDS rounds (default 5), interleaved: per round and model, Pinocchio native, ours
#     native, Pinocchio generic, ours portable. A ratio is taken per round; the table shows
#     the median of the per-round ratios and their spread (min–max over rounds), with the
#     median ns of each side, and the ratio of the two sides' best batches over all rounds
#     (the figure least touched by other processes on a loaded machine).
#   * Builds: native = driver `-march=native` vs nullspace with RUSTFLAGS="-C target-cpu=native"
#     (in target/native); portable = driver plain x86-64 vs nullspace's default build.
#
# Models (scripts/pinocchio/models.sh): panda (fingers locked, frame panda_hand_tcp), ur5
# (tool0) -- the repo's examples/urdf/ copies --, and xarm7 (link_eef), talos_reduced (32 DoF,
# arm_left_7_link), g1_hands (43 DoF, left_hand_palm_link): example-robot-data's URDFs, from
# the venv that build.sh uses ($BENCH_HOME/venv/.../cmeel.prefix/share/example-robot-data/
# robots/); panda_ff, talos_reduced_ff, g1_hands_ff: the same on a free-flyer root.
#
# Environment (defaults in brackets):
#   ROUNDS     rounds [5; or the first argument]
#   MODELS     space-separated subset of the names in scripts/pinocchio/models.sh [all]
#   ALGS       kernels [fk,fk_frames,jacobians,frame_jacobian,rnea,crba,nle,gravity,aba,minv,
#              coriolis_matrix,constrained_fd_full]
#   BUILDS     "native portable" or one of them [both]
#   BATCHES, BATCH_MS, SAMPLES   per process [7, 20, 1000] (a full run, ROUNDS=5: ~10 min)
#   NULLSPACE_NATIVE, NULLSPACE_PORTABLE   our binary for that build (not built then): e.g. a
#              copy built before a change, or the portable one in both columns
#   CPU        the core every process is pinned to [1]
#   TASKPRIO   1: also the task-priority baseline (shared harness's bench_* --taskprio, if
#              built in $BENCH_HOME/build) [1]
#   PIN_DRIVER_STALE_OK=1  use the built drivers even if driver.cpp changed (build.sh)
#   BENCH_HOME [~/.cache/nullspace-pinocchio-bench]; OUT [target/compare-pinocchio]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BENCH_HOME="${BENCH_HOME:-${XDG_CACHE_HOME:-$HOME/.cache}/nullspace-pinocchio-bench}"
ROUNDS="${ROUNDS:-${1:-5}}"
ALGS="${ALGS:-fk,fk_frames,jacobians,frame_jacobian,rnea,crba,nle,gravity,aba,minv,coriolis_matrix,constrained_fd_full}"
PIN_ALGS="$ALGS,constraint_dynamics,pv"
BUILDS="${BUILDS:-native portable}"
BATCHES="${BATCHES:-7}" BATCH_MS="${BATCH_MS:-20}" SAMPLES="${SAMPLES:-1000}"
CPU="${CPU:-1}"
TASKPRIO="${TASKPRIO:-1}"
OUT="${OUT:-$ROOT/target/compare-pinocchio}"
mkdir -p "$OUT"
rm -f "$OUT"/*.txt "$OUT"/table.md

# the names are checked before anything is built (the paths are filled in below)
ROBOTS="" . "$ROOT/scripts/pinocchio/models.sh"
select_models "${MODELS:-}"
declare -A PINV=([native]=native [portable]=generic)
for b in $BUILDS; do
  [ -n "${PINV[$b]:-}" ] || { echo "BUILDS: native and/or portable, got '$b'" >&2; exit 2; }
  "$ROOT/scripts/pinocchio/build.sh" "${PINV[$b]}" >&2
done
PIN="$BENCH_HOME/build"
VENV="${PINOCCHIO_VENV:-$BENCH_HOME/venv}"
ROBOTS="$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix/share/example-robot-data/robots"

declare -A OURS=([native]="${NULLSPACE_NATIVE:-}" [portable]="${NULLSPACE_PORTABLE:-}")
if [[ " $BUILDS " == *" portable "* ]] && [ -z "${OURS[portable]}" ]; then
  echo "# building nullspace (portable)" >&2
  (cd "$ROOT" && cargo build --release --quiet -p nullspace-cli)
  OURS[portable]="$ROOT/target/release/nullspace"
fi
if [[ " $BUILDS " == *" native "* ]] && [ -z "${OURS[native]}" ]; then
  echo "# building nullspace (target-cpu=native)" >&2
  (cd "$ROOT" && RUSTFLAGS="-C target-cpu=native" cargo build --release --quiet -p nullspace-cli --target-dir "$ROOT/target/native")
  OURS[native]="$ROOT/target/native/release/nullspace"
fi

# shellcheck source=scripts/pinocchio/models.sh
. "$ROOT/scripts/pinocchio/models.sh"
select_models "${MODELS:-}"
PF="$PANDA_FINGERS"

PINNED=()
command -v taskset > /dev/null && PINNED=(taskset -c "$CPU")
# one thread on both sides (the driver is built with OpenMP for its --batch mode)
export OMP_NUM_THREADS=1 RAYON_NUM_THREADS=1
COMMON=(--samples "$SAMPLES" --batches "$BATCHES" --batch-ms "$BATCH_MS")
{
  echo "date (UTC): $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "cpu: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc --all) cores, pinned to core $CPU"
  echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "nullspace: $(cd "$ROOT" && git rev-parse --short HEAD 2>/dev/null || echo unknown)$(cd "$ROOT" && git diff --quiet 2>/dev/null || echo ' (dirty)'); $(for b in $BUILDS; do printf '%s = %s; ' "$b" "${OURS[$b]#"$ROOT"/}"; done)"
  for b in $BUILDS; do
    echo "pinocchio $b: $("$PIN/pin_driver_${PINV[$b]}" --info | sed -n 's/^# //p' | head -1)"
  done
  echo "rounds $ROUNDS, per process $BATCHES batches of ~$BATCH_MS ms, $SAMPLES states"
} > "$OUT/machine.txt"
sed 's/^/# /' "$OUT/machine.txt" >&2

# run SIDE BUILD ROUND CMD... : appends "round model dof kernel ns" lines to $OUT/SIDE_BUILD.txt
run() {
  local side=$1 build=$2 round=$3; shift 3
  # result lines, and from each "#   kernel: min X max Y ns" comment a "kernel:min X" line
  "${PINNED[@]}" "$@" | awk -v r="$round" '
    /^#   [a-z0-9_]+: min / { k = $2; sub(":", "", k); print r, m, d, k ":min", $4; next }
    /^#/ { next }
    NF == 4 { m = $1; d = $2; print r, $0 }' >> "$OUT/${side}_$build.txt" \
    || echo "# FAILED ($side $build round $round): $*" >&2
}

for round in $(seq 1 "$ROUNDS"); do
  for e in "${SELECTED[@]}"; do
    IFS='|' read -r name urdf frame lock rootj <<< "$e"
    [ -f "$urdf" ] || { echo "# skip $name: $urdf missing" >&2; continue; }
    args=(--frame "$frame" --root "$rootj")
    [ -n "$lock" ] && args+=(--lock "$lock")
    echo "# round $round/$ROUNDS: $name" >&2
    for b in $BUILDS; do
      run pinocchio "$b" "$round" "$PIN/pin_driver_${PINV[$b]}" --urdf "$urdf" --name "$name" "${args[@]}" --only "$PIN_ALGS" "${COMMON[@]}"
      run nullspace "$b" "$round" "${OURS[$b]}" bench "$urdf" --name "$name" "${args[@]}" --only "$ALGS" "${COMMON[@]}"
    done
  done
  if [ "$TASKPRIO" = 1 ] && [ -x "$PIN/bench_native" ] && [ -x "$PIN/bench_generic" ]; then
    for b in $BUILDS; do
      run pinocchio "$b" "$round" "$PIN/bench_${PINV[$b]}" --taskprio "${COMMON[@]}"
      run nullspace "$b" "$round" "${OURS[$b]}" bench "$ROOT/examples/urdf/panda.urdf" --name panda --frame panda_hand_tcp --lock "$PF" --only priority_2task "${COMMON[@]}"
    done
  fi
done

python3 "$ROOT/scripts/pinocchio/summarize.py" "$OUT" $BUILDS | tee "$OUT/table.md"
echo "# table: $OUT/table.md" >&2
