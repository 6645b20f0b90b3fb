"""The type stubs of the high-level API (the pyhigh section of python/nullspace/_native.pyi)
name every class and function of the high-level half, with their methods and attributes;
each has a docstring."""

import ast
import pathlib

import nullspace._native as native

STUB = pathlib.Path(__file__).resolve().parents[1] / "python" / "nullspace" / "_native.pyi"
HIGH = ["Task", "Inequality", "Stack", "SolveResult", "solve", "Analysis", "analyze",
        "analyze_batch", "Constraint", "ConstraintSet", "ConstrainedDynamics",
        "constrained_dynamics", "SimulationResult", "simulate", "IkResult", "ik", "ik_stack",
        "ClosedForm", "Derivation", "derive", "ClikResult", "Scenario"]


def test_stubs_match_the_module():
    tree = ast.parse(STUB.read_text())
    defined = {n.name: n for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    assert set(HIGH) <= set(defined)
    for name in HIGH:
        node = defined[name]
        obj = getattr(native, name)
        assert (obj.__doc__ or "").strip(), name
        if isinstance(node, ast.ClassDef):
            for member in node.body:
                if isinstance(member, ast.FunctionDef) and not member.name.startswith("__"):
                    assert hasattr(obj, member.name), (name, member.name)
                if isinstance(member, ast.AnnAssign):
                    assert hasattr(obj, member.target.id), (name, member.target.id)
