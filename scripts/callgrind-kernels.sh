#!/usr/bin/env bash
# Instructions per call of nullspace's kernels, counted by callgrind (deterministic, unlike
# wall time on a shared machine). For each KERNEL x MODEL it runs the driver
# crates/nullspace/examples/callgrind_kernels.rs with N and 2N calls and prints
#   <model> <kernel> <instructions per call>
# from the difference of the two totals (the set-up, loading the model, cancels).
#
# usage: scripts/callgrind-kernels.sh [-b DRIVER] [-n N] [-k k1,k2] [-m m1,m2] [-r ROOT]
#   -b DRIVER  a built driver (default: builds target/release/examples/callgrind_kernels);
#              keep a copy of the driver built before a change to compare before/after
#   -n N       calls (default 2000)
#   -k         kernels (default: fk,frame_jacobian,drift,rnea,crba,nle,aba,minv,coriolis_matrix)
#   -m         models (default: builtin:panda,builtin:ur5)
#   -r ROOT    fixed (default) or free-flyer: every model on that root joint
set -euo pipefail
cd "$(dirname "$0")/.."
driver="" n=2000 root=fixed
kernels="fk,frame_jacobian,drift,rnea,crba,nle,aba,minv,coriolis_matrix"
models="builtin:panda,builtin:ur5"
while getopts "b:n:k:m:r:" o; do
  case $o in
    b) driver=$OPTARG ;; n) n=$OPTARG ;; k) kernels=$OPTARG ;; m) models=$OPTARG ;;
    r) root=$OPTARG ;; *) sed -n 2,14p "$0"; exit 2 ;;
  esac
done
if [ -z "$driver" ]; then
  cargo build --release -q -p nullspace --example callgrind_kernels
  driver=target/release/examples/callgrind_kernels
fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
count() { # kernel model calls -> total instructions
  valgrind --tool=callgrind --callgrind-out-file="$tmp/out" "$driver" "$1" "$2" "$3" "$root" \
    >/dev/null 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
  sed -n 's/^summary: //p' "$tmp/out"
}
for m in ${models//,/ }; do
  for k in ${kernels//,/ }; do
    a=$(count "$k" "$m" "$n"); b=$(count "$k" "$m" $((2 * n)))
    echo "$m $k $(( (b - a) / n ))"
  done
done
