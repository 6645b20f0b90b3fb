"""`analyze` and `analyze_batch` from Python: the exam's classification of the 3R arm's
configurations (crates/nullspace/tests/data/seed_ex1_planar3r.json: `labels` per case, as
the Rust test tests/singularity.rs checks) and the batch run against single calls."""

import numpy as np
import pytest

import nullspace as ns
from _fixtures import fixture


def exam_stack():
    model = ns.Model.builtin("planar3r-absolute")
    p = ns.Task.position("p", "ee", components="xy")
    ya = ns.Task.position("y_a", "point_a", components="y")
    return ns.Stack(model, [p, ya])


def expected_kind(labels):
    """The library's class for the fixture's labels (J1/J2 singular: a task; algorithmic
    type 1 or 2: algorithmic)."""
    if any(l.endswith("_singular") and l.startswith("J") for l in labels):
        return "task_singular"
    if any(l.startswith("algorithmic") for l in labels):
        return "algorithmic_singular"
    return "regular"


def test_classification_of_the_exam_configurations():
    stack = exam_stack()
    seen = set()
    for case in fixture("seed_ex1_planar3r.json")["cases"]:
        a = ns.analyze(stack, case["q"])
        want = expected_kind(case["labels"])
        if a.kind == "near_singular":
            assert want == "regular", case["id"]
        else:
            assert a.kind == want, (case["id"], a.kind, case["labels"])
        seen.add(a.kind)
        assert np.isclose(a.extended["det"], case["det_JE"], atol=1e-12), case["id"]
    assert {"regular", "task_singular", "algorithmic_singular"} <= seen


def test_analysis_objects_read():
    stack = exam_stack()
    # q2 = q1: J_E singular, both tasks of full rank: algorithmic
    a = ns.analyze(stack, [0.4, 0.4, 1.0])
    assert a.kind == "algorithmic_singular"
    assert a.classification["levels"] and a.levels[1]["projected_rank"] == 0
    assert [t["name"] for t in a.tasks] == ["p", "y_a"]
    assert a.tasks[0]["rank"] == 2
    text = repr(a)
    assert text.startswith("Analysis: algorithmic_singular") and "level 2" in text


def test_batch_equals_single_calls():
    stack = exam_stack()
    rng = np.random.default_rng(7)
    qs = rng.uniform(-np.pi, np.pi, size=(300, 3))
    qs[5] = [0.4, 0.4, 1.0]
    out = ns.analyze_batch(stack, qs)
    assert out["kind"].shape == (300,) and out["sigma_min"].shape == (300, 2)
    for i in [0, 5, 17, 299]:
        a = ns.analyze(stack, qs[i])
        assert out["kinds"][out["kind"][i]] == a.kind
        assert np.isclose(out["det"][i], a.extended["det"], atol=1e-14)
        assert np.allclose(out["sigma_min"][i], [l["sigma_min"] for l in a.levels], atol=1e-14)
    one = ns.analyze_batch(stack, np.asfortranarray(qs), threads=1)
    assert np.array_equal(one["kind"], out["kind"]) and np.allclose(one["det"], out["det"])


def test_batch_refuses_the_wrong_width():
    with pytest.raises(ns.ArgumentError, match="columns"):
        ns.analyze_batch(exam_stack(), np.zeros((4, 2)))
