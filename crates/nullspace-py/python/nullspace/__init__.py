"""nullspace: kinematics, task Jacobians, singularity analysis, task-priority IK and
rigid-body dynamics for redundant robot manipulators, with numpy in and out.

Call shapes follow Pinocchio's Python bindings::

    import numpy as np
    import nullspace as ns

    model = ns.Model.builtin("panda", lock={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    data = model.data()
    q, v, a = model.neutral(), np.zeros(model.nv), np.zeros(model.nv)
    tau = ns.rnea(model, data, q, v, a)             # inverse dynamics, (nv,)
    M = ns.crba(model, data, q)                      # mass matrix, (nv, nv)
    J = ns.frame_jacobian(model, data, q, "panda_hand", reference="local_world_aligned")
    taus = ns.rnea_batch(model, np.tile(q, (1000, 1)), np.zeros((1000, model.nv)),
                         np.zeros((1000, model.nv)))   # (1000, nv), across cores

Errors are :class:`NullspaceError` subclasses (``ArgumentError``, ``ModelError``,
``NumericError``, ``LoadError``, ``IoError``) carrying the library's message.
"""

from ._errors import (
    ArgumentError,
    IoError,
    LoadError,
    ModelError,
    NullspaceError,
    NumericError,
)
from ._native import *  # noqa: F401,F403
from ._native import __version__

__all__ = [name for name in dir() if not name.startswith("_")]
