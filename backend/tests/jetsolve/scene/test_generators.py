"""Scene elements expanded into constrained particles; sigma/speed profiles."""

import math

import numpy as np
import pytest

from jetsolve.geometry.profiles import Profile, parse_profile
from jetsolve.geometry.templates import TEMPLATES_2D, TEMPLATES_3D
from jetsolve.scene.generators import GeneratedParticles, expand_element

# ---------------------------------------------------------------------------- profiles


@pytest.mark.parametrize(
    "spec, fractions, expected",
    [
        (2.5, [0.0, 0.3, 1.0], [2.5, 2.5, 2.5]),
        ({"start": 0.2, "end": 0.6}, [0.0, 0.25, 1.0], [0.2, 0.3, 0.6]),
        ({"values": [1.0, 3.0, 2.0]}, [0.0, 0.25, 0.5, 0.75, 1.0], [1.0, 2.0, 3.0, 2.5, 2.0]),
        ({"values": [4.0]}, [0.0, 1.0], [4.0, 4.0]),
    ],
)
def test_profiles_interpolate(spec, fractions, expected):
    profile = parse_profile(spec, "sigma")
    np.testing.assert_allclose(profile(fractions), expected, rtol=1e-15)


def test_profile_end_values_are_exact():
    profile = parse_profile({"start": 0.1, "end": 0.7}, "sigma")
    assert profile(np.array([0.0, 1.0])).tolist() == [0.1, 0.7]
    values = [0.3, 0.1, 0.7, 0.9]
    knots = np.linspace(0.0, 1.0, 4)
    assert parse_profile({"values": values})(knots).tolist() == values


def test_profile_mean_min_max():
    profile = parse_profile({"values": [1.0, 3.0, 2.0]})
    assert profile.mean == pytest.approx(
        np.trapezoid(profile(np.linspace(0, 1, 100_001)), dx=1e-5), rel=1e-9
    )
    assert (profile.minimum, profile.maximum) == (1.0, 3.0)


@pytest.mark.parametrize(
    "spec, message",
    [
        (
            "big",
            r"sigma must be a number, \{'start': a, 'end': b\} or \{'values': \[...\]\}, got 'big'",
        ),
        ({"start": 1.0}, "sigma must be a number"),
        ({"start": 1.0, "end": float("inf")}, "sigma.end must be a finite number"),
        ({"values": []}, "sigma.values must be a non-empty list"),
        ({"values": [1.0, "x"]}, "sigma.values must be a non-empty list of finite numbers"),
        (True, "sigma must be a number"),
        (float("nan"), "sigma must be finite"),
    ],
)
def test_profile_errors_name_the_key(spec, message):
    with pytest.raises(ValueError, match=message):
        parse_profile(spec, "sigma")


def test_profile_rejects_fractions_outside_unit_interval():
    with pytest.raises(ValueError, match=r"fractions must lie in \[0, 1\]"):
        Profile.constant(1.0)([0.5, 1.2])


# ---------------------------------------------------------------------------- elements

