"""The batch functions inside Dask distributed: a LocalCluster with in-process workers maps
rnea_batch over chunks of states; the model is shipped to the workers (it pickles) and the
results equal a local run. Skipped when dask[distributed] is not installed."""

import numpy as np
import pytest

import nullspace as ns
from conftest import FINGERS, URDF

distributed = pytest.importorskip("distributed")


def rnea_chunk(model, q, v, a):
    """Runs on a worker: the model arrives pickled."""
    return ns.rnea_batch(model, q, v, a, threads=1)


def test_rnea_batch_over_a_local_cluster():
    model = ns.Model.from_urdf(URDF / "panda.urdf", lock=FINGERS)
    rng = np.random.default_rng(11)
    n, chunks = 4000, 8
    q = rng.uniform(-1.5, 1.5, (n, model.nq))
    v = rng.uniform(-1, 1, (n, model.nv))
    a = rng.uniform(-1, 1, (n, model.nv))
    local = ns.rnea_batch(model, q, v, a)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            shipped = client.scatter(model, broadcast=True)
            futures = [
                client.submit(rnea_chunk, shipped, qc, vc, ac)
                for qc, vc, ac in zip(np.array_split(q, chunks), np.array_split(v, chunks), np.array_split(a, chunks))
            ]
            remote = np.concatenate(client.gather(futures))
    np.testing.assert_array_equal(remote, local)
    # in-process workers may skip serialization: Dask's own serializer, as a worker process
    # or a remote machine would use it, rebuilds the same model
    from distributed.protocol import deserialize, serialize

    header, frames = serialize(model)
    assert header["serializer"] in ("pickle", "dask")
    back = deserialize(header, frames)
    assert back.names == model.names
    np.testing.assert_array_equal(ns.rnea_batch(back, q, v, a), local)
