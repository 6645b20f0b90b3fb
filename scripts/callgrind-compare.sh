#!/usr/bin/env bash
# scripts/callgrind-compare.sh -- instructions per call of each kernel, nullspace and
# Pinocchio, on the same models (scripts/pinocchio/models.sh), counted by callgrind
# (deterministic, unlike wall time on a shared machine). Prints a markdown table.
#
# Each count runs one kernel exactly N and then 2N times -- Pinocchio: the driver's
# `--calls N --only K` (scripts/pinocchio/driver.cpp); ours: `nullspace bench ... --only K
# --calls N` -- and takes (total(2N) - total(N)) / N, so that loading the model and drawing
# the states cancel. Both sides cycle through the same number of random states (--samples).
#
# usage: scripts/callgrind-compare.sh [-n N] [-k k1,k2] [-m "m1 m2"] [-b native|portable]
#                                     [-o OURS_BINARY]
#   -n N   calls (default 200)
#   -k     kernels (default: fk,fk_frames,jacobians,frame_jacobian,rnea,crba,nle,gravity,aba,
#          minv,coriolis_matrix,constrained_fd_full); OURS=PINOCCHIOS pairs two names, e.g.
#          constrained_fd_full=constraint_dynamics,constrained_fd_full=pv
#   -m     models (default: panda ur5 xarm7 talos_reduced g1_hands)
#   -b     build pair: portable (driver generic vs our default build; the default) or native
#          (driver -march=native vs target/native)
#   -o     our binary (e.g. a copy built before a change, for before/after)
# Environment: BENCH_HOME as for scripts/pinocchio/build.sh (the driver is built if needed).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BENCH_HOME="${BENCH_HOME:-${XDG_CACHE_HOME:-$HOME/.cache}/nullspace-pinocchio-bench}"
n=200 build=portable ours=""
kernels="fk,fk_frames,jacobians,frame_jacobian,rnea,crba,nle,gravity,aba,minv,coriolis_matrix,constrained_fd_full"
models="panda ur5 xarm7 talos_reduced g1_hands"
while getopts "n:k:m:b:o:" o; do
  case $o in
    n) n=$OPTARG ;; k) kernels=$OPTARG ;; m) models=$OPTARG ;; b) build=$OPTARG ;; o) ours=$OPTARG ;;
    *) sed -n 2,22p "$0"; exit 2 ;;
  esac
done
command -v valgrind > /dev/null || { echo "valgrind not found" >&2; exit 2; }
case $build in
  portable) pv=generic; [ -n "$ours" ] || { (cd "$ROOT" && cargo build --release -q -p nullspace-cli); ours="$ROOT/target/release/nullspace"; } ;;
  native) pv=native; [ -n "$ours" ] || { (cd "$ROOT" && RUSTFLAGS="-C target-cpu=native" cargo build --release -q -p nullspace-cli --target-dir "$ROOT/target/native"); ours="$ROOT/target/native/release/nullspace"; } ;;
  *) echo "-b: portable or native" >&2; exit 2 ;;
esac
"$ROOT/scripts/pinocchio/build.sh" "$pv" >&2
pin="$BENCH_HOME/build/pin_driver_$pv"
VENV="${PINOCCHIO_VENV:-$BENCH_HOME/venv}"
ROBOTS="$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix/share/example-robot-data/robots"
# shellcheck source=scripts/pinocchio/models.sh
. "$ROOT/scripts/pinocchio/models.sh"
select_models "$models"

export OMP_NUM_THREADS=1 RAYON_NUM_THREADS=1
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
count() { # command... -> total instructions ("" if the run failed)
  if valgrind --tool=callgrind --callgrind-out-file="$tmp/out" "$@" > /dev/null 2> "$tmp/err"; then
    sed -n 's/^summary: //p' "$tmp/out"
  else
    echo "# failed: $* ($(grep -v '^==' "$tmp/err" | tail -1))" >&2
  fi
}
per_call() { # command-with-N... (N last) -> instructions per call
  local a b
  a=$(count "$@" "$n"); b=$(count "$@" $((2 * n)))
  if [ -n "$a" ] && [ -n "$b" ]; then echo $(((b - a) / n)); fi
}

echo "Instructions per call (callgrind, $build builds, N = $n and 2N, $(date -u +%Y-%m-%d)):"
echo
echo "| model | kernel | Pinocchio | nullspace | ratio |"
echo "|---|---|---|---|---|"
for e in "${SELECTED[@]}"; do
  IFS='|' read -r name urdf frame lock rootj <<< "$e"
  args=(--frame "$frame" --root "$rootj" --samples 64)
  [ -n "$lock" ] && args+=(--lock "$lock")
  for k in ${kernels//,/ }; do
    ok=${k%%=*} pk=${k#*=}
    p=$(per_call "$pin" --urdf "$urdf" "${args[@]}" --only "$pk" --calls)
    q=$(per_call "$ours" bench "$urdf" "${args[@]}" --only "$ok" --calls)
    [ "$ok" = "$pk" ] || k="$ok (vs $pk)"
    r=""
    [ -n "$p" ] && [ -n "$q" ] && [ "$p" -gt 0 ] && r=$(awk -v a="$q" -v b="$p" 'BEGIN { printf "**%.2f**", a / b }')
    echo "| $name | $k | ${p:-–} | ${q:-–} | $r |"
  done
done