ELEMENTS = [
    (
        {
            "id": "c2",
            "type": "curve",
            "controlPoints": [[0, 0], [1, 1], [2, 0], [3, 1]],
            "sigma": 0.3,
        },
        2,
    ),
    (
        {
            "id": "c2-loop",
            "type": "curve",
            "controlPoints": [[0, 0], [1, 0], [1, 1], [0, 1]],
            "closed": True,
            "spline": "bspline",
            "sigma": {"values": [0.2, 0.3, 0.2]},
            "order": 1,
            "gradient": {"terms": [{"name": "spin", "weight": 2.0}]},
        },
        2,
    ),
    (
        {
            "id": "c3",
            "type": "curve",
            "controlPoints": [[0, 0, 0], [1, 1, 0], [2, 0, 1]],
            "spline": "polyline",
            "sigma": 0.25,
            "order": 1,
            "frame": "bishop",
            "speed": {"start": 1.0, "end": 3.0},
            "gradient": {
                "mode": "absolute",
                "terms": [{"name": "Rx", "weight": 1.5}, {"name": "Sh2", "weight": -0.5}],
            },
        },
        3,
    ),
    (
        {
            "id": "circle2",
            "type": "circle",
            "center": [1, 2],
            "radius": 1.5,
            "sigma": {"start": 0.4, "end": 0.8},
            "sampling": {"count": 12},
            "order": 1,
            "gradient": {"terms": [{"name": "stretch", "weight": 1.0}]},
        },
        2,
    ),
    (
        {
            "id": "circle3",
            "type": "circle",
            "center": [0, 0, 1],
            "radius": 1.0,
            "normal": [0, 1, 1],
            "sigma": 0.4,
            "speed": 2.0,
        },
        3,
    ),
    (
        {
            "id": "tornado",
            "type": "helix",
            "center": [0, 0, 0],
            "radius": 0.5,
            "pitch": 1.0,
            "turns": 1.25,
            "sigma": {"start": 0.3, "end": 0.9},
            "sampling": {"count": 8},
            "order": 1,
            "speed": 1.5,
            "gradient": {
                "terms": [{"name": "Rx", "weight": 1.0}],
                "matrix": [[0, 0, 0], [0, 0, 0], [0, 0, 0.3]],
            },
        },
        3,
    ),
    (
        {
            "id": "grid2",
            "type": "grid",
            "min": [0, 0],
            "max": [2, 1],
            "counts": [4, 2],
            "sigma": 0.5,
            "velocity": [1.0, -0.5],
            "order": 1,
            "gradient": {"matrix": [[0, 1], [0, 0]]},
        },
        2,
    ),
    (
        {
            "id": "grid3",
            "type": "grid",
            "min": [0, 0, 0],
            "max": [1, 1, 1],
            "sampling": {"spacing": 0.5},
            "sigma": 0.5,
        },
        3,
    ),
    (
        {
            "id": "poisson2",
            "type": "poisson",
            "min": [0, 0],
            "max": [2, 2],
            "radius": 0.4,
            "seed": 3,
            "sigma": 0.4,
            "order": 1,
            "gradient": {"terms": [{"name": "spin", "weight": 1.0}]},
        },
        2,
    ),
    (
        {
            "id": "poisson3",
            "type": "poisson",
            "min": [0, 0, 0],
            "max": [1, 1, 1],
            "sigma": 0.35,
            "velocity": [0, 0, 1],
        },
        3,
    ),
]
IDS = [e["id"] for e, _ in ELEMENTS]


@pytest.mark.parametrize("element, dim", ELEMENTS, ids=IDS)
def test_shapes_and_types(element, dim):
    out = expand_element(element, dim)
    assert isinstance(out, GeneratedParticles)
    n = len(out)
    assert n >= 1 and out.element_id == element["id"]
    assert out.positions.shape == (n, dim)
    assert out.sigma.shape == (n,) and np.all(out.sigma > 0)
    assert out.target_velocity.shape == (n, dim)
    assert out.order == element.get("order", 0)
    assert out.gradient_mode == element.get("gradient", {}).get("mode", "relative")
    curve_like = element["type"] in ("curve", "circle", "helix")
    if curve_like:
        assert out.frames.shape == (n, dim, dim)
        np.testing.assert_allclose(np.linalg.det(out.frames), 1.0, atol=1e-12)
    else:
        assert out.frames is None
    if out.order == 1 and "gradient" in element:
        assert out.target_gradient.shape == (n, dim, dim)
        np.testing.assert_allclose(np.trace(out.target_gradient, axis1=1, axis2=2), 0.0, atol=1e-13)
    else:
        assert out.target_gradient is None
    assert not out.positions.flags.writeable


