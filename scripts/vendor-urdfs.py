#!/usr/bin/env python3
"""Tries every vendor URDF with `nullspace info --json` and with Pinocchio, and lists where
they disagree (one loads, the other refuses) and the warnings nullspace gives.

Usage: /work/venv-pin/bin/python scripts/vendor-urdfs.py [--bin PATH] [--strict] [--compare] [DIR ...]

DIR defaults to the `robots/` folder of example-robot-data installed in the Pinocchio venv
(cmeel.prefix/share/example-robot-data/robots). Every `*.urdf` below DIR is tried.
Prints one line per file: `<pin> <nullspace> <warnings> <path> [<first error line>]`, then a
summary. With --compare, every model both load (same joints, no mimic) is also evaluated at
3 fixed-seed states by `nullspace eval` and by Pinocchio, and the largest relative
difference of crba and nle is printed (non-physical inertias are kept as given on both
sides, so they must agree). Exit code 0 always (this is a survey, not a test).
"""
import argparse
import random
import glob
import json
import os
import subprocess
import sys

try:
    import pinocchio
except ImportError:  # the survey still lists our side
    pinocchio = None


def default_dir():
    base = os.path.dirname(os.path.dirname(sys.executable))
    hits = glob.glob(os.path.join(base, "lib", "python3*", "site-packages", "cmeel.prefix",
                                  "share", "example-robot-data", "robots"))
    return hits[0] if hits else "."


def pin_loads(path):
    if pinocchio is None:
        return None, "no pinocchio"
    try:
        m = pinocchio.buildModelFromUrdf(path)
        return True, f"nq={m.nq}"
    except Exception as e:  # noqa: BLE001 - report whatever Pinocchio says
        return False, str(e).splitlines()[0] if str(e) else type(e).__name__


def ours(binary, path, strict):
    cmd = [binary, "info", path, "--json"] + (["--strict"] if strict else [])
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        return False, 0, (p.stderr.strip().splitlines() or ["?"])[0], None
    info = json.loads(p.stdout)
    return True, len(info.get("warnings", [])), f"nq={info['nq']}", info


def compare(binary, path, info):
    """Largest relative difference of crba and nle between nullspace and Pinocchio, or a
    reason for skipping."""
    import numpy as np
    m = pinocchio.buildModelFromUrdf(path)
    d = m.createData()
    ours = info["coordinate_names"]
    pin_names = [m.names[j] for j in range(1, m.njoints)]
    if m.nv == 0:
        return "no moving joints"
    if sorted(ours) != sorted(pin_names) or m.nv != len(ours):
        return (f"skipped: {len(ours)} coordinates here, {m.nv} in Pinocchio (which reads mimic "
                "joints as independent)")
    rng = random.Random(7)
    lines, states = [], []
    for _ in range(3):
        dq = np.array([rng.uniform(-1, 1) for _ in range(m.nv)])
        v = np.array([rng.uniform(-1, 1) for _ in range(m.nv)])
        q = pinocchio.integrate(m, pinocchio.neutral(m), dq)
        # our coordinate k is Pinocchio's joint with the same name
        perm = [m.joints[pin_names.index(n) + 1].idx_v for n in ours]
        lines.append(json.dumps({"q": dq[perm].tolist(), "v": v[perm].tolist(), "frames": []}))
        states.append((q, v, perm))
    p = subprocess.run([binary, "eval", path, "--states", "-"], input="\n".join(lines) + "\n",
                       capture_output=True, text=True, timeout=120)
    worst = 0.0
    for out, (q, v, perm) in zip(p.stdout.splitlines(), states):
        r = json.loads(out)
        if "crba" not in r:
            return f"eval: {r.get('error', r.get('errors'))}"
        b = pinocchio.crba(m, d, q)
        b = np.triu(b) + np.triu(b, 1).T
        nle = pinocchio.nonLinearEffects(m, d, q, v)
        for got, want in ((np.array(r["crba"]), b[np.ix_(perm, perm)]), (np.array(r["nle"]), nle[perm])):
            worst = max(worst, np.abs(got - want).max() / max(1.0, np.abs(want).max()))
    return f"crba/nle max rel. diff {worst:.1e}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release/nullspace")
    ap.add_argument("--strict", action="store_true")
    ap.add_argument("--compare", action="store_true")
    ap.add_argument("dirs", nargs="*")
    a = ap.parse_args()
    dirs = a.dirs or [default_dir()]
    files = sorted(f for d in dirs for f in glob.glob(os.path.join(d, "**", "*.urdf"), recursive=True))
    counts = {}
    for f in files:
        pin_ok, pin_msg = pin_loads(f)
        our_ok, nwarn, our_msg, info = ours(a.bin, f, a.strict)
        key = ("pin-ok" if pin_ok else "pin-fail", "ours-ok" if our_ok else "ours-fail")
        counts[key] = counts.get(key, 0) + 1
        rel = os.path.relpath(f, dirs[0]) if len(dirs) == 1 else f
        flag = "  " if bool(pin_ok) == our_ok else "!!"
        detail = "" if bool(pin_ok) == our_ok and our_ok else f"  | ours: {our_msg} | pin: {pin_msg}"
        print(f"{flag} pin={'ok ' if pin_ok else 'FAIL'} ours={'ok ' if our_ok else 'FAIL'} "
              f"warnings={nwarn:<3} {rel}{detail}")
        if a.compare and pin_ok and our_ok:
            print(f"     {compare(a.bin, f, info)}")
    print(f"\n{len(files)} URDFs:", ", ".join(f"{k[0]}/{k[1]}: {v}" for k, v in sorted(counts.items())))


if __name__ == "__main__":
    main()
