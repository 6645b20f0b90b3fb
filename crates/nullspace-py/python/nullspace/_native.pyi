"""Type stubs of the native module ``nullspace._native`` (everything is re-exported by
``nullspace``). Arrays are float64 numpy arrays; inputs may be any array-like of numbers,
C or F order."""

from os import PathLike
from typing import Mapping, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
Vector = npt.NDArray[np.float64]
Matrix = npt.NDArray[np.float64]
Frame = Union[str, int]
Lock = Mapping[str, Union[float, Sequence[float]]]

# ---------------------------------------------------------------- model (model.rs)

class Model:
    """A robot model: joints, bodies, frames, inertias, limits. Immutable, shared between
    threads, picklable (as its TOML description)."""

    @staticmethod
    def from_urdf(
        path: Union[str, PathLike[str]], lock: Lock | None = None, root: str | None = None
    ) -> Model:
        """Loads a URDF file; `lock` freezes joints, `root` is "fixed", "free-flyer" or
        "planar"."""
    @staticmethod
    def from_toml(
        path: Union[str, PathLike[str]], lock: Lock | None = None, root: str | None = None
    ) -> Model:
        """Loads a model TOML file."""
    @staticmethod
    def from_toml_string(text: str, source: str = "<string>") -> Model:
        """Reads a model from the text of a model TOML file."""
    @staticmethod
    def builtin(name: str, lock: Lock | None = None, root: str | None = None) -> Model:
        """A model built into the library ("panda", "ur5", "planar3r", ...)."""
    @staticmethod
    def load(spec: str, lock: Lock | None = None, root: str | None = None) -> Model:
        """A model from "builtin:NAME", a .urdf or a .toml file."""
    def data(self) -> Data:
        """A new workspace for this model."""
    @property
    def name(self) -> str: ...
    @property
    def nq(self) -> int:
        """Length of q."""
    @property
    def nv(self) -> int:
        """Length of v, a and tau."""
    @property
    def njoints(self) -> int: ...
    @property
    def names(self) -> list[str]:
        """The joints' names."""
    @property
    def coordinate_names(self) -> list[str]: ...
    @property
    def velocity_names(self) -> list[str]: ...
    @property
    def frame_names(self) -> list[str]: ...
    def frame_id(self, name: str) -> int: ...
    @property
    def gravity(self) -> Vector: ...
    @property
    def total_mass(self) -> float: ...
    def neutral(self) -> Vector: ...
    def random_configuration(self, seed: int = 0) -> Vector: ...
    @property
    def notes(self) -> list[str]: ...
    def to_toml(self) -> str: ...
    def __reduce__(self) -> tuple[object, tuple[str, str]]: ...

class Data:
    """The workspace of a model (one per thread)."""

    def __init__(self, model: Model) -> None: ...

# ---------------------------------------------------------------- kinematics (kinematics.rs)

def forward_kinematics(model: Model, data: Data, q: ArrayLike) -> None:
    """Placements of every body and frame for q, stored in data."""

def frame_placement(model: Model, data: Data, q: ArrayLike, frame: Frame) -> Matrix:
    """The 4x4 homogeneous placement world_from_frame for q."""

def frame_jacobian(
    model: Model, data: Data, q: ArrayLike, frame: Frame, reference: str = "local"
) -> Matrix:
    """The 6 x nv Jacobian of frame, rows [linear; angular]; reference "local" (Pinocchio's
    default), "local_world_aligned" or "world"."""
def frame_velocity(model: Model, data: Data, q: ArrayLike, v: ArrayLike, frame: Frame) -> Vector:
    """[pdot; omega] of the frame origin in world axes, shape (6,)."""
def frame_drift(model: Model, data: Data, q: ArrayLike, v: ArrayLike, frame: Frame) -> Vector:
    """The classical acceleration [pddot; omegadot] of the frame origin at qddot = 0 (Jdot v),
    world axes, shape (6,)."""
def center_of_mass(model: Model, data: Data, q: ArrayLike) -> Vector:
    """The centre of mass, world axes, shape (3,)."""
def center_of_mass_jacobian(model: Model, data: Data, q: ArrayLike) -> Matrix:
    """The 3 x nv Jacobian of the centre of mass."""

# ---------------------------------------------------------------- dynamics (dynamics.rs)

def rnea(model: Model, data: Data, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> Vector:
    """Inverse dynamics tau = B(q) a + C(q, v) v + g(q), shape (nv,)."""
def nle(model: Model, data: Data, q: ArrayLike, v: ArrayLike) -> Vector:
    """Nonlinear effects C(q, v) v + g(q), shape (nv,)."""
def gravity(model: Model, data: Data, q: ArrayLike) -> Vector:
    """Generalized gravity g(q), shape (nv,)."""
def crba(model: Model, data: Data, q: ArrayLike) -> Matrix:
    """Mass matrix B(q), shape (nv, nv), both triangles."""
def aba(model: Model, data: Data, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> Vector:
    """Forward dynamics B(q)^-1 (tau - C(q, v) v - g(q)), shape (nv,)."""
def minverse(model: Model, data: Data, q: ArrayLike) -> Matrix:
    """B(q)^-1, shape (nv, nv)."""
def coriolis_matrix(model: Model, data: Data, q: ArrayLike, v: ArrayLike) -> Matrix:
    """Coriolis matrix C(q, v), shape (nv, nv)."""
def kinetic_energy(model: Model, data: Data, q: ArrayLike, v: ArrayLike) -> float:
    """Kinetic energy 1/2 v^T B(q) v, J."""
def potential_energy(model: Model, data: Data, q: ArrayLike) -> float:
    """Potential energy of gravity, J."""

# ---------------------------------------------------------------- batch (batch.rs)
# Rows are states; the GIL is released; threads=None uses one thread per core.

def rnea_batch(
    model: Model, q: ArrayLike, v: ArrayLike, a: ArrayLike, threads: int | None = None
) -> Matrix:
    """Inverse dynamics of N states: (N, nq), (N, nv), (N, nv) -> (N, nv)."""
def aba_batch(
    model: Model, q: ArrayLike, v: ArrayLike, tau: ArrayLike, threads: int | None = None
) -> Matrix:
    """Forward dynamics of N states -> (N, nv)."""
def crba_batch(model: Model, q: ArrayLike, threads: int | None = None) -> npt.NDArray[np.float64]:
    """Mass matrices of N states -> (N, nv, nv)."""
def frame_placements_batch(
    model: Model, q: ArrayLike, frames: Sequence[Frame] | None = None, threads: int | None = None
) -> npt.NDArray[np.float64]:
    """Homogeneous placements of frames (default: all) for N states -> (N, F, 4, 4)."""

# ---------------------------------------------------------------- high-level API

# the high-level half (pyhigh): tasks, solvers, analyze, constraints, simulate, ik, derive, scenarios
from ._high import *  # noqa: F401,F403
