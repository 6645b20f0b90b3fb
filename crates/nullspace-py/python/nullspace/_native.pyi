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

# tasks, stacks, solvers, analysis, constraints and constrained dynamics, simulation, IK,
# closed forms, scenarios (pyhigh: tasks.rs, solvers.rs, analyze.rs, constrained.rs,
# simulate.rs, ik.rs, derive.rs, scenario.rs)

from typing import Any, Callable

Components = Union[str, Sequence[int]]

# ---------------------------------------------------------------- tasks (tasks.rs)

class Task:
    """One task of a stack: a name, what it controls (frames by name) and an optional
    target (roll-pitch-yaw for orientation, [x, y, z, roll, pitch, yaw] for pose)."""

    @staticmethod
    def position(
        name: str,
        frame: str,
        components: Components | None = None,
        point: ArrayLike | None = None,
        target: ArrayLike | None = None,
    ) -> Task:
        """World components ("xy" or indices) of a point of a frame."""
    @staticmethod
    def orientation(name: str, frame: str, target: ArrayLike | None = None) -> Task:
        """f = log(R), e = log(R_target Rᵀ)."""
    @staticmethod
    def pose(name: str, frame: str, target: ArrayLike | None = None) -> Task:
        """Position and orientation (6 rows)."""
    @staticmethod
    def joint(name: str, coordinates: Sequence[int | str], target: ArrayLike | None = None) -> Task:
        """Chosen generalized coordinates (indices or names)."""
    @staticmethod
    def com(name: str, components: Components | None = None, target: ArrayLike | None = None) -> Task:
        """Components of the centre of mass."""
    @staticmethod
    def linear(name: str, matrix: ArrayLike, target: ArrayLike | None = None) -> Task:
        """f = A q."""
    @staticmethod
    def relative_position(
        name: str,
        frame: str,
        relative_to: str,
        components: Components | None = None,
        point: ArrayLike | None = None,
        relative_point: ArrayLike | None = None,
        target: ArrayLike | None = None,
    ) -> Task:
        """A point of `frame` relative to a point of `relative_to`, in its axes."""
    @staticmethod
    def formula(name: str, expression: str, target: ArrayLike | None = None) -> Task:
        """A scalar formula of the coordinates."""
    @property
    def name(self) -> str: ...
    @property
    def target(self) -> list[float] | None: ...
    def with_target(self, target: ArrayLike) -> Task:
        """The same task with another target."""

class Inequality:
    """An inequality task for method="hqp": K (f_min − f) ≤ J q̇ ≤ K (f_max − f)."""

    @staticmethod
    def plane(
        name: str, frame: str, normal: ArrayLike, offset: float, point: ArrayLike | None = None, gain: float = 10.0
    ) -> Inequality:
        """normal · p ≥ offset."""
    @staticmethod
    def distance(
        name: str,
        frame: str,
        center: ArrayLike,
        min: float = 0.0,
        max: float = ...,
        point: ArrayLike | None = None,
        gain: float = 10.0,
    ) -> Inequality:
        """‖p − center‖ in [min, max]."""
    @staticmethod
    def position(
        name: str,
        frame: str,
        lower: Sequence[float | None] | float | None,
        upper: Sequence[float | None] | float | None,
        components: Components | None = None,
        point: ArrayLike | None = None,
        gain: float = 10.0,
    ) -> Inequality:
        """World components of a point within bounds (None: open)."""
    @staticmethod
    def joint_limits(name: str, margin: float = 0.0, gain: float = 10.0) -> Inequality:
        """Every coordinate within its position limits less `margin`."""
    @staticmethod
    def bounds(
        task: Task, lower: Sequence[float | None] | float | None, upper: Sequence[float | None] | float | None, gain: float = 10.0
    ) -> Inequality:
        """Any task's value within bounds."""
    @property
    def name(self) -> str: ...

class Stack:
    """Prioritised levels of tasks (and inequalities) on a model."""

    def __init__(
        self, model: Model, tasks: Sequence[Task | Inequality], levels: Sequence[Sequence[str | int]] | None = None
    ) -> None: ...
    @property
    def task_names(self) -> list[str]: ...
    @property
    def levels(self) -> list[list[int]]: ...
    @property
    def level_dims(self) -> list[int]: ...
    @property
    def task_dims(self) -> list[int]: ...
    @property
    def has_inequalities(self) -> bool: ...
    def evaluate(self, q: ArrayLike, v: ArrayLike | None = None) -> dict[str, dict[str, npt.NDArray[np.float64]]]:
        """{task: {"value", "error", "jacobian", "drift" (with v)}}."""
    def __len__(self) -> int: ...

# ---------------------------------------------------------------- solvers (solvers.rs)

class SolveResult:
    """Method, status, per-level scales, saturated joints, HQP slacks and active set, and
    per-level reports."""

    method: str
    status: str
    scales: list[float]
    saturated: list[str]
    slacks: list[float]
    active_set: dict[str, str]
    levels: list[dict[str, Any]]

