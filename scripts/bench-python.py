#!/usr/bin/env python3
"""Per-call time from Python of rnea, crba, aba and frame_jacobian on the Panda (fingers
locked) and the UR5, nullspace against Pinocchio (`pin`) in the same process, same states;
and batch throughput (rnea_batch over 10^5 states: speed-up over the Python loop, 1 vs 2
threads).

    python scripts/bench-python.py [--rounds 15] [--calls 20000] [--batch 100000]

Needs `nullspace` (pip install ./crates/nullspace-py) and `pin` (PyPI) in the same venv.
The machine may be loaded: the libraries are interleaved call block by call block, each
figure is the median over the rounds, and the ratio (ours / Pinocchio's) is the number to
read. Never a test: timings are not asserted.
"""

import argparse
import pathlib
import statistics
import time

import numpy as np
import pinocchio as pin

import nullspace as ns

URDF = pathlib.Path(__file__).resolve().parents[1] / "examples" / "urdf"
FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]


def robots():
    """(name, ours, pinocchio's, frame) on the same URDFs."""
    panda = ns.Model.from_urdf(URDF / "panda.urdf", lock={j: 0.0 for j in FINGERS})
    pp = pin.buildModelFromUrdf(str(URDF / "panda.urdf"))
    pp = pin.buildReducedModel(pp, [pp.getJointId(j) for j in FINGERS], pin.neutral(pp))
    ur5 = ns.Model.from_urdf(URDF / "ur5_robot.urdf")
    pu = pin.buildModelFromUrdf(str(URDF / "ur5_robot.urdf"))
    return [("panda", panda, pp, "panda_hand"), ("ur5", ur5, pu, "tool0")]


def per_call(fn, states, calls):
    """Seconds per call of fn(q, v, a) over `calls` calls cycling through `states`."""
    n = len(states)
    start = time.perf_counter()
    for i in range(calls):
        fn(*states[i % n])
    return (time.perf_counter() - start) / calls


def kernels(model, pm, frame):
    data, pd = model.data(), pm.createData()
    fid_ours, fid_pin = model.frame_id(frame), pm.getFrameId(frame)
    ours = {
        "rnea": lambda q, v, a: ns.rnea(model, data, q, v, a),
        "crba": lambda q, v, a: ns.crba(model, data, q),
        "aba": lambda q, v, a: ns.aba(model, data, q, v, a),
        "frame_jacobian": lambda q, v, a: ns.frame_jacobian(model, data, q, fid_ours),
    }
    theirs = {
        "rnea": lambda q, v, a: pin.rnea(pm, pd, q, v, a),
        "crba": lambda q, v, a: pin.crba(pm, pd, q),
        "aba": lambda q, v, a: pin.aba(pm, pd, q, v, a),
        "frame_jacobian": lambda q, v, a: pin.computeFrameJacobian(pm, pd, q, fid_pin),
    }
    return ours, theirs


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=15)
    p.add_argument("--calls", type=int, default=20000)
    p.add_argument("--batch", type=int, default=100000)
    args = p.parse_args()
    rng = np.random.default_rng(0)
    print(f"nullspace {ns.__version__}, pinocchio {pin.__version__}, numpy {np.__version__}")
    print(f"per call, µs (median of {args.rounds} interleaved rounds of {args.calls} calls)")
    print(f"{'robot':6} {'kernel':15} {'nullspace':>10} {'pinocchio':>10} {'ratio':>7}")
    for name, model, pm, frame in robots():
        states = [
            (rng.uniform(-1.5, 1.5, model.nq), rng.uniform(-1, 1, model.nv), rng.uniform(-1, 1, model.nv))
            for _ in range(100)
        ]
        ours, theirs = kernels(model, pm, frame)
        for kernel in ours:
            t_ours, t_pin = [], []
            for _ in range(args.rounds):
                t_ours.append(per_call(ours[kernel], states, args.calls))
                t_pin.append(per_call(theirs[kernel], states, args.calls))
            a, b = statistics.median(t_ours) * 1e6, statistics.median(t_pin) * 1e6
            print(f"{name:6} {kernel:15} {a:10.3f} {b:10.3f} {a / b:7.2f}")
    print(f"\nbatch: rnea over {args.batch} states, seconds (median of 5), states per second")
    for name, model, pm, _ in robots():
        n = args.batch
        q = rng.uniform(-1.5, 1.5, (n, model.nq))
        v = rng.uniform(-1, 1, (n, model.nv))
        a = rng.uniform(-1, 1, (n, model.nv))
        data, pd = model.data(), pm.createData()

        def loop_ours():
            return [ns.rnea(model, data, q[i], v[i], a[i]) for i in range(n)]

        def loop_pin():
            return [pin.rnea(pm, pd, q[i], v[i], a[i]) for i in range(n)]

        runs = {
            "python loop, nullspace": loop_ours,
            "python loop, pinocchio": loop_pin,
            "rnea_batch threads=1": lambda: ns.rnea_batch(model, q, v, a, threads=1),
            "rnea_batch threads=2": lambda: ns.rnea_batch(model, q, v, a, threads=2),
        }
        times = {k: [] for k in runs}
        for _ in range(5):
            for k, f in runs.items():
                start = time.perf_counter()
                f()
                times[k].append(time.perf_counter() - start)
        med = {k: statistics.median(t) for k, t in times.items()}
        base = med["python loop, nullspace"]
        for k, t in med.items():
            print(f"{name:6} {k:24} {t:8.4f} s {n / t:12,.0f}/s  {base / t:6.1f}x the nullspace loop")
        print(f"{name:6} scaling 1 -> 2 threads: {med['rnea_batch threads=1'] / med['rnea_batch threads=2']:.2f}x")


if __name__ == "__main__":
    main()
