import json
from pathlib import Path

import numpy as np
import pytest

from jetsolve.errors import SceneError
from jetsolve.scene.document import read_scene_file
from jetsolve.scene.pipeline import solve_scene

EXAMPLES = sorted((Path(__file__).resolve().parents[4] / "examples").glob("*.json"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_every_example_solves_divergence_free(path):
    sol = solve_scene(read_scene_file(path))
    assert sol.solve is not None and sol.solve.residual < 1e-9
    scene = sol.scene
    rng = np.random.default_rng(0)
    x = rng.uniform(scene.bounds_min, scene.bounds_max, size=(200, scene.dim))
    g = sol.field.velocity_and_gradient(x).gradient
    assert np.abs(np.trace(g, axis1=1, axis2=2)).max() <= 1e-12 * max(1.0, np.abs(g).max())
    assert not [
        w for w in sol.warnings if "ill-conditioned" in w or "sigma from its neighbour" in w
    ]


def test_examples_cover_the_thesis_figures():
    names = {p.stem for p in EXAMPLES}
    assert {
        "tornado",
        "curve-twist",
        "closed-loop-2d",
        "circle-sigma-doubling",
        "spin-2d",
        "stretch-2d",
        "shear-2d",
    } <= names


def _doc(path):
    return json.loads(Path(path).read_text())


def test_solved_document_round_trips_to_the_same_field():
    doc = _doc(next(p for p in EXAMPLES if p.stem == "curve-twist"))
    first = solve_scene(doc)
    solved = first.to_document()
    assert all("momentum" in p and p["element"] == "spine" for p in solved["particles"])
    again = solve_scene(solved)
    x = np.random.default_rng(1).uniform(-2, 2, size=(50, 3))
    assert np.allclose(again.field.velocity(x), first.field.velocity(x), atol=1e-12)


def test_curve_velocity_follows_tangent_and_twist_adds_rotation_about_it():
    doc = _doc(next(p for p in EXAMPLES if p.stem == "curve-twist"))
    sol = solve_scene(doc)
    from jetsolve.scene.generators import expand_element

    gen = expand_element(doc["elements"][0], 3)
    sample = sol.field.velocity_and_gradient(gen.positions)
    tangents = gen.frames[:, :, 0]
    assert np.allclose(sample.velocity, tangents, atol=1e-9)
    # Rotation about T: the antisymmetric part of grad u, seen in the local frame, has a
    # component about T larger than what the plain velocity field had.
    no_twist = dict(doc["elements"][0], order=0)
    no_twist.pop("gradient")
    plain = solve_scene(dict(doc, elements=[no_twist]))

    def spin_about_t(field):
        g = field.velocity_and_gradient(gen.positions).gradient
        local = np.einsum("nji,njk,nkl->nil", gen.frames, g, gen.frames)
        return 0.5 * (local[:, 2, 1] - local[:, 1, 2])  # curl component along T

    assert np.all(
        spin_about_t(sol.field) - spin_about_t(plain.field) == pytest.approx(2.0, abs=1e-6)
    )


def test_free_and_constrained_particles_combine():
    doc = {
        "schemaVersion": 1,
        "dim": 2,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-2, -2], "max": [2, 2]},
        "particles": [
            {
                "position": [1.0, 0.0],
                "sigma": 0.5,
                "order": 1,
                "momentum": [0, 1],
                "mu": [[0, -1], [1, 0]],
            },
            {"position": [0.0, 0.0], "sigma": 0.5, "order": 0, "targetVelocity": [0.5, 0.0]},
        ],
        "elements": [],
    }
    sol = solve_scene(doc)
    assert np.allclose(sol.field.velocity([[0.0, 0.0]]), [[0.5, 0.0]], atol=1e-10)
    assert sol.report()["free"] == 1 and sol.report()["constrained"] == 1


def test_coincident_constraints_point_at_the_particle():
    doc = {
        "schemaVersion": 1,
        "dim": 2,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-1, -1], "max": [1, 1]},
        "particles": [
            {"position": [0.0, 0.0], "sigma": 0.5, "order": 0, "targetVelocity": [1, 0]},
            {"position": [0.0, 0.0], "sigma": 0.5, "order": 0, "targetVelocity": [0, 1]},
        ],
        "elements": [],
    }
    with pytest.raises(SceneError) as info:
        solve_scene(doc)
    assert info.value.path == "/particles/0" and "coincide" in info.value.message


def test_a_constrained_particle_limit_refuses_the_element_that_passes_it_before_expanding_it():
    import tracemalloc

    from jetsolve.errors import SceneError
    from jetsolve.scene.document import parse_scene
    from jetsolve.scene.pipeline import gather_constraints

    doc = {
        "schemaVersion": 1,
        "dim": 2,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-3, -3], "max": [3, 3]},
        "particles": [
            {"position": [2.5, 2.5], "sigma": 0.5, "order": 0, "targetVelocity": [1, 0]},
            {
                "position": [-2.5, 2.5],
                "sigma": 0.5,
                "order": 0,
                "momentum": [1, 0],
            },  # free: not counted
        ],
        "elements": [
            {
                "id": "ring",
                "type": "circle",
                "center": [0, 0],
                "radius": 1.0,
                "sigma": 0.5,
                "sampling": {"count": 6},
            },
            {
                "id": "line",
                "type": "curve",
                "controlPoints": [[-2, -2], [2, -2]],
                "sigma": 0.5,
                "sampling": {"count": 10**9},
            },
        ],
    }
    scene = parse_scene(doc)
    tracemalloc.start()
    try:
        with pytest.raises(SceneError) as info:
            gather_constraints(scene, max_constrained=10)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # refused from the count, not after making 1e9 particles (8 GB for their arc lengths alone)
    assert peak < 50e6
    assert info.value.path == "/elements/1"
    assert (
        "element 'line': count 1000000000 is more than the limit of 3 samples" in info.value.message
    )
    assert "at most 10 constrained particles" in info.value.message
    doc["elements"][1]["sampling"] = {"count": 3}  # 1 + 6 + 3: exactly at the limit
    assert gather_constraints(parse_scene(doc), max_constrained=10).positions.shape[0] == 10
    with pytest.raises(SceneError, match="count 3 is more than the limit of 2 samples"):
        gather_constraints(parse_scene(doc), max_constrained=9)