def solve(
    stack: Stack,
    q: ArrayLike,
    rhs: Sequence[ArrayLike] | Mapping[str, ArrayLike],
    method: str = "exact",
    v: ArrayLike | None = None,
    level: str = "velocity",
    bounds: tuple[ArrayLike, ArrayLike] | None = None,
    dt: float = 0.01,
    acceleration_limits: ArrayLike | None = None,
    rank_tolerance: float = 1e-9,
    damping_threshold: float = 0.05,
    max_damping: float = 0.05,
    weights: ArrayLike | None = None,
) -> tuple[Vector, SolveResult]:
    """Solves the stack: exact, damped, weighted, sns/fsns, osns/fosns or hqp."""

# ---------------------------------------------------------------- analyze (analyze.rs)

class Analysis:
    """The singularity analysis of a stack at one configuration."""

    @property
    def kind(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def classification(self) -> dict[str, Any]: ...
    @property
    def tasks(self) -> list[dict[str, Any]]: ...
    @property
    def levels(self) -> list[dict[str, Any]]: ...
    @property
    def extended(self) -> dict[str, Any]: ...

def analyze(stack: Stack, q: ArrayLike, rank_tolerance: float = 1e-9, near_singular_ratio: float = 1e-3) -> Analysis:
    """The classification and diagnostics at q."""

def analyze_batch(
    stack: Stack,
    qs: ArrayLike,
    rank_tolerance: float = 1e-9,
    near_singular_ratio: float = 1e-3,
    threads: int | None = None,
) -> dict[str, Any]:
    """Over (N, nq) configurations, across cores: kind (codes into kinds), sigma_min,
    condition_number, det."""

# ---------------------------------------------------------------- constraints (constrained.rs)

class Constraint:
    """One holonomic constraint h(q) = 0."""

    @staticmethod
    def point_coordinate(name: str, frame: str, component: str | int, value: float, point: ArrayLike | None = None) -> Constraint: ...
    @staticmethod
    def point_on_line(name: str, frame: str, line_point: ArrayLike, direction: ArrayLike, point: ArrayLike | None = None) -> Constraint: ...
    @staticmethod
    def point_on_plane(name: str, frame: str, plane_point: ArrayLike, normal: ArrayLike, point: ArrayLike | None = None) -> Constraint: ...
    @staticmethod
    def point_at_position(name: str, frame: str, position: ArrayLike, point: ArrayLike | None = None) -> Constraint: ...
    @staticmethod
    def point_to_point(
        name: str, frame_a: str, frame_b: str, point_a: ArrayLike | None = None, point_b: ArrayLike | None = None, components: str = "xyz"
    ) -> Constraint: ...
    @staticmethod
    def weld(name: str, frame_a: str, frame_b: str, offset: ArrayLike | None = None) -> Constraint:
        """frame_b welded to frame_a at the 4×4 placement a_from_b (6 rows)."""
    @staticmethod
    def joint_value(name: str, coordinate: int, value: float) -> Constraint: ...
    @staticmethod
    def linear(name: str, coefficients: ArrayLike, value: float) -> Constraint: ...
    @staticmethod
    def formula(name: str, expression: str) -> Constraint: ...
    @property
    def name(self) -> str: ...

class ConstraintSet:
    """Constraints on a model."""

    def __init__(self, model: Model, constraints: Sequence[Constraint], parameters: Mapping[str, float] | None = None) -> None: ...
    @property
    def dim(self) -> int: ...
    @property
    def row_labels(self) -> list[str]: ...
    def evaluate(self, q: ArrayLike, v: ArrayLike) -> dict[str, npt.NDArray[np.float64]]:
        """h, A, adot_qdot, Adot."""

class ConstrainedDynamics:
    """B, nle, c, g, h, A, Adot, adot_qdot, S, A_B_pinv, N, qdd, lam (B q̈ + n = u + Aᵀλ),
    constraint_force, rank, method."""

    B: Matrix
    nle: Vector
    c: Vector
    g: Vector
    h: Vector
    A: Matrix
    Adot: Matrix
    adot_qdot: Vector
    S: Matrix
    A_B_pinv: Matrix
    N: Matrix
    qdd: Vector
    lam: Vector
    constraint_force: Vector
    rank: int
    method: str

def constrained_dynamics(constraints: ConstraintSet, q: ArrayLike, v: ArrayLike, u: ArrayLike, method: str = "kkt") -> ConstrainedDynamics:
    """q̈ and λ by "kkt" or "projection", with every matrix on the way."""

# ---------------------------------------------------------------- simulate (simulate.rs)

class SimulationResult:
    """t, q, v, u, lam, h, energy, scales (arrays), summary, limits, row_labels."""

    t: Vector
    q: Matrix
    v: Matrix
    u: Matrix
    lam: Matrix
    h: Matrix
    energy: Vector
    scales: Matrix
    summary: dict[str, Any]
    limits: list[dict[str, Any]]
    row_labels: list[str]

def simulate(
    model: Model,
    q0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    u: ArrayLike | None = None,
    pd: Mapping[str, Any] | None = None,
    constraints: ConstraintSet | None = None,
    duration: float = 2.0,
    dt: float = 1e-3,
    integrator: str = "rk4",
    sample_dt: float = 0.01,
    baumgarte: tuple[float, float] | None = None,
    project: bool = True,
    method: str = "kkt",
    friction: bool = True,
    max_steps: float | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-10,
) -> SimulationResult:
    """Simulates the (constrained) dynamics."""

# ---------------------------------------------------------------- ik (ik.rs)

class IkResult:
    """q, status ("converged", "not reachable", "stalled"), converged, reason, residuals,
    at_limit, singular, iterations, total_iterations, runs, best_run, seconds."""

    q: Vector
    status: str
    converged: bool
    reason: str
    residuals: list[dict[str, Any]]
    at_limit: list[str]
    singular: bool
    iterations: int
    total_iterations: int
    runs: int
    best_run: int
    seconds: float

def ik(
    model: Model,
    frame: str,
    target: ArrayLike,
    q0: ArrayLike | None = None,
    tolerance: float = 1e-6,
    max_iterations: int = 500,
    restarts: int = 0,
    seed: int = 0,
    limits: bool = True,
) -> IkResult:
    """IK of a frame to a position (3) or pose (6: x, y, z, roll, pitch, yaw)."""

def ik_stack(
    stack: Stack,
    q0: ArrayLike | None = None,
    tolerance: float = 1e-6,
    max_iterations: int = 500,
    restarts: int = 0,
    seed: int = 0,
    limits: bool = True,
) -> IkResult:
    """IK of a whole stack (every task with a target)."""

# ---------------------------------------------------------------- derive (derive.rs)

class ClosedForm:
    """One derived quantity; call it for its value."""

    @property
    def name(self) -> str: ...
    @property
    def title(self) -> str: ...
    @property
    def group(self) -> str: ...
    @property
    def shape(self) -> tuple[int, int]: ...
    @property
    def text(self) -> list[str]: ...
    @property
    def latex(self) -> list[str]: ...
    @property
    def python(self) -> list[str]: ...
    @property
    def denominator(self) -> str | None: ...
    @property
    def check(self) -> float | None: ...
    def __call__(self, q: ArrayLike, qd: ArrayLike | None = None, parameters: ArrayLike | None = None) -> Matrix: ...

class Derivation:
    """The closed forms of a scenario."""

    @property
    def names(self) -> list[str]: ...
    @property
    def text(self) -> str: ...
    @property
    def latex(self) -> str: ...
    @property
    def python_source(self) -> str: ...
    @property
    def notes(self) -> list[str]: ...
    @property
    def parameters(self) -> list[tuple[str, float]]: ...
    def functions(self) -> dict[str, Callable[..., list[list[float]]]]:
        """The generated Python source, compiled: {name: f(q, qd, p=PARAMETERS)}."""
    def __getitem__(self, name: str) -> ClosedForm: ...
    def __len__(self) -> int: ...

def derive(scenario: Scenario, what: str | None = None, numeric: Sequence[str] | None = None, budget: float = 20.0) -> Derivation:
    """The closed forms, checked against the numeric algorithms."""

# ---------------------------------------------------------------- scenarios (scenario.rs)

class ClikResult:
    """t, q, qdot, errors ({task: (N, m)}), sigma_min, damping, scales, solver, outcome,
    steps, steps_scaled."""

    t: Vector
    q: Matrix
    qdot: Matrix
    errors: dict[str, Matrix]
    sigma_min: Matrix
    damping: Matrix
    scales: Matrix
    solver: str
    outcome: str
    steps: int
    steps_scaled: int

class Scenario:
    """A scenario file and the runs it composes."""

    @staticmethod
    def from_toml(path: Union[str, PathLike[str]], params: Sequence[tuple[str, float]] | None = None) -> Scenario: ...
    @staticmethod
    def builtin(name: str, params: Sequence[tuple[str, float]] | None = None) -> Scenario: ...
    @staticmethod
    def from_str(text: str, source: str = "<string>", params: Sequence[tuple[str, float]] | None = None) -> Scenario: ...
    @property
    def name(self) -> str: ...
    @property
    def model(self) -> Model: ...
    @property
    def stack(self) -> Stack | None: ...
    @property
    def constraints(self) -> ConstraintSet: ...
    @property
    def initial_q(self) -> Vector: ...
    @property
    def initial_v(self) -> Vector: ...
    @property
    def parameters(self) -> dict[str, float]: ...
    def clik(self, method: str | None = None) -> ClikResult: ...
    def simulate(self, duration: float | None = None) -> SimulationResult: ...
    def ik(
        self, at: float | None = None, tolerance: float = 1e-6, max_iterations: int = 500, restarts: int = 0, seed: int = 0, limits: bool = True
    ) -> IkResult: ...