@pytest.mark.parametrize(
    "element, dim",
    [e for e in ELEMENTS if e[0]["type"] in ("curve", "circle", "helix")],
    ids=[e["id"] for e, _ in ELEMENTS if e["type"] in ("curve", "circle", "helix")],
)
def test_curve_velocity_is_speed_times_tangent(element, dim):
    out = expand_element(element, dim)
    tangent = out.frames[:, :, 0]
    speed = parse_profile(element.get("speed", 1.0))
    n = len(out)
    closed = element["type"] == "circle" or element.get("closed", False)
    fraction = np.arange(n) / (n if closed else n - 1)  # count/spacing samples are evenly spaced
    np.testing.assert_allclose(out.target_velocity, speed(fraction)[:, None] * tangent, atol=1e-13)
    np.testing.assert_allclose(out.sigma, parse_profile(element["sigma"])(fraction), rtol=1e-12)
    # The tangent points along the curve: towards the next sample (chord), away from the previous
    # one.
    chord = np.diff(out.positions, axis=0)
    assert np.all(np.einsum("ni,ni->n", chord, tangent[:-1]) > 0)
    assert np.all(np.einsum("ni,ni->n", chord, tangent[1:]) > 0)


def test_sigma_profile_endpoints_and_default_spacing():
    element = {
        "id": "c",
        "type": "curve",
        "controlPoints": [[0, 0], [3, 0]],
        "spline": "polyline",
        "sigma": {"start": 0.2, "end": 0.4},
    }
    out = expand_element(element, 2)
    # Default spacing is the mean sigma 0.3: round(3 / 0.3) = 10 intervals.
    assert len(out) == 11
    np.testing.assert_allclose(out.positions[:, 0], np.linspace(0.0, 3.0, 11), atol=1e-12)
    assert (out.sigma[0], out.sigma[-1]) == (0.2, 0.4)
    np.testing.assert_allclose(out.sigma, 0.2 + 0.2 * out.positions[:, 0] / 3.0, atol=1e-14)
    np.testing.assert_allclose(out.target_velocity, np.tile([1.0, 0.0], (11, 1)), atol=1e-15)


def test_circle_default_spacing_and_counter_clockwise_velocity():
    element = {
        "id": "c",
        "type": "circle",
        "center": [0, 0],
        "radius": 1.0,
        "sigma": 0.3,
        "speed": 2.0,
    }
    out = expand_element(element, 2)
    assert len(out) == round(2 * math.pi / 0.3)
    np.testing.assert_allclose(
        out.target_velocity,
        2.0 * np.column_stack([-out.positions[:, 1], out.positions[:, 0]]),
        atol=1e-12,
    )


@pytest.mark.parametrize(
    "element, dim",
    [
        e
        for e in ELEMENTS
        if e[0].get("order") == 1
        and "frame" not in e[0]
        and e[0]["type"] in ("curve", "circle", "helix")
    ],
    ids=lambda v: v["id"] if isinstance(v, dict) else str(v),
)
def test_curve_gradient_is_the_template_placed_on_the_frames(element, dim):
    out = expand_element(element, dim)
    table = TEMPLATES_2D if dim == 2 else TEMPLATES_3D
    spec = element["gradient"]
    local = sum(t["weight"] * table[t["name"]] for t in spec["terms"]) + np.array(
        spec.get("matrix", np.zeros((dim, dim)))
    )
    trace = np.trace(local)
    local = local - trace / dim * np.eye(dim)
    expected = np.einsum("nij,jk,nlk->nil", out.frames, local, out.frames)
    np.testing.assert_allclose(out.target_gradient, expected, atol=1e-13)
    assert out.removed_trace == pytest.approx(trace, abs=1e-15)


def test_helix_twist_rotates_about_the_tangent():
    element = dict(ELEMENTS[5][0])
    element["gradient"] = {"terms": [{"name": "Rx", "weight": 2.0}]}
    out = expand_element(element, 3)
    v = np.random.default_rng(0).standard_normal(3)
    for tangent, grad in zip(out.frames[:, :, 0], out.target_gradient):
        np.testing.assert_allclose(grad @ v, 2.0 * np.cross(tangent, v), atol=1e-13)
    # sigma grows with height along the helix axis (y)
    assert np.all(np.diff(out.sigma) > 0) and np.all(np.diff(out.positions[:, 1]) > 0)


