"""jetz_io: fits stored as .jetz files, read back, and made scene documents."""

import numpy as np
import pytest

from jetsolve.field.jet_field import JetField
from jetsolve.fit.jetz_io import scene_from_jetz, store_fit
from jetsolve.formats.jetz import JetzParticles
from jetsolve.geometry.layouts import grid_points
from jetsolve.scene.document import validate_scene
from jetsolve.scene.pipeline import solve_scene


def _lattice_field(order: int) -> JetField:
    rng = np.random.default_rng(order)
    q = grid_points([0.0, 0.0, 0.0], [4.0, 3.0, 2.0], counts=[4, 3, 2])
    mu = None
    if order:
        mu = rng.normal(size=(24, 3, 3))
        mu -= np.trace(mu, axis1=1, axis2=2)[:, None, None] / 3 * np.eye(3)
    return JetField(q, rng.normal(size=(24, 3)), mu, 0.8)


@pytest.mark.parametrize("order", [0, 1])
@pytest.mark.parametrize("precision", ["float32", "float16"])
def test_a_stored_fit_is_a_lattice_read_back_as_the_same_field(order, precision):
    field = _lattice_field(order)
    stored = store_fit(field, metadata={"source": "x.npz"}, precision=precision)
    assert stored.particles.layout == "lattice" and stored.particles.order == order
    assert stored.written.nbytes == len(stored.data)
    x = np.random.default_rng(5).uniform(0, 3, (50, 3))
    a, b = field.velocity(x), stored.field.velocity(x)
    tol = 1e-6 if precision == "float32" else 2e-3
    assert np.abs(a - b).max() <= tol * np.abs(a).max()


def test_a_byte_cap_rounds_mantissas_just_enough_to_fit():
    field = _lattice_field(1)
    full = store_fit(field)
    assert full.written.mantissa_bits == 23
    # a cap the full file meets changes nothing
    same = store_fit(field, max_bytes=len(full.data))
    assert same.data == full.data
    cap = len(full.data) - 40
    fitted = store_fit(field, max_bytes=cap)
    bits = fitted.written.mantissa_bits
    assert len(fitted.data) <= cap and 10 <= bits < 23
    # the most bits that fit: one more would not
    assert bits == 22 or len(store_fit(field, mantissa_bits=bits + 1).data) > cap
    # a cap nothing meets gives the smallest file, at the fewest bits
    tiny = store_fit(field, max_bytes=100)
    assert tiny.written.mantissa_bits == 10 and len(tiny.data) > 100


def test_the_scene_of_a_file_solves_to_its_field():
    field = _lattice_field(1)
    stored = store_fit(field, metadata={"bounds": {"min": [0, 0, 0], "max": [4, 3, 2]}})
    doc = scene_from_jetz(stored.particles, "fit.jetz")
    validate_scene(doc)
    assert doc["bounds"] == {"min": [0.0, 0.0, 0.0], "max": [4.0, 3.0, 2.0]}
    assert doc["meta"]["jetz"] == {"particles": 24, "layout": "lattice", "source": "fit.jetz"}
    solved = solve_scene(doc).field
    x = np.random.default_rng(6).uniform(0, 3, (40, 3))
    assert np.allclose(solved.velocity(x), stored.field.velocity(x), rtol=1e-9, atol=1e-12)


def test_a_file_without_bounds_gets_the_particles_box_and_three_sigmas():
    record = JetzParticles.from_arrays(
        [[0.0, 0.0], [2.0, 1.0]], [[1.0, 0.0], [0.0, 1.0]], sigma=0.5
    )
    doc = scene_from_jetz(record)
    assert doc["bounds"] == {"min": [-1.5, -1.5], "max": [3.5, 2.5]}
    validate_scene(doc)
