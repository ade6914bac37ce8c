"""Numbers are bounded: 64-bit parameters, and scenes whose sums stay finite (#24, item 4).

Integers past ``2**63 - 1`` overflowed SQLite (500); a momentum of 1e300 made the speeds
infinite, bounds [0, 1e-300] divided by zero and bounds of +-1e300 turned the grid into NaN
(500s). Each is now a 422 naming the field, in every route that takes a scene.
"""

import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.core.number_limits import (
    INT64_MAX,
    MAX_COORDINATE,
    MIN_EXTENT,
    MIN_RELATIVE_EXTENT,
)
from app.core.settings import Settings
from app.main import create_app
from jetsolve.scene import checks

from .presets_helpers import make_scene

TOO_BIG = INT64_MAX + 1


def with_particle(**changes: object) -> dict:
    scene = make_scene()
    scene["particles"][0].update(changes)
    return scene


def with_bounds(lo: list, hi: list) -> dict:
    return {**make_scene(), "bounds": {"min": lo, "max": hi}}


#: (scene, the pointer of the refused value in it) from the probes of #24.
BAD_SCENES = [
    (with_particle(momentum=[1e300, 0]), "/particles/0/momentum/0"),
    (with_bounds([0, 0], [1e-300, 1e-300]), "/bounds/max/0"),
    (with_bounds([-1e300, -1e300], [1e300, 1e300]), "/bounds/min/0"),
    (with_particle(position=[1e13, 0]), "/particles/0/position/0"),
    (with_particle(sigma=1e-13), "/particles/0/sigma"),
    (with_bounds([1e12 - 1, 0], [1e12, 1]), "/bounds/max/0"),
]
IDS = ["momentum 1e300", "bounds 1e-300", "bounds 1e300", "position", "sigma", "narrow far box"]


@pytest.fixture
def store_client(dist: Path, tmp_path: Path) -> Iterator[TestClient]:
    settings = Settings(frontend_dist=dist, database_url=f"sqlite:///{tmp_path / 'num.sqlite3'}")
    with TestClient(create_app(settings)) as client:
        yield client


def assert_refused_at(response, path: str) -> None:
    assert response.status_code == 422, response.text
    assert response.json()["detail"]["path"] == path


def test_the_app_bounds_coordinates_as_jetsolve_does() -> None:
    assert MAX_COORDINATE == checks.MAX_MAGNITUDE
    assert MIN_EXTENT == checks.MIN_LENGTH
    assert MIN_RELATIVE_EXTENT == checks.MIN_RELATIVE_EXTENT


# --------------------------------------------------------------------------- scenes


@pytest.mark.parametrize(("scene", "path"), BAD_SCENES, ids=IDS)
def test_a_trace_refuses_numbers_whose_sums_would_not_stay_finite(
    client: TestClient, scene: dict, path: str
) -> None:
    assert_refused_at(client.post("/api/streamlines", json={"scene": scene}), "/scene" + path)


@pytest.mark.parametrize(("scene", "path"), BAD_SCENES, ids=IDS)
def test_an_export_refuses_them(client: TestClient, scene: dict, path: str) -> None:
    body = {"scene": scene, "format": "npz", "resolution": [8, 8]}
    assert_refused_at(client.post("/api/exports", json=body), "/scene" + path)


@pytest.mark.parametrize(("scene", "path"), BAD_SCENES, ids=IDS)
def test_a_preset_refuses_them(store_client: TestClient, scene: dict, path: str) -> None:
    body = {"name": "bad", "scene": scene, "published": True}
    assert_refused_at(store_client.post("/api/presets", json=body), "/scene" + path)
    assert store_client.get("/api/presets").json()["total"] == 0


@pytest.mark.parametrize(("scene", "path"), BAD_SCENES, ids=IDS)
def test_the_session_refuses_them(client: TestClient, scene: dict, path: str) -> None:
    with client.websocket_connect("/api/session") as ws:
        ws.send_json({"type": "scene", "revision": 1, "scene": scene})
        answer = json.loads(ws.receive_text())
    assert answer["type"] == "error"
    assert answer["path"] == "/scene" + path


def one_particle(lo: float, hi: float, position: float, sigma: float, momentum: float) -> dict:
    """A 2D scene over the square [lo, hi]^2 with one free particle on its diagonal."""
    particle = {"position": [position] * 2, "sigma": sigma, "order": 0, "momentum": [momentum, 0]}
    return {**with_bounds([lo, lo], [hi, hi]), "particles": [particle]}


def test_scenes_at_the_limits_are_traced_to_finite_lines(client: TestClient) -> None:
    big, small = MAX_COORDINATE, MIN_EXTENT
    narrow = 2 * big * MIN_RELATIVE_EXTENT  # twice the narrowest box this far out
    extremes = [
        one_particle(-big, big, 0, big / 3, big),
        one_particle(0, small, small / 2, small, 1),
        one_particle(big - narrow, big, big - narrow / 2, narrow / 3, 1),
    ]
    for scene in extremes:
        for field in ("exact", "grid"):
            response = client.post("/api/streamlines", json={"scene": scene, "field": field})
            assert response.status_code == 200, response.text
            assert response.json()["lines"], scene["bounds"]


def test_an_export_box_must_be_within_range_and_wide_enough(client: TestClient) -> None:
    scene = make_scene()
    for bounds, path in (
        ({"min": [0, 0], "max": [1e13, 1]}, "/bounds/max/0"),
        ({"min": [0, 0], "max": [1, 1e-13]}, "/bounds/max/1"),
        ({"min": [5e11, 0], "max": [5e11 + 1, 1]}, "/bounds/max/0"),
    ):
        body = {"scene": scene, "format": "npz", "resolution": [4, 4], "bounds": bounds}
        assert_refused_at(client.post("/api/exports", json=body), path)


# --------------------------------------------------------------------------- integers


def test_a_duplicate_of_version_2_63_is_a_422(store_client: TestClient) -> None:
    made = store_client.post("/api/presets", json={"name": "p", "scene": make_scene()}).json()
    response = store_client.post(f"/api/presets/{made['id']}/duplicate", json={"version": TOO_BIG})
    assert_refused_at(response, "/version")


@pytest.mark.parametrize(
    "url",
    [
        f"/api/presets?offset={TOO_BIG}",
        "/api/presets/{id}/versions/" + str(TOO_BIG),
        "/api/presets/{id}/versions/" + str(TOO_BIG) + "/thumbnail.png",
    ],
)
def test_preset_parameters_past_2_63_are_422s_naming_them(store_client: TestClient, url) -> None:
    made = store_client.post("/api/presets", json={"name": "p", "scene": make_scene()}).json()
    response = store_client.get(url.replace("{id}", made["id"]))
    assert response.status_code == 422, response.text
    assert response.json()["detail"]["path"] in ("/offset", "/version")


def test_a_share_link_of_version_2_63_opens_nothing(store_client: TestClient) -> None:
    made = store_client.post("/api/presets", json={"name": "p", "scene": make_scene()}).json()
    response = store_client.get(f"/p/{made['id']}?v={TOO_BIG}")
    assert response.status_code in (404, 422), response.text


def test_slice_indexes_and_projection_options_are_bounded(client: TestClient) -> None:
    assert_refused_at(client.get(f"/api/fields/abc/slice?index={TOO_BIG}"), "/index")
    for query, name in (
        ("spacing=inf", "spacing"),
        ("sigma=nan", "sigma"),
        ("ridge=1e300", "ridge"),
    ):
        response = client.post(f"/api/projections?format=npz&{query}", content=b"PK")
        assert_refused_at(response, f"/{name}")
