"""The Rust library's reference fixtures (crates/nullspace/tests/data/), read in place."""

import json
import pathlib

DATA = pathlib.Path(__file__).resolve().parents[2] / "nullspace" / "tests" / "data"


def fixture(name):
    """The parsed JSON fixture `name` of crates/nullspace/tests/data/."""
    return json.loads((DATA / name).read_text())
