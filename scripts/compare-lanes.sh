#!/usr/bin/env bash
# The SIMD lanes (rnea_lanes / aba_lanes, ns per state) against Pinocchio's single-state rnea
# and aba, interleaved round by round on one core (taskset -c ${CORE:-1}), for the portable
# and the native (-C target-cpu=native) builds. Prints each round's lines and the ratios
# (ours / Pinocchio's, per state; below 1/3 meets issue 16's "3x Pinocchio's throughput").
# usage: BENCH_HOME=/work/pin-bench scripts/compare-lanes.sh [ROUNDS]
#   expects target/release/nullspace and target/native/release/nullspace already built, and
#   Pinocchio's driver in $PIN (default $BENCH_HOME/build: scripts/pinocchio/build.sh builds
#   pin_driver_native and pin_driver_generic there; the shared harness's bench_native /
#   bench_generic are used instead if only they exist)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3} core=${CORE:-1}
BENCH_HOME="${BENCH_HOME:-${XDG_CACHE_HOME:-$HOME/.cache}/nullspace-pinocchio-bench}"
pin=${PIN:-$BENCH_HOME/build}
driver() { if [ -x "$pin/pin_driver_$1" ]; then echo "$pin/pin_driver_$1"; else echo "$pin/bench_$1"; fi; }
urdf=examples/urdf/panda.urdf name=panda_arm7 lock=panda_finger_joint1,panda_finger_joint2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$rounds"); do
  for v in native generic; do
    taskset -c "$core" "$(driver "$v")" --urdf "$urdf" --name $name --frame panda_hand_tcp \
      --lock $lock --only rnea,aba --batches 7 --batch-ms 20 | grep -v '^#' | sed "s/^/pin_$v /" >> "$tmp/all"
  done
  for b in release native/release; do
    tag=$([ "$b" = release ] && echo generic || echo native)
    taskset -c "$core" "target/$b/nullspace" bench "$urdf" --name $name --frame panda_hand_tcp \
      --lock $lock --only rnea,aba,rnea_lanes,aba_lanes --batches 7 --batch-ms 20 \
      | grep -v '^#' | sed "s/^/ours_$tag /" >> "$tmp/all"
  done
done
cat "$tmp/all"
python3 - "$tmp/all" <<'PY'
import sys, statistics as st, collections
t = collections.defaultdict(list)
for line in open(sys.argv[1]):
    who, _, _, alg, ns = line.split()
    t[(who, alg)].append(float(ns))
print("# per round ratio = ours per state / Pinocchio per call (same build kind); median and range over rounds")
def ratios(a, b):
    r = sorted(x / y for x, y in zip(a, b))
    return f"{st.median(r):.2f} [{r[0]:.2f}-{r[-1]:.2f}]"
for v in ("native", "generic"):
    for alg in ("rnea", "aba"):
        p, s, l = (t[(f"pin_{v}", alg)], t[(f"ours_{v}", alg)], t[(f"ours_{v}", alg + "_lanes")])
        print(f"{v:8} {alg:5} pinocchio {st.median(p):7.1f} ns | ours {st.median(s):7.1f} ns, ratio {ratios(s, p)}"
              f" | lanes {st.median(l):7.1f} ns/state, ratio {ratios(l, p)}")
PY
