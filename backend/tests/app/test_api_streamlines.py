import copy

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.core.errors import INTERNAL_ERROR_MESSAGE, INVALID_JSON_MESSAGE
from app.core.settings import Settings
from app.main import create_app
from app.services import streamlines as streamlines_service
from jetsolve import JetField


def _post(client: TestClient, body: dict):
    return client.post("/api/streamlines", json=body)


def test_one_particle_gives_polylines_of_the_real_field(client: TestClient, scene: dict) -> None:
    response = _post(client, {"scene": scene, "maxLines": 20, "seed": 1})
    assert response.status_code == 200
    body = response.json()
    assert set(body) == {"lines", "warnings", "solve"}
    assert 0 < len(body["lines"]) <= 20
    assert isinstance(body["warnings"], list)

    particle = scene["particles"][0]
    field = JetField(
        np.array([particle["position"]], dtype=float),
        np.array([particle["momentum"]], dtype=float),
        None,
        particle["sigma"],
        a=scene["kernel"]["a"],
    )
    for line in body["lines"]:
        points = np.array(line["points"], dtype=float)
        speeds = np.array(line["speeds"], dtype=float)
        assert points.ndim == 2 and points.shape[1] == 2 and points.shape[0] >= 2
        assert speeds.shape == (points.shape[0],)
        assert np.all(np.isfinite(points)) and np.all(np.isfinite(speeds))
        assert np.all(points >= -1 - 1e-9) and np.all(points <= 1 + 1e-9)
        # the API passes the polyline through unchanged: speeds are |u| of this particle's field
        np.testing.assert_allclose(
            speeds, np.linalg.norm(field.velocity(points), axis=1), rtol=1e-6, atol=1e-12
        )


def test_same_seed_gives_the_same_answer(client: TestClient, scene: dict) -> None:
    first = _post(client, {"scene": scene, "seed": 3}).json()
    second = _post(client, {"scene": scene, "seed": 3}).json()
    assert first == second


def test_invalid_scene_is_422_with_a_pointer_into_the_body(client: TestClient, scene: dict) -> None:
    bad = copy.deepcopy(scene)
    bad["particles"][0]["sigma"] = -1
    response = _post(client, {"scene": bad})
    assert response.status_code == 422
    detail = response.json()["detail"]
    assert detail["path"] == "/scene/particles/0/sigma"
    assert detail["message"]
    assert "Traceback" not in response.text


@pytest.mark.parametrize(
    ("body", "path", "message"),
    [
        ({"maxLines": 5}, "/scene", "Field required"),
        ({"scene": [1, 2]}, "/scene", "valid dictionary"),
        ({"scene": {}, "maxLines": 0}, "/maxLines", "greater than or equal to 1"),
        ({"scene": {}, "maxLines": 51}, "/maxLines", "maxLines must be <= 50, got 51"),
        ({"scene": {}, "seed": -1}, "/seed", "greater than or equal to 0"),
        ({"scene": {}, "colour": "red"}, "/colour", "Extra inputs are not permitted"),
        ({"scene": {}, "field": "mesh"}, "/field", "'exact' or 'grid'"),
    ],
)
def test_bad_request_fields_are_named(
    client: TestClient, body: dict, path: str, message: str
) -> None:
    response = _post(client, body)
    assert response.status_code == 422
    detail = response.json()["detail"]
    assert detail["path"] == path
    assert message in detail["message"]


def test_particle_limit_comes_from_settings(client: TestClient, scene: dict) -> None:
    constrained = {"position": [0, 0], "sigma": 0.3, "order": 0, "targetVelocity": [1, 0]}
    crowded = copy.deepcopy(scene)
    crowded["particles"] = [dict(constrained, position=[0.3 * k, 0]) for k in range(6)]
    response = _post(client, {"scene": crowded})
    assert response.status_code == 422
    detail = response.json()["detail"]
    assert detail["path"] == "/scene/particles"
    assert detail["message"].startswith(
        "a scene may hold at most 5 constrained particles (with targetVelocity, solved), got 6"
    )


def test_free_particles_have_their_own_larger_limit(dist) -> None:
    free = {"position": [0, 0], "sigma": 0.3, "order": 0, "momentum": [1, 0]}
    scene = {
        "schemaVersion": 1,
        "dim": 2,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-1, -1], "max": [1, 1]},
        "elements": [],
    }
    settings = Settings(frontend_dist=dist, max_particles=2, max_free_particles=8, max_lines=5)
    with TestClient(create_app(settings)) as client:
        many = dict(scene, particles=[dict(free, position=[0.2 * k - 0.7, 0.1]) for k in range(8)])
        assert _post(client, {"scene": many, "maxLines": 5}).status_code == 200
        too_many = dict(scene, particles=many["particles"] + [free])
        response = _post(client, {"scene": too_many})
        assert response.status_code == 422
        assert response.json()["detail"]["message"] == "a scene may hold at most 8 particles, got 9"


def test_body_that_is_not_json_is_422(client: TestClient) -> None:
    response = client.post(
        "/api/streamlines", content=b"{not json", headers={"Content-Type": "application/json"}
    )
    assert response.status_code == 422
    assert response.json() == {"detail": {"path": "", "message": INVALID_JSON_MESSAGE}}


def test_unexpected_failure_is_a_stable_500_without_traceback(
    monkeypatch: pytest.MonkeyPatch, settings: Settings, scene: dict
) -> None:
    def explode(*_args, **_kwargs):
        raise RuntimeError("secret internals at 0xdeadbeef")

    monkeypatch.setattr(streamlines_service, "streamlines_for_scene", explode)
    with TestClient(create_app(settings), raise_server_exceptions=False) as client:
        response = _post(client, {"scene": scene})
    assert response.status_code == 500
    assert response.json() == {"detail": {"path": "", "message": INTERNAL_ERROR_MESSAGE}}
    assert "secret" not in response.text


def test_numeric_work_runs_off_the_event_loop(
    monkeypatch: pytest.MonkeyPatch, client: TestClient, scene: dict
) -> None:
    import asyncio
    import threading

    seen = {}
    real = streamlines_service.streamlines_for_scene

    def spy(*args, **kwargs):
        seen["thread"] = threading.current_thread().name
        try:
            asyncio.get_running_loop()
            seen["loop"] = True
        except RuntimeError:
            seen["loop"] = False
        return real(*args, **kwargs)

    monkeypatch.setattr(streamlines_service, "streamlines_for_scene", spy)
    assert _post(client, {"scene": scene, "maxLines": 3}).status_code == 200
    assert seen["loop"] is False
    assert seen["thread"] != threading.main_thread().name


def test_an_element_that_would_expand_past_the_limit_is_refused_at_once(
    client: TestClient, scene: dict
) -> None:
    huge = copy.deepcopy(scene)
    huge["elements"] = [
        {
            "id": "loop",
            "type": "circle",
            "center": [0, 0],
            "radius": 1.0,
            "sigma": 0.3,
            "sampling": {"count": 10**9},
        }
    ]
    response = _post(client, {"scene": huge})
    assert response.status_code == 422
    detail = response.json()["detail"]
    assert detail["path"] == "/scene/elements/0"
    assert "element 'loop': count 1000000000 is more than the limit of" in detail["message"]
