"""``/api/session``: message order, binary batches, errors, limits, latest-wins cancellation."""

import copy
import json

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.core.settings import Settings
from app.main import create_app
from app.models.session import SceneMessage
from app.session.admission import INTERACTIVE_HOLD_S, SESSION_FIELD, job_spec
from app.session.binary import decode_batch
from jetsolve import streamlines_for_scene
from jetsolve.trace.scene_lines import COARSE_MAX_STEPS, COARSE_STEPS

from .session_helpers import Received, receive_until, scene_message

FAST = {"maxLines": 12, "coarseLines": 4}


def test_happy_path_sends_solve_then_coarse_then_full_batches_then_done(
    client: TestClient, scene: dict
) -> None:
    with client.websocket_connect("/api/session") as ws:
        ws.send_json(scene_message(1, scene, maxLines=12, coarseLines=4))
        got = receive_until(ws, 1)
    kinds = [e[1] for e in got.events]
    assert kinds[0] == "solve" and kinds[-1] == "done"
    batches = kinds[1:-1]
    assert batches[0] == "coarse" and batches.count("coarse") == 1
    assert batches.count("full") >= 1 and set(batches) == {"coarse", "full"}
    assert all(e[2] == 1 for e in got.events)

    solve, done = got.messages[0], got.messages[-1]
    assert solve["particles"] == [
        dict(scene["particles"][0], momentum=[1.0, 0.0], position=[0.0, 0.0])
    ]
    assert solve["report"]["particles"] == 1
    assert [b.batch for b in got.batches] == list(range(len(got.batches)))
    full = [b for b in got.batches if b.kind == "full"]
    assert [b.first_line for b in full] == list(np.cumsum([0] + [len(b.lines) for b in full[:-1]]))
    assert done["lines"] == len(got.full_lines(1)) and 0 < done["lines"] <= 12
    assert done["coarseLines"] == len(got.batches[0].lines) <= 4
    assert done["batches"] == len(got.batches) and done["dropped"] == 0


def test_coarse_lines_are_short_and_lie_in_the_box(client: TestClient, scene: dict) -> None:
    with client.websocket_connect("/api/session") as ws:
        ws.send_json(scene_message(3, scene, maxLines=4, coarseLines=6))
        got = receive_until(ws, 3)
    coarse = got.batches[0]
    assert coarse.kind == "coarse" and 0 < len(coarse.lines) <= 6
    extent = (
        2.0  # the box is [-1, 1]^d: one extent per direction, and a closing chord of a few steps
    )
    for points, speeds in coarse.lines:
        assert 2 <= len(points) <= 2 * COARSE_MAX_STEPS + 2
        assert (
            np.linalg.norm(np.diff(points, axis=0), axis=1).sum()
            <= 2 * extent + 3 * extent / COARSE_STEPS
        )
        assert np.all(np.abs(points) <= 1 + 1e-6) and np.all(speeds >= 0)


