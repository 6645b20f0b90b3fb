#!/usr/bin/env python3
"""An established Python IK on the poses `nullspace bench --suite ik --write-problems FILE` wrote.

Usage (the Robotics Toolbox for Python, roboticstoolbox-python, and numpy needed; see
scripts/python-ik-baseline.sh, which makes a throwaway venv and runs both sides in one run):

    python3 scripts/python-ik-baseline.py POSES.jsonl [--ilimit 30] [--slimit 100] [--tol 5e-13]

For every line (one pose: the robot, its URDF, the frame, the target x, y, z, roll, pitch, yaw
with R = Rz(yaw) Ry(pitch) Rx(roll), the seed q0, the position limits, and our result) it runs
`ETS.ik_LM` (Levenberg-Marquardt, Chan's damping, the toolbox's C++ solver) from q0 with
`joint_limits=True`: `ilimit` iterations per search, up to `slimit` searches (random restarts).
The toolbox's tolerance is on E = ½‖e‖², so the default tol 5e-13 asks for ‖e‖ ≤ 1e-6, our
tolerance. Each solution is checked again here by the toolbox's own FK: position and rotation
error ≤ the line's tolerance (m, rad) and q inside the limits ("verified"). The time of one
call is measured with time.perf_counter. Before solving, the toolbox's FK at q_target is
compared with the target (the two kinematics must agree) and the largest difference printed.

Output: one Markdown row per robot with the toolbox's and our success rate, median iterations
and median / p90 time per pose (ours from the file, measured in the same run by the bench).
"""
import argparse
import collections
import json
import os
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILTIN = {"builtin:panda": "examples/urdf/panda.urdf", "builtin:ur5": "examples/urdf/ur5_robot.urdf"}


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def rotation_angle(r):
    return float(np.arccos(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0)))


def stripped_urdf(path):
    """The URDF without visual/collision geometry and ROS extras (the toolbox would look for the meshes)."""
    tree = ET.parse(path)
    root = tree.getroot()
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag in ("visual", "collision", "transmission", "gazebo", "ros2_control"):
                parent.remove(child)
    fd, out = tempfile.mkstemp(suffix=".urdf")
    os.close(fd)
    tree.write(out)
    return out


def load(spec, frame):
    import roboticstoolbox as rtb
    path = os.path.join(REPO, BUILTIN[spec]) if spec in BUILTIN else spec
    robot = rtb.Robot.URDF(stripped_urdf(path))
    return robot.ets(end=frame)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("poses")
    ap.add_argument("--ilimit", type=int, default=30)
    ap.add_argument("--slimit", type=int, default=100)
    ap.add_argument("--tol", type=float, default=5e-13)
    a = ap.parse_args()
    by_robot = collections.OrderedDict()
    with open(a.poses) as f:
        for line in f:
            if line.strip():
                p = json.loads(line)
                by_robot.setdefault(p["robot"], []).append(p)
    import roboticstoolbox as rtb
    print(f"# roboticstoolbox-python {rtb.__version__}, ETS.ik_LM (chan), ilimit {a.ilimit}, "
          f"slimit {a.slimit}, tol E <= {a.tol:g}, joint_limits=True; numpy {np.__version__}")
    print("| robot | poses | toolbox verified | toolbox claimed | ours converged | toolbox median iterations | ours median iterations "
          "| toolbox median ms | toolbox p90 ms | ours median ms | ours p90 ms |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, lines in by_robot.items():
        ets = load(lines[0]["model"], lines[0]["frame"])
        if ets.n != len(lines[0]["q0"]):
            print(f"# {name}: the toolbox's chain to {lines[0]['frame']} has {ets.n} joints, "
                  f"the file {len(lines[0]['q0'])}: skipped", file=sys.stderr)
            continue
        fk_gap = 0.0
        ok = claimed = 0
        iters, times = [], []
        for p in lines:
            t = p["target"]
            tep = np.eye(4)
            tep[:3, :3] = rpy_matrix(t[3], t[4], t[5])
            tep[:3, 3] = t[:3]
            at = ets.fkine(np.array(p["q_target"])).A
            fk_gap = max(fk_gap, float(np.max(np.abs(at - tep))))
            q0 = np.array(p["q0"])
            t0 = time.perf_counter()
            sol = ets.ik_LM(tep, q0=q0, ilimit=a.ilimit, slimit=a.slimit, tol=a.tol, joint_limits=True)
            times.append(time.perf_counter() - t0)
            q, success = np.asarray(sol.q, float), bool(sol.success)
            iters.append(int(sol.iterations))
            claimed += success
            x = ets.fkine(q).A
            dp = float(np.linalg.norm(x[:3, 3] - tep[:3, 3]))
            da = rotation_angle(tep[:3, :3] @ x[:3, :3].T)
            lo = np.array([-np.inf if v is None else v for v in p["q_min"]])
            hi = np.array([np.inf if v is None else v for v in p["q_max"]])
            inside = bool(np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12))
            ok += success and dp <= p["tolerance"] and da <= p["tolerance"] and inside
        n = len(lines)
        ours_ok = sum(1 for p in lines if p["ours"]["converged"])
        ours_t = np.array([p["ours"]["seconds"] for p in lines]) * 1e3
        ours_it = [p["ours"]["iterations"] for p in lines]
        tt = np.array(times) * 1e3
        print(f"| {name} | {n} | {100 * ok / n:.1f} % | {100 * claimed / n:.1f} % | {100 * ours_ok / n:.1f} % "
              f"| {np.median(iters):.0f} | {np.median(ours_it):.0f} | {np.median(tt):.3f} | {np.percentile(tt, 90):.3f} "
              f"| {np.median(ours_t):.3f} | {np.percentile(ours_t, 90):.3f} |")
        print(f"#   {name}: largest |FK_toolbox(q_target) - target| entry {fk_gap:.2e}", file=sys.stderr)


if __name__ == "__main__":
    main()