def test_box_elements_are_world_frame_and_constant():
    out = expand_element(ELEMENTS[6][0], 2)
    assert len(out) == 8
    np.testing.assert_allclose(out.target_velocity, np.tile([1.0, -0.5], (8, 1)))
    np.testing.assert_allclose(out.target_gradient, np.tile([[0.0, 1.0], [0.0, 0.0]], (8, 1, 1)))
    np.testing.assert_allclose(out.sigma, 0.5)
    spin = expand_element(ELEMENTS[8][0], 2)
    np.testing.assert_allclose(
        spin.target_gradient, np.broadcast_to(TEMPLATES_2D["spin"], spin.target_gradient.shape)
    )
    grid3 = expand_element(ELEMENTS[7][0], 3)
    assert len(grid3) == 8  # spacing 0.5 in a unit cube: 2 cells per axis
    np.testing.assert_allclose(np.unique(grid3.positions), [0.25, 0.75])


def test_poisson_is_seeded():
    element = dict(ELEMENTS[8][0])
    a, b = expand_element(element, 2), expand_element(element, 2)
    np.testing.assert_array_equal(a.positions, b.positions)
    element["seed"] = 4
    c = expand_element(element, 2)
    assert a.positions.shape != c.positions.shape or not np.array_equal(a.positions, c.positions)


def test_order_zero_ignores_gradient_template():
    element = dict(ELEMENTS[5][0], order=0)
    out = expand_element(element, 3)
    assert out.target_gradient is None and out.order == 0


def _curve(**extra):
    return {
        "id": "e1",
        "type": "curve",
        "controlPoints": [[0, 0], [1, 0], [2, 1]],
        "sigma": 0.3,
        **extra,
    }


