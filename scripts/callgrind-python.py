#!/usr/bin/env python3
"""Instructions per call from Python of rnea, crba, aba and frame_jacobian, nullspace against
Pinocchio (`pin`), counted by callgrind in one Python process (deterministic, unlike the
timings of `scripts/bench-python.py` on a loaded machine; same robots, states and calls).

    valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file=/tmp/cg.%p \\
        python scripts/callgrind-python.py [--calls 2000] [--kernels rnea,crba]

(`scripts/callgrind-python.sh` runs exactly that and prints the table.) Each case counts
its loop twice, over N and 2N calls, with collection on for the loop only (a tiny C helper,
compiled on first use, toggles it through callgrind's client requests); the difference over
N is the cost of one call from the Python loop: the loop, the lambda, the argument parsing,
the kernel and the output array, as a user's loop pays them. `--kernels loop,parse,output`
split a call as bench-python.py does (the Python loop alone; rnea's arguments read, then
nothing or a new (nv,) array; Pinocchio's column is then the loop alone). Run outside valgrind, the
script only checks that it runs (the counts are zero).
"""

import argparse
import ctypes
import importlib.util
import pathlib
import subprocess
import tempfile

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
HELPER_C = r"""
#include <valgrind/callgrind.h>
void cg_toggle(void) { CALLGRIND_TOGGLE_COLLECT; }
void cg_dump(const char *name) { CALLGRIND_DUMP_STATS_AT(name); }
"""


def helper():
    """The toggle/dump helper (compiled once into the temp directory)."""
    out = pathlib.Path(tempfile.gettempdir()) / "nullspace-cg-helper.so"
    if not out.exists():
        src = out.with_suffix(".c")
        src.write_text(HELPER_C)
        subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-o", str(out), str(src)], check=True)
    lib = ctypes.CDLL(str(out))
    lib.cg_dump.argtypes = [ctypes.c_char_p]
    return lib


def bench_module():
    """`scripts/bench-python.py` (its robots and call shapes), imported by path."""
    spec = importlib.util.spec_from_file_location("bench_python", HERE / "bench-python.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--calls", type=int, default=2000)
    p.add_argument("--kernels", default="rnea,crba,aba,frame_jacobian")
    p.add_argument("--robots", default="panda,ur5")
    args = p.parse_args()
    lib, bench = helper(), bench_module()
    wanted, robots = args.kernels.split(","), args.robots.split(",")
    rng = np.random.default_rng(0)
    for name, model, pm, frame in bench.robots():
        states = [
            (rng.uniform(-1.5, 1.5, model.nq), rng.uniform(-1, 1, model.nv), rng.uniform(-1, 1, model.nv))
            for _ in range(100)
        ]
        if name not in robots:
            continue
        ours, theirs = bench.kernels(model, pm, frame)
        data, native = model.data(), bench.ns._native
        ours["loop"] = theirs["loop"] = lambda q, v, a: None
        ours["parse"] = lambda q, v, a: native._probe_parse(model, data, q, v, a)
        ours["output"] = lambda q, v, a: native._probe_output(model, data, q, v, a)
        theirs["parse"] = theirs["output"] = theirs["loop"]
        for kernel in wanted:
            for lib_name, fn in (("nullspace", ours[kernel]), ("pinocchio", theirs[kernel])):
                fn(*states[0])  # warm: first-call costs (caches, lazy imports) out of the count
                for n in (args.calls, 2 * args.calls):
                    lib.cg_toggle()
                    for i in range(n):
                        fn(*states[i % 100])
                    lib.cg_toggle()
                    lib.cg_dump(f"{name}/{kernel}/{lib_name}/{n}".encode())


if __name__ == "__main__":
    main()
