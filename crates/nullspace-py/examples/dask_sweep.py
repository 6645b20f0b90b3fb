"""A gravity-torque sweep of the Panda over many configurations with Dask distributed.

Each task runs `rnea_batch` on one chunk of states (the GIL is released inside, so the
threads of a worker run in parallel); the model is shipped to the workers once (models
pickle). Run:  python crates/nullspace-py/examples/dask_sweep.py [N]

The same pattern with Ray (not needed by the tests):

    import ray
    ray.init()
    model_ref = ray.put(model)                       # pickled once, shared by the workers
    rnea_remote = ray.remote(lambda m, q, v, a: ns.rnea_batch(m, q, v, a))
    parts = ray.get([rnea_remote.remote(model_ref, qc, vc, ac) for qc, vc, ac in chunks])
"""

import sys
import time

import numpy as np
from distributed import Client, LocalCluster

import nullspace as ns


def gravity_chunk(model, q):
    zeros = np.zeros((len(q), model.nv))
    return ns.rnea_batch(model, q, zeros, zeros)  # v = a = 0: τ = g(q)


def main(n=200_000, chunk=20_000):
    model = ns.Model.builtin("panda", lock={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    q = np.random.default_rng(0).uniform(-2.5, 2.5, (n, model.nq))
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            shipped = client.scatter(model, broadcast=True)
            start = time.perf_counter()
            futures = [client.submit(gravity_chunk, shipped, q[i : i + chunk]) for i in range(0, n, chunk)]
            tau = np.concatenate(client.gather(futures))
            elapsed = time.perf_counter() - start
    local = gravity_chunk(model, q)
    assert np.array_equal(tau, local)
    worst = np.abs(tau).max(axis=0)
    print(f"{n} configurations in {elapsed:.2f} s on the cluster ({n / elapsed:,.0f} per s)")
    print("largest gravity torque per joint (N·m):", np.round(worst, 2))


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200_000)
