#!/usr/bin/env python3
"""Pinocchio oracle for crates/nullspace/tests/data/vendor_loading/nonphysical.urdf: a model
whose links carry non-physical inertias (kept as given, as Pinocchio keeps them). Writes
crba, rnea and nle at fixed-seed states to nonphysical_pinocchio.json next to the URDF.

Usage: /work/venv-pin/bin/python scripts/vendor-loading-oracle.py
"""
import json
import os

import numpy as np
import pinocchio as pin

HERE = os.path.join(os.path.dirname(__file__), "..", "crates", "nullspace", "tests", "data",
                    "vendor_loading")
model = pin.buildModelFromUrdf(os.path.join(HERE, "nonphysical.urdf"))
data = model.createData()
rng = np.random.default_rng(11)
states = []
for _ in range(4):
    q = rng.uniform(-1.5, 1.5, model.nq)
    v = rng.uniform(-1, 1, model.nv)
    a = rng.uniform(-1, 1, model.nv)
    b = pin.crba(model, data, q)
    b = np.triu(b) + np.triu(b, 1).T
    states.append({
        "q": q.tolist(), "v": v.tolist(), "a": a.tolist(),
        "crba": b.tolist(),
        "rnea": pin.rnea(model, data, q, v, a).tolist(),
        "nle": pin.nonLinearEffects(model, data, q, v).tolist(),
    })
out = {"generator": "scripts/vendor-loading-oracle.py", "pinocchio": pin.__version__,
       "model": "nonphysical.urdf", "states": states}
with open(os.path.join(HERE, "nonphysical_pinocchio.json"), "w") as f:
    json.dump(out, f, indent=1)
print("wrote", len(states), "states")
