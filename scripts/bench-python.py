#!/usr/bin/env python3
"""Per-call time from Python of rnea, crba, aba and frame_jacobian on the Panda (fingers
locked) and the UR5, nullspace against Pinocchio (`pin`) in the same process, same states;
and batch throughput (rnea_batch over 10^5 states: speed-up over the Python loop, 1 vs 2
threads).

    python scripts/bench-python.py [--rounds 15] [--calls 20000] [--batch 100000] [--clock cpu]

Needs `nullspace` (pip install ./crates/nullspace-py) and `pin` (PyPI) in the same venv.
The machine may be loaded: the libraries are interleaved call block by call block, each
figure is the median over the rounds, and the ratio (ours / Pinocchio's) is the number to
read. `--clock cpu` (the default) times the process's CPU time, which a loaded machine
inflates far less than the wall clock (preemption is not counted); `--clock wall` the wall
clock. The per-call table also splits a call of ours: "parse" reads rnea's arguments and
returns None, "output" also returns an (nv,) array as rnea does (`_probe_parse`,
`_probe_output`),
and "loop" is the Python loop with a call of nothing. The batch table is wall clock (CPU
time would hide the threads), with the CPU time per state on one thread beside it.
Never a test: timings are not asserted.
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


CLOCK = {"cpu": time.process_time, "wall": time.perf_counter}


def per_call(fn, states, calls, clock=time.process_time):
    """Seconds per call of fn(q, v, a) over `calls` calls cycling through `states`."""
    n = len(states)
    start = clock()
    for i in range(calls):
        fn(*states[i % n])
    return (clock() - start) / calls


def overheads(model, states, rounds, calls, clock):
    """Median seconds per call of the Python loop alone, of `_probe_parse` and of
    `_probe_output` (rnea's arguments, interleaved)."""
    native, data = ns._native, model.data()
    probes = {
        "loop": lambda q, v, a: None,
        "parse": lambda q, v, a: native._probe_parse(model, data, q, v, a),
        "output": lambda q, v, a: native._probe_output(model, data, q, v, a),
    }
    times = {k: [] for k in probes}
    for _ in range(rounds):
        for k, f in probes.items():
            times[k].append(per_call(f, states, calls, clock))
    return {k: statistics.median(t) for k, t in times.items()}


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
    p.add_argument("--clock", choices=sorted(CLOCK), default="cpu")
    args = p.parse_args()
    clock = CLOCK[args.clock]
    rng = np.random.default_rng(0)
    print(f"nullspace {ns.__version__}, pinocchio {pin.__version__}, numpy {np.__version__}")
    print(f"per call, µs of {args.clock} time (median of {args.rounds} interleaved rounds of {args.calls} calls)")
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
                t_ours.append(per_call(ours[kernel], states, args.calls, clock))
                t_pin.append(per_call(theirs[kernel], states, args.calls, clock))
            a, b = statistics.median(t_ours) * 1e6, statistics.median(t_pin) * 1e6
            print(f"{name:6} {kernel:15} {a:10.3f} {b:10.3f} {a / b:7.2f}")
        if not hasattr(ns._native, "_probe_parse"):
            continue  # a build before the probes
        split = overheads(model, states, args.rounds, args.calls, clock)
        loop, parse, output = (split[k] * 1e6 for k in ("loop", "parse", "output"))
        print(
            f"{name:6} of a call of ours: Python loop {loop:.3f}, argument parsing "
            f"{parse - loop:.3f}, output array {output - parse:.3f} (the rest is the kernel)"
        )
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
        cpu_one = []
        for _ in range(5):
            for k, f in runs.items():
                start, cpu = time.perf_counter(), time.process_time()
                f()
                times[k].append(time.perf_counter() - start)
                if k == "rnea_batch threads=1":
                    cpu_one.append(time.process_time() - cpu)
        med = {k: statistics.median(t) for k, t in times.items()}
        base = med["python loop, nullspace"]
        for k, t in med.items():
            print(f"{name:6} {k:24} {t:8.4f} s {n / t:12,.0f}/s  {base / t:6.1f}x the nullspace loop")
        print(f"{name:6} scaling 1 -> 2 threads: {med['rnea_batch threads=1'] / med['rnea_batch threads=2']:.2f}x")
        print(f"{name:6} rnea_batch threads=1: {statistics.median(cpu_one) / n * 1e6:.3f} µs of CPU per state")
        small = {t: [] for t in (1, 2, None)}
        qs, vs, as_ = q[:100], v[:100], a[:100]
        for _ in range(9):
            for t in small:
                start = time.perf_counter()
                for _ in range(20):
                    ns.rnea_batch(model, qs, vs, as_, threads=t)
                small[t].append((time.perf_counter() - start) / 20)
        print(
            f"{name:6} rnea_batch of 100 states, µs per call: "
            + ", ".join(f"threads={t} {statistics.median(x) * 1e6:.0f}" for t, x in small.items())
        )


if __name__ == "__main__":
    main()
