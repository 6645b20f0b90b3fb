#!/usr/bin/env python3
"""Compares `nullspace solve` with the sns_ik harness on the same problem file.

Usage (numpy needed, e.g. the Pinocchio venv):
    nullspace solve --problems problems_shared.jsonl --time > ours.jsonl
    python3 scripts/sns-compare.py problems_shared.jsonl results_shared.jsonl ours.jsonl

Per problem: the largest box violation (relative to the given bounds) of each side, the
primary scale of each side against the LP optimum `max s s.t. J1 dq = s dx1, box, 0 <= s <= 1`
(computed here by enumerating the vertices of the LP; for the acceleration-level `acc` lines
`max s s.t. J1 ddq = s ddx1 - dJdq, qddot box, 0 <= s <= 1`, and both sides' largest
`|J1 ddq + dJdq - s ddx1|`), and per (solver, class) the median of
our `median_ns` (thread CPU) and of the harness's `t_ns` (thread CPU) and `t_wall_ns`
(wall clock); the ratio is CPU time over CPU time.
"""
import itertools
import json
import sys

import numpy as np


def lines(path):
    with open(path) as f:
        return [json.loads(l) for l in f if l.strip() and not l.startswith("#")]


def lp_optimum(J, dx, lo, hi, offset=None):
    """max s s.t. J x = s dx - offset, lo <= x <= hi, 0 <= s <= 1 (None when infeasible)."""
    m, n = J.shape
    b = np.zeros(m) if offset is None else -np.asarray(offset, float)
    A = np.hstack([J, -dx[:, None]])
    lb, ub = np.append(lo, 0.0), np.append(hi, 1.0)
    free = n + 1 - m
    best = -np.inf
    for nb in itertools.combinations(range(n + 1), free):
        basic = [v for v in range(n + 1) if v not in nb]
        B = A[:, basic]
        if abs(np.linalg.det(B)) < 1e-12:
            continue
        Binv = np.linalg.inv(B)
        for signs in itertools.product([0, 1], repeat=free):
            x = np.zeros(n + 1)
            for v, s in zip(nb, signs):
                x[v] = ub[v] if s else lb[v]
            x[basic] = Binv @ (b - A @ x)
            if np.all(x >= lb - 1e-10) and np.all(x <= ub + 1e-10):
                best = max(best, x[n])
    return None if best == -np.inf else min(best, 1.0)


def violation(dq, lo, hi):
    dq = np.asarray(dq, float)
    return float(max(np.max((dq - hi) / np.abs(hi)), np.max((lo - dq) / np.abs(lo)), 0.0))


def main(problems, theirs, ours):
    P, R, O = lines(problems), lines(theirs), lines(ours)
    rows, groups, drift_err = [], {}, {}
    for p, r, o in zip(P, R, O):
        if o.get("status") != "ok" or r.get("status") != "ok":
            continue
        acc = "qddot_max" in p
        pre = "qddot" if acc else "qdot"
        hi = np.array(p[pre + "_max"], float)
        lo = np.array(p.get(pre + "_min", -hi), float)
        J = np.array(p["tasks"][0]["J"], float)
        dx = np.array(p["tasks"][0]["dx"], float)
        offset = np.array(p.get("dJdq", np.zeros(len(dx))), float) if acc else None
        lp = lp_optimum(J, dx, lo, hi, offset)
        if lp is None:
            continue
        s_ours = o["scales"][0]
        s_theirs = min(max(r["scales"][0], 0.0), 1.0)
        if acc:
            o["dq"] = o["ddq"]
            for who, sol, s in (("ours", o["dq"], s_ours), ("sns_ik", r["dq"], s_theirs)):
                e = np.max(np.abs(J @ np.asarray(sol, float) + offset - s * dx))
                drift_err[who] = max(drift_err.get(who, 0.0), float(e))
        rows.append((p["id"], p["solver"], p["class"], violation(o["dq"], lo, hi),
                     violation(r["dq"], lo, hi), s_ours - lp, s_theirs - lp))
        g = groups.setdefault((p["solver"], p["class"]), [])
        g.append((o.get("median_ns", np.nan), r["t_ns"], r["t_wall_ns"]))
    v_ours = max(r[3] for r in rows)
    v_theirs = max(rows, key=lambda r: r[4])
    print(f"problems compared: {len(rows)}")
    if drift_err:
        print(f"acc: largest |J ddq + dJdq - s ddx|: ours {drift_err['ours']:.3g}, "
              f"sns_ik {drift_err['sns_ik']:.3g}")
    print(f"largest box violation: ours {v_ours:.3g}, sns_ik {v_theirs[4]:.3g} (id {v_theirs[0]}, {v_theirs[1]})")
    for solver in sorted({r[1] for r in rows}):
        sel = [r for r in rows if r[1] == solver]
        print(f"{solver:9s} primary scale - LP optimum: ours min {min(r[5] for r in sel):+.2e} "
              f"max {max(r[5] for r in sel):+.2e}; sns_ik min {min(r[6] for r in sel):+.4f}")
    print(f"{'solver':9s} {'class':14s} {'ours ns':>9s} {'sns_ik cpu':>10s} {'sns_ik wall':>11s} {'ratio':>7s}")
    for (solver, cls), g in sorted(groups.items()):
        a = np.array(g)
        ours_ns, cpu, wall = np.median(a[:, 0]), np.median(a[:, 1]), np.median(a[:, 2])
        print(f"{solver:9s} {cls:14s} {ours_ns:9.0f} {cpu:10.0f} {wall:11.0f} {ours_ns / cpu:7.4f}")


if __name__ == "__main__":
    main(*sys.argv[1:4])
