"""Shared fixtures of the Python tests: the repository's vendor URDFs and the models."""

import pathlib

import pytest

import nullspace as ns

REPO = pathlib.Path(__file__).resolve().parents[3]
URDF = REPO / "examples" / "urdf"
DATA = pathlib.Path(__file__).resolve().parent / "data"
FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


@pytest.fixture(scope="session")
def panda():
    """The Panda of example-robot-data with its fingers locked (7 DoF), from the URDF."""
    return ns.Model.from_urdf(URDF / "panda.urdf", lock=FINGERS)


@pytest.fixture(scope="session")
def ur5():
    """The UR5 of example-robot-data, from the URDF."""
    return ns.Model.from_urdf(URDF / "ur5_robot.urdf")
