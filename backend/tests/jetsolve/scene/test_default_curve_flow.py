"""The editor's default curve fields are clean ribbons (#20).

A new curve, circle or helix in the editor is sampled by a spacing tied to sigma
(``SPACING_PER_SIGMA`` in ``frontend/src/panels/generatorForm.ts``, read from there so the rule
tested is the one the editor writes). Solved, the flow within a tube of radius sigma / 2 around
the curve stays within 10 degrees of the tangent and never reverses; the old default of about
2 sigma between particles does not, which is what the editor's gap warning is about.
"""

import re
from pathlib import Path

import numpy as np
import pytest

from jetsolve import solve_scene
from jetsolve.scene.generators import _build_curve

FORM = Path(__file__).resolve().parents[4] / "frontend" / "src" / "panels" / "generatorForm.ts"
SIGMA = 0.5  # the form's default sigma
MAX_ANGLE_DEG = 10.0


def _form_constant(name: str) -> float:
    match = re.search(rf"export const {name} = ([0-9.]+);", FORM.read_text(encoding="utf-8"))
    assert match, f"{name} not found in {FORM}"
    return float(match.group(1))


SPACING_PER_SIGMA = _form_constant("SPACING_PER_SIGMA")
GAP_WARN_SIGMA = _form_constant("GAP_WARN_SIGMA")

BOX_2D = {"min": [-4.0, -3.0], "max": [4.0, 3.0]}
BOX_3D = {"min": [-3.0, -3.0, -3.0], "max": [3.0, 3.0, 3.0]}


def _elements(spacing: float) -> dict[str, tuple[dict, int, dict]]:
    """The form's default shapes (a drawn arc, its circle and helix) at `spacing`."""
    along = {"sigma": SIGMA, "speed": 1.0, "sampling": {"spacing": spacing}}
    curve = {
        "id": "curve",
        "type": "curve",
        "controlPoints": [[-3.0, 0.0], [-1.0, 1.0], [1.0, 1.0], [3.0, 0.0]],
        "spline": "catmull-rom",
        **along,
    }
    circle = {"id": "circle", "type": "circle", "center": [0.0, 0.0], "radius": 1.0, **along}
    helix = {
        "id": "helix",
        "type": "helix",
        "center": [0.0, -1.5, 0.0],
        "axis": [0.0, 1.0, 0.0],
        "radius": 1.0,
        "pitch": 1.0,
        "turns": 2.0,
        **along,
    }
    return {"curve": (curve, 2, BOX_2D), "circle": (circle, 2, BOX_2D), "helix": (helix, 3, BOX_3D)}


def _tube_alignment(element: dict, dim: int, bounds: dict) -> tuple[float, float]:
    """(largest angle to the tangent in degrees, smallest u . T / |u|) in the sigma / 2 tube.

    Open curves are measured from one sigma past their ends (the flow turns round an end).
    """
    scene = {
        "schemaVersion": 1,
        "dim": dim,
        "kernel": {"a": 1},
        "bounds": bounds,
        "particles": [],
        "elements": [element],
    }
    field = solve_scene(scene).field
    curve = _build_curve(element, element["type"], dim)
    length = curve.arc_length
    s = np.linspace(0.0, length, 600, endpoint=False)
    if element["type"] == "curve":
        s = s[(s > SIGMA) & (s < length - SIGMA)]
    t = curve.parameter_at(s)
    points, tangents = curve.position(t), curve.tangent(t)
    if dim == 2:
        offsets = [np.stack([-tangents[:, 1], tangents[:, 0]], axis=1)]
    else:
        a = np.cross(tangents, [0.3, 0.5, 0.8])
        a /= np.linalg.norm(a, axis=1)[:, None]
        b = np.cross(tangents, a)
        offsets = [a, b, (a + b) / np.sqrt(2), (a - b) / np.sqrt(2)]
    cosines = []
    for d in np.linspace(-SIGMA / 2, SIGMA / 2, 9):
        for direction in offsets:
            u = field.velocity(points + d * direction)
            cosines.append(np.sum(u * tangents, axis=1) / np.linalg.norm(u, axis=1))
    worst = float(np.min(np.concatenate(cosines)))
    return float(np.degrees(np.arccos(np.clip(worst, -1.0, 1.0)))), worst


def test_the_default_spacing_keeps_1_jets_well_conditioned_and_below_the_gap_warning():
    assert 0.75 <= SPACING_PER_SIGMA < GAP_WARN_SIGMA


@pytest.mark.parametrize("name", ["curve", "circle", "helix"])
def test_the_default_curve_field_follows_its_curve(name):
    element, dim, bounds = _elements(SPACING_PER_SIGMA * SIGMA)[name]
    angle, worst_cosine = _tube_alignment(element, dim, bounds)
    assert worst_cosine > 0, f"{name}: the flow reverses within sigma / 2 of the curve"
    assert angle < MAX_ANGLE_DEG, f"{name}: {angle:.1f} degrees from the tangent"


def test_particles_two_sigma_apart_break_the_ribbon():
    element, dim, bounds = _elements(2.0 * SIGMA)["circle"]
    angle, _ = _tube_alignment(element, dim, bounds)
    assert angle > 2 * MAX_ANGLE_DEG
