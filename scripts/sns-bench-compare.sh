#!/usr/bin/env bash
# sns-bench-compare.sh: sns_ik and `nullspace solve` on the same problem lines, in one run.
#
#   scripts/sns-bench-compare.sh SNS_BENCH [OUTDIR]
#
# SNS_BENCH is the sns_ik harness's binary (build it in a copy of the harness:
# `cp -a sns_ik-bench ~/sns_ik && cd ~/sns_ik && ./run.sh build native` -> build/native/sns_bench).
# Writes OUTDIR (default ./sns-bench-out)/problems.jsonl: random 7-joint problems drawn by the
# harness's own generator (`--gen`, as sns_ik's unit tests draw them; a quarter of them "small",
# where usually no bound binds, the rest feasible only with a scale) for stacks of 1, 2 and 3
# levels of 6, 3, 1 rows and the solvers sns, fsns, osns, fosns (and sns_base, acc for one
# level); then runs sns_bench and `nullspace solve --time` on it back to back (ROUNDS times,
# alternating, the per-problem minimum of the medians kept for each side) and prints, per
# (solver, class), ours/sns_ik median CPU time per solve, the largest box violation of each
# side and the primary scale minus the LP optimum (max s s.t. J1 dq = s dx1 inside the box)
# of each side, as a Markdown table.
#
# With a second build of ours for this CPU (NATIVE, default target/native/release/nullspace:
# `RUSTFLAGS="-C target-cpu=native" cargo build --release -p nullspace-cli --target-dir
# target/native`, the build compare-pinocchio.sh uses) it is timed too, in the same rounds,
# and the table gains its time and ratio: native against sns_ik's `-O3 -march=native` is like
# for like; the portable (SSE2) build is what a user installs. NATIVE=none skips it.
#
# With GENERIC, the harness's portable build of sns_ik (`./run.sh build generic` ->
# build/generic/sns_bench: -O3, no -march), it is timed too, in the same rounds, and the table
# gains the portable pair: our default (SSE2) build against sns_ik's default build.
#
# Environment: NULLSPACE (default: target/release/nullspace), NATIVE, GENERIC, PYTHON (with numpy; default
# python3), N (instances per class, default 20), SEED (default 4242), ROUNDS (default 1),
# BATCHES (default 5), BATCH_MS (default 5): the timing of both sides (sns_bench --batches /
# --batch-ms, nullspace solve --batches / --batch-ms: the same method, 3 warm-up calls,
# batches of about BATCH_MS of CPU time, median per call).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BENCH="${1:?usage: $0 SNS_BENCH [OUTDIR]}"
OUT="${2:-sns-bench-out}"
NS="${NULLSPACE:-$HERE/../target/release/nullspace}"
NATIVE="${NATIVE:-$HERE/../target/native/release/nullspace}"
[ -x "$NATIVE" ] || NATIVE=none
GENERIC="${GENERIC:-none}"
PY="${PYTHON:-python3}"
N="${N:-20}"; SEED="${SEED:-4242}"; ROUNDS="${ROUNDS:-1}"
BATCHES="${BATCHES:-5}"; BATCH_MS="${BATCH_MS:-5}"
mkdir -p "$OUT"
V="sns,fsns,osns,fosns"
{
  # --gen K writes K lines round robin over the solvers: N instances per solver
  "$BENCH" --gen $((5 * N)) --seed $((SEED + 1)) --n 7 --tasks 1 --dims 6     --solvers "$V,sns_base" --id-offset 0
  "$BENCH" --gen $((4 * N)) --seed $((SEED + 2)) --n 7 --tasks 2 --dims 6,3   --solvers "$V" --id-offset 10000
  "$BENCH" --gen $((4 * N)) --seed $((SEED + 3)) --n 7 --tasks 3 --dims 6,3,1 --solvers "$V" --id-offset 20000
  "$BENCH" --gen "$N" --seed $((SEED + 4)) --n 7 --tasks 1 --dims 6     --solvers acc --id-offset 30000
} > "$OUT/problems.jsonl"
echo "# $(grep -c . "$OUT/problems.jsonl") problems in $OUT/problems.jsonl; $ROUNDS round(s), batches $BATCHES x ~$BATCH_MS ms per problem per side" >&2
for r in $(seq 1 "$ROUNDS"); do
  echo "# round $r: sns_ik" >&2
  "$BENCH" --in "$OUT/problems.jsonl" --out "$OUT/sns_ik.$r.jsonl" --no-warm --batches "$BATCHES" --batch-ms "$BATCH_MS"
  if [ "$GENERIC" != none ]; then
    echo "# round $r: sns_ik (generic build)" >&2
    "$GENERIC" --in "$OUT/problems.jsonl" --out "$OUT/sns_ik_generic.$r.jsonl" --no-warm --batches "$BATCHES" --batch-ms "$BATCH_MS"
  fi
  echo "# round $r: nullspace solve" >&2
  "$NS" solve --problems "$OUT/problems.jsonl" --time --batches "$BATCHES" --batch-ms "$BATCH_MS" > "$OUT/ours.$r.jsonl"
  if [ "$NATIVE" != none ]; then
    echo "# round $r: nullspace solve (target-cpu=native)" >&2
    "$NATIVE" solve --problems "$OUT/problems.jsonl" --time --batches "$BATCHES" --batch-ms "$BATCH_MS" > "$OUT/native.$r.jsonl"
  fi