def test_full_pass_equals_the_preview_of_the_same_scene(client: TestClient, scene: dict) -> None:
    # The session's full pass follows the interpolated grid (SESSION_FIELD), and so does the
    # preview with the same settings.
    want = streamlines_for_scene(
        scene, max_lines=15, seed=2, max_steps=Settings().max_steps, field=SESSION_FIELD
    ).lines
    with client.websocket_connect("/api/session") as ws:
        ws.send_json(scene_message(1, scene, maxLines=15, seed=2, coarseLines=0))
        got = receive_until(ws, 1)
    assert all(b.kind == "full" for b in got.batches)
    lines = got.full_lines(1)
    assert len(lines) == len(want) > 0
    for (points, speeds), line in zip(lines, want):
        # float32 on the wire: relative 2^-24 of the coordinate, absolute 1e-7 near zero
        np.testing.assert_allclose(points, line.points, rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose(speeds, line.speeds, rtol=1e-6, atol=1e-7)


def test_full_pass_is_close_to_the_rest_answer(client: TestClient, scene: dict) -> None:
    # REST traces the exact field; the session's grid differs by the interpolation error only.
    rest = client.post("/api/streamlines", json={"scene": scene, "maxLines": 15, "seed": 2}).json()
    with client.websocket_connect("/api/session") as ws:
        ws.send_json(scene_message(1, scene, maxLines=15, seed=2, coarseLines=0))
        got = receive_until(ws, 1)
    lines = got.full_lines(1)
    assert len(lines) == len(rest["lines"]) > 0
    top = max(max(want["speeds"]) for want in rest["lines"])
    for (points, speeds), want in zip(lines, rest["lines"]):
        assert len(points) == len(want["points"])
        np.testing.assert_allclose(points, want["points"], rtol=0, atol=1e-3)
        np.testing.assert_allclose(speeds, want["speeds"], rtol=0, atol=1e-3 * top)


def test_rest_on_the_grid_field_gives_the_session_lines(client: TestClient, scene: dict) -> None:
    rest = client.post(
        "/api/streamlines", json={"scene": scene, "maxLines": 15, "seed": 2, "field": SESSION_FIELD}
    ).json()
    with client.websocket_connect("/api/session") as ws:
        ws.send_json(scene_message(1, scene, maxLines=15, seed=2, coarseLines=0))
        lines = receive_until(ws, 1).full_lines(1)
    assert len(lines) == len(rest["lines"]) > 0
    for (points, _), want in zip(lines, rest["lines"]):
        np.testing.assert_allclose(points, want["points"], rtol=1e-6, atol=1e-7)


def test_bad_scene_is_an_error_message_and_the_session_stays_usable(
    client: TestClient, scene: dict
) -> None:
    bad = copy.deepcopy(scene)
    bad["particles"][0]["sigma"] = -1
    with client.websocket_connect("/api/session") as ws:
        ws.send_json(scene_message(1, bad))
        got = receive_until(ws, 1)
        assert got.messages == [
            {
                "type": "error",
                "revision": 1,
                "path": "/scene/particles/0/sigma",
                "message": got.messages[0]["message"],
            }
        ]
        assert "-1" in got.messages[0]["message"]
        ws.send_json(scene_message(2, scene, **FAST))
        assert receive_until(ws, 2).done(2)["lines"] > 0


def test_singular_system_is_reported_at_the_particles(client: TestClient, scene: dict) -> None:
    twins = copy.deepcopy(scene)
    target = {"position": [0.2, 0.1], "sigma": 0.3, "order": 0, "targetVelocity": [1, 0]}
    twins["particles"] = [target, dict(target, targetVelocity=[0, 1])]
    with client.websocket_connect("/api/session") as ws:
        ws.send_json(scene_message(1, twins))
        (error,) = receive_until(ws, 1).messages
    assert (error["type"], error["path"]) == ("error", "/scene/particles/0")
    assert "singular" in error["message"]


@pytest.mark.parametrize(
    ("text", "revision", "path", "message"),
    [
        ("{not json", None, "", "message is not valid JSON"),
        ("[1, 2]", None, "", "message must be a JSON object"),
        ('{"type": "ping", "revision": 4}', 4, "/type", "Input should be 'scene'"),
        ('{"type": "scene", "scene": {}}', None, "/revision", "Field required"),
        (
            '{"type": "scene", "revision": -2, "scene": {}}',
            None,
            "/revision",
            "greater than or equal to 0",
        ),
        ('{"type": "scene", "revision": 5, "scene": [1]}', 5, "/scene", "valid dictionary"),
        (
            '{"type": "scene", "revision": 5, "scene": {}, "settings": {"colour": 1}}',
            5,
            "/settings/colour",
            "Extra inputs",
        ),
        (
            '{"type": "scene", "revision": 5, "scene": {}, "settings": {"maxLines": 51}}',
            5,
            "/settings/maxLines",
            "maxLines must be <= 50, got 51",
        ),
        (
            '{"type": "scene", "revision": 5, "scene": {}, "settings": {"maxSteps": 999}}',
            5,
            "/settings/maxSteps",
            "maxSteps must be <= 300, got 999",
        ),
        (
            '{"type": "scene", "revision": 5, "scene": {}, "settings": {"density": 1}}',
            5,
            "/settings/density",
            "greater than or equal to 2",
        ),
        (
            '{"type": "scene", "revision": 5, "scene": {}, "interactive": "yes"}',
            5,
            "/interactive",
            "valid boolean",
        ),
        (
            '{"type": "scene", "revision": 5, "scene": {}, "interactive": 1}',
            5,
            "/interactive",
            "valid boolean",
        ),
        # beyond strict JSON (orjson refuses them, json reads them): the checks name the value
        (
            '{"type": "scene", "revision": 5, "scene": {"schemaVersion": 1, "dim": 2, "particles": '
            '[{"position": [NaN, 0], "sigma": 0.3, "order": 0, "momentum": [1, 0]}], '
            '"elements": []}}',
            5,
            "/scene/particles/0/position/0",
            "NaN is not a finite number",
        ),
        (
            '{"type": "scene", "revision": 1180591620717411303424, "scene": {}}',
            None,
            "/revision",
            "exceeded maximum size",
        ),
    ],
)
def test_malformed_messages_get_named_errors(dist, text, revision, path, message) -> None:
    settings = Settings(frontend_dist=dist, max_particles=5, max_lines=50, max_steps=300)
    with TestClient(create_app(settings)) as client, client.websocket_connect("/api/session") as ws:
        ws.send_text(text)
        error = ws.receive_json()
        assert error["type"] == "error" and (error["revision"], error["path"]) == (revision, path)
        assert message in error["message"]


def test_too_many_particles_and_too_large_messages_are_refused(dist, scene: dict) -> None:
    settings = Settings(frontend_dist=dist, max_particles=3, max_lines=50, max_message_bytes=4096)
    crowded = copy.deepcopy(scene)
    constrained = {"position": [0, 0], "sigma": 0.3, "order": 0, "targetVelocity": [1, 0]}
    crowded["particles"] = [dict(constrained, position=[0.3 * k, 0]) for k in range(4)]
    grid = copy.deepcopy(scene)
    grid["elements"] = [
        {
            "id": "g",
            "type": "grid",
            "min": [-0.5, -0.5],
            "max": [0.5, 0.5],
            "counts": [2, 2],
            "sigma": 0.3,
        }
    ]
    huge = scene_message(3, scene) | {"padding": "x" * 5000}
    with TestClient(create_app(settings)) as client, client.websocket_connect("/api/session") as ws:
        ws.send_json(scene_message(1, crowded))
        assert ws.receive_json() == {
            "type": "error",
            "revision": 1,
            "path": "/scene/particles",
            "message": "a scene may hold at most 3 constrained particles "
            "(with targetVelocity, solved), got 4; "
            "free particles (momentum given) may number up to 50000",
        }
        ws.send_json(scene_message(2, grid))
        assert receive_until(ws, 2).messages == [
            {
                "type": "error",
                "revision": 2,
                "path": "/scene/elements/0",
                "message": "element 'g': grid of [2, 2] is 4 points, "
                "more than the limit of 3 (a scene may expand to at most 3 constrained particles)",
            }
        ]
        ws.send_text(json.dumps(huge))
        error = ws.receive_json()
        assert (error["revision"], error["path"]) == (None, "")
        assert (
            error["message"]
            == f"message is {len(json.dumps(huge).encode())} bytes, the limit is 4096"
        )
        ws.send_bytes(b"\x00\x01")
        assert ws.receive_json()["message"] == "binary messages are not accepted; send JSON text"
        ws.send_json(scene_message(4, scene, **FAST))
        assert receive_until(ws, 4).done(4)["lines"] > 0


@pytest.mark.parametrize("again", [5, 3])
def test_revisions_must_increase(client: TestClient, scene: dict, again: int) -> None:
    with client.websocket_connect("/api/session") as ws:
        ws.send_json(scene_message(5, scene, **FAST))
        receive_until(ws, 5)
        ws.send_json(scene_message(again, scene, **FAST))
        assert ws.receive_json() == {
            "type": "error",
            "revision": again,
            "path": "/revision",
            "message": f"revision must be greater than 5, got {again}",
        }


def _slow_scene(scene: dict) -> dict:
    """Five particles traced densely (density 200): seconds of work, far more than a round trip."""
    slow = copy.deepcopy(scene)
    rng = np.random.default_rng(0)
    slow["particles"] = [
        {
            "position": rng.uniform(-0.8, 0.8, 2).tolist(),
            "sigma": 0.3,
            "order": 0,
            "momentum": rng.normal(size=2).tolist(),
        }
        for _ in range(5)
    ]
    return slow


def test_a_newer_revision_cancels_the_older_one(client: TestClient, scene: dict) -> None:
    with client.websocket_connect("/api/session") as ws:
        ws.send_json(scene_message(1, _slow_scene(scene), maxLines=50, density=200))
        got = Received()
        # wait until revision 1 is being traced (its coarse batch arrived), then supersede it
        while not got.batches:
            got = receive_until_batch(ws, got)
        ws.send_json(scene_message(2, scene, **FAST))
        receive_until(ws, 2, into=got)
    # revision 1 was stopped before its end (a job that ends sends done, and is not dropped);
    # test_session_job checks that a stopped job sends nothing more
    assert got.done(1) is None
    assert got.done(2)["dropped"] == 1 and got.done(2)["lines"] > 0
    # nothing of revision 1 follows the first message of revision 2
    first_of_2 = next(i for i, e in enumerate(got.events) if e[2] == 2)
    assert all(e[2] == 2 for e in got.events[first_of_2:])


def test_an_interactive_revision_left_alone_gets_its_full_pass(
    client: TestClient, scene: dict
) -> None:
    # the held full pass starts when no newer revision comes: a drag that stops still gets its lines
    with client.websocket_connect("/api/session") as ws:
        ws.send_json(dict(scene_message(1, scene, **FAST), interactive=True))
        got = receive_until(ws, 1)
    kinds = [e[1] for e in got.events]
    assert kinds[0] == "solve" and kinds[1] == "coarse" and "full" in kinds and kinds[-1] == "done"
    assert got.done(1)["lines"] == len(got.full_lines(1)) > 0


@pytest.mark.parametrize(("interactive", "hold"), [(True, INTERACTIVE_HOLD_S), (False, 0.0)])
def test_only_an_interactive_revision_holds_its_full_pass(
    settings: Settings, scene: dict, interactive: bool, hold: float
) -> None:
    # how long the hold lasts and what it waits for: test_session_job
    message = SceneMessage.model_validate(
        dict(scene_message(1, scene, **FAST), interactive=interactive)
    )
    assert job_spec(message, settings)["hold_full_s"] == hold


def test_a_refused_newer_revision_still_stops_the_older_work(
    client: TestClient, scene: dict
) -> None:
    with client.websocket_connect("/api/session") as ws:
        ws.send_json(scene_message(1, _slow_scene(scene), maxLines=50, density=200))
        got = Received()
        while not got.batches:
            got = receive_until_batch(ws, got)
        ws.send_json(scene_message(2, scene, maxLines=51))
        receive_until(ws, 2, into=got)
        assert got.messages[-1]["path"] == "/settings/maxLines"
        ws.send_json(scene_message(3, scene, **FAST))
        receive_until(ws, 3, into=got)
    assert got.done(1) is None
    assert got.done(3)["dropped"] == 1


def test_back_to_back_revisions_run_only_the_last(client: TestClient, scene: dict) -> None:
    slow = _slow_scene(scene)
    with client.websocket_connect("/api/session") as ws:
        for revision in (1, 2, 3):
            ws.send_json(scene_message(revision, slow, maxLines=50, density=200))
        ws.send_json(scene_message(4, scene, **FAST))
        got = receive_until(ws, 4)
    assert [got.done(r) for r in (1, 2, 3)] == [None, None, None]
    assert got.done(4)["dropped"] == 3


def receive_until_batch(ws, got: Received) -> Received:
    """Read one message into ``got``."""
    message = ws.receive()
    if message.get("bytes") is not None:
        batch = decode_batch(message["bytes"])
        got.batches.append(batch)
        got.events.append(("bin", batch.kind, batch.revision))
    else:
        body = json.loads(message["text"])
        got.messages.append(body)
        got.events.append(("json", body["type"], body["revision"]))
    return got
