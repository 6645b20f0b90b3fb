#!/usr/bin/env bash
# Instructions per STATE of the SIMD lanes (dynamics::lanes) and of the single-state rnea/aba,
# counted by callgrind (deterministic): the driver crates/nullspace/examples/callgrind_lanes.rs
# runs N and 2N states and the difference cancels the set-up. Prints
#   <model> <kernel> <instructions per state>
# usage: scripts/callgrind-lanes.sh [-n N] [-m m1,m2] [-b DRIVER]
#   (RUSTFLAGS="-C target-cpu=native" and CARGO_TARGET_DIR=target/native for the native build)
set -euo pipefail
cd "$(dirname "$0")/.."
n=2000 models="panda7,builtin:ur5" driver=""
while getopts "n:m:b:" o; do
  case $o in n) n=$OPTARG ;; m) models=$OPTARG ;; b) driver=$OPTARG ;; *) sed -n 2,7p "$0"; exit 2 ;; esac
done
if [ -z "$driver" ]; then
  cargo build --release -q -p nullspace --example callgrind_lanes
  driver="${CARGO_TARGET_DIR:-target}/release/examples/callgrind_lanes"
fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
count() {
  valgrind --tool=callgrind --callgrind-out-file="$tmp/out" "$driver" "$1" "$2" "$3" \
    >/dev/null 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
  sed -n 's/^summary: //p' "$tmp/out"
}
for m in ${models//,/ }; do
  for k in rnea rnea_lanes aba aba_lanes; do
    a=$(count "$k" "$m" "$n"); b=$(count "$k" "$m" $((2 * n)))
    echo "$m $k $(( (b - a) / n ))"
  done
done