done
"$PY" - "$HERE" "$OUT" "$ROUNDS" "$NATIVE" "$GENERIC" <<'PYEOF'
import importlib.util, json, sys
import numpy as np
here, out, rounds = sys.argv[1], sys.argv[2], int(sys.argv[3])
native, generic = sys.argv[4] != "none", sys.argv[5] != "none"
spec = importlib.util.spec_from_file_location("sc", f"{here}/sns-compare.py")
sc = importlib.util.module_from_spec(spec); spec.loader.exec_module(sc)
P = sc.lines(f"{out}/problems.jsonl")
R = [sc.lines(f"{out}/sns_ik.{r}.jsonl") for r in range(1, rounds + 1)]
O = [sc.lines(f"{out}/ours.{r}.jsonl") for r in range(1, rounds + 1)]
NA = [sc.lines(f"{out}/native.{r}.jsonl") for r in range(1, rounds + 1)] if native else []
GE = [sc.lines(f"{out}/sns_ik_generic.{r}.jsonl") for r in range(1, rounds + 1)] if generic else []
groups = {}
for i, p in enumerate(P):
    r, o = R[0][i], O[0][i]
    if o.get("status") != "ok" or r.get("status") != "ok":
        continue
    acc = "qddot_max" in p
    pre = "qddot" if acc else "qdot"
    hi = np.array(p[pre + "_max"], float)
    lo = np.array(p.get(pre + "_min", -hi), float)
    J = np.array(p["tasks"][0]["J"], float)
    dx = np.array(p["tasks"][0]["dx"], float)
    off = np.array(p.get("dJdq", np.zeros(len(dx))), float) if acc else None
    lp = sc.lp_optimum(J, dx, lo, hi, off)
    sol = o["ddq"] if acc else o["dq"]
    t_ours = min(x[i]["median_ns"] for x in O)
    t_theirs = min(x[i]["t_ns"] for x in R)
    t_native = min(x[i]["median_ns"] for x in NA) if native else np.nan
    t_generic = min(x[i]["t_ns"] for x in GE) if generic else np.nan
    g = groups.setdefault((p["solver"], p["class"]), [])
    g.append((t_ours, t_theirs, sc.violation(sol, lo, hi), sc.violation(r["dq"], lo, hi),
              np.nan if lp is None else o["scales"][0] - lp,
              np.nan if lp is None else min(max(r["scales"][0], 0.0), 1.0) - lp, t_native, t_generic))
nat_head = " ours native (ns) | native/sns_ik |" if native else ""
gen_head = " sns_ik generic (ns) | ours/generic |" if generic else ""
print("| sns_ik solver | class | problems | ours (ns) | sns_ik (ns) | ours/sns_ik |" + nat_head + gen_head
      + " max violation ours | max violation sns_ik | scale − LP ours (min) | scale − LP sns_ik (min) |")
print("|---|---|---|---|---|---|" + ("---|---|" if native else "") + ("---|---|" if generic else "")
      + "---|---|---|---|")
for (solver, cls), g in sorted(groups.items()):
    a = np.array(g)
    to, tt, tn = np.median(a[:, 0]), np.median(a[:, 1]), np.median(a[:, 6])
    nat = f" {tn:.0f} | {tn / tt:.3f} |" if native else ""
    tg = np.median(a[:, 7])
    gen = f" {tg:.0f} | {to / tg:.3f} |" if generic else ""
    print(f"| {solver} | {cls} | {len(g)} | {to:.0f} | {tt:.0f} | {to / tt:.3f} |{nat}{gen} {np.max(a[:, 2]):.2g} | "
          f"{np.max(a[:, 3]):.3g} | {np.nanmin(a[:, 4]):+.1e} | {np.nanmin(a[:, 5]):+.4f} |")
PYEOF