@pytest.mark.parametrize(
    "element, dim, message",
    [
        (
            {
                "id": "helix1",
                "type": "helix",
                "center": [0, 0],
                "radius": 1,
                "pitch": 1,
                "turns": 1,
                "sigma": 1,
            },
            2,
            "element 'helix1': helix needs dim 3, got 2",
        ),
        (_curve(type="spiral"), 2, "element 'e1': type must be one of 'curve', 'circle'"),
        (_curve(order=2), 2, "element 'e1': order must be 0 or 1, got 2"),
        (
            _curve(controlPoints=[[0, 0]]),
            2,
            "element 'e1': controlPoints must be a list of >= 2 points of 2",
        ),
        (
            _curve(controlPoints=[[0, 0, 0], [1, 0, 0]]),
            2,
            "element 'e1': controlPoints must be a list",
        ),
        (
            _curve(controlPoints=[[0, 0], [0, 0], [1, 0]]),
            2,
            "element 'e1': controlPoints 0 and 1 coincide",
        ),
        (
            _curve(closed=True, controlPoints=[[0, 0], [1, 0]]),
            2,
            "element 'e1': controlPoints needs >= 3 points",
        ),
        (_curve(spline="nurbs"), 2, "element 'e1': spline must be one of"),
        (
            _curve(frame="serret"),
            2,
            "element 'e1': frame must be one of 'frenet', 'bishop', got 'serret'",
        ),
        (_curve(sigma=-1.0), 2, "element 'e1': sigma must be > 0 everywhere, got minimum -1.0"),
        (_curve(sigma={"start": 0.5, "end": 0.0}), 2, "element 'e1': sigma must be > 0 everywhere"),
        (
            {"id": "e1", "type": "curve", "controlPoints": [[0, 0], [1, 0]]},
            2,
            "element 'e1': missing required key 'sigma'",
        ),
        (_curve(speed="fast"), 2, "element 'e1': speed must be a number"),
        (
            _curve(sampling={"count": 0}),
            2,
            "element 'e1': sampling.count must be an integer >= 1, got 0",
        ),
        (
            _curve(sampling={"spacing": -1}),
            2,
            "element 'e1': sampling.spacing must be a number > 0",
        ),
        (_curve(sampling={"count": 3, "spacing": 1}), 2, "element 'e1': sampling must be"),
        (
            _curve(order=1, gradient={"terms": [{"name": "Rx", "weight": 1}]}),
            2,
            r"element 'e1': gradient.terms\[0\]: name 'Rx' is not a 2D template",
        ),
        (_curve(order=1, gradient={"mode": "added"}), 2, "element 'e1': gradient.mode must be"),
        (
            _curve(order=1, gradient={"matrix": [[1, 0], [0]]}),
            2,
            "element 'e1': gradient.matrix must be a 2 x 2",
        ),
        (
            _curve(
                controlPoints=[[0, 0], [1, 0], [0, 0]], spline="polyline", sampling={"count": 3}
            ),
            2,
            r"element 'e1': generates two particles at the same position \[0.0, 0.0\] \(particles "
            r"0 and 2\)",
        ),
        (
            {"id": "c", "type": "circle", "center": [0, 0], "radius": 0, "sigma": 1},
            2,
            "element 'c': radius must be a number > 0",
        ),
        (
            {
                "id": "c",
                "type": "circle",
                "center": [0, 0],
                "radius": 1,
                "normal": [0, 0, 1],
                "sigma": 1,
            },
            2,
            "element 'c': normal is 3D only",
        ),
        (
            {
                "id": "c",
                "type": "circle",
                "center": [0, 0, 0],
                "radius": 1,
                "normal": [0, 0, 0],
                "sigma": 1,
            },
            3,
            "element 'c': normal must be non-zero",
        ),
        (
            {
                "id": "h",
                "type": "helix",
                "center": [0, 0, 0],
                "radius": 1,
                "pitch": 0,
                "turns": 2,
                "sigma": 1,
                "sampling": {"count": 5},
            },
            3,
            r"element 'h': generates two particles at the same position \[1.0, 0.0, 0.0\]",
        ),
        (
            {
                "id": "h",
                "type": "helix",
                "center": [0, 0, 0],
                "radius": 1,
                "pitch": "steep",
                "turns": 1,
                "sigma": 1,
            },
            3,
            "element 'h': pitch must be a finite number, got 'steep'",
        ),
        (
            {"id": "h", "type": "helix", "center": [0, 0, 0], "radius": 1, "pitch": 1, "sigma": 1},
            3,
            "element 'h': missing required key 'turns'",
        ),
        (
            {"id": "g", "type": "grid", "min": [0, 0], "max": [1, 1], "counts": [2, 0], "sigma": 1},
            2,
            "element 'g': counts must be a list of 2 integers >= 1",
        ),
        (
            {"id": "g", "type": "grid", "min": [0, 0], "max": [0, 1], "sigma": 1},
            2,
            "element 'g': max must exceed min",
        ),
        (
            {
                "id": "g",
                "type": "grid",
                "min": [0, 0],
                "max": [1, 1],
                "sigma": {"start": 1, "end": 2},
            },
            2,
            "element 'g': sigma must be a number for a grid element",
        ),
        (
            {
                "id": "g",
                "type": "grid",
                "min": [0, 0],
                "max": [1, 1],
                "sigma": 1,
                "sampling": {"count": 4},
            },
            2,
            "element 'g': a grid takes counts per axis or sampling.spacing",
        ),
        (
            {
                "id": "g",
                "type": "grid",
                "min": [0, 0],
                "max": [1, 1],
                "sigma": 1,
                "velocity": [1, 2, 3],
            },
            2,
            "element 'g': velocity must be a list of 2 finite numbers",
        ),
        (
            {"id": "p", "type": "poisson", "min": [0, 0], "max": [1, 1], "sigma": 1, "seed": -2},
            2,
            "element 'p': seed must be a non-negative integer",
        ),
        ({"id": 7, "type": "grid"}, 2, "element id must be a string, got 7"),
    ],
)
def test_errors_name_the_element_and_key(element, dim, message):
    with pytest.raises(ValueError, match=message):
        expand_element(element, dim)


def test_dim_is_checked():
    with pytest.raises(ValueError, match="dim must be 2 or 3, got 4"):
        expand_element(ELEMENTS[0][0], 4)
