"""``/api/dynamics`` and ``/api/sequences``: the frames of a run, sequence jobs, refusals."""

import io
import threading
import zipfile

import numpy as np
import pytest

from app.services import sequences as sequences_service

PAIR = {
    "schemaVersion": 1,
    "name": "pair",
    "dim": 2,
    "kernel": {"a": 1.0},
    "bounds": {"min": [-2, -2], "max": [2, 2]},
    "particles": [
        {"position": [-0.5, 0], "sigma": 0.5, "order": 0, "momentum": [0, 1]},
        {"position": [0.5, 0], "sigma": 0.5, "order": 1, "momentum": [0, -1],
         "mu": [[0, -0.2], [0.2, 0]]},
    ],
    "elements": [],
}  # fmt: skip
#: How long a test waits for a job event before it fails (a deadline, not a pause).
DEADLINE = 300


def test_a_run_returns_every_frame_with_its_energy(api):
    r = api.post("/api/dynamics", json={"scene": PAIR, "duration": 0.2, "steps": 20})
    assert r.status_code == 200, r.text
    run = r.json()
    assert len(run["t"]) == 21 and run["t"][-1] == pytest.approx(0.2)
    q, mu = np.array(run["q"]), np.array(run["mu"])
    assert q.shape == (21, 2, 2) and mu.shape == (21, 2, 2, 2)
    assert np.array_equal(q[0], [[-0.5, 0], [0.5, 0]])
    assert q[-1, 0, 1] > 0.05  # the particles moved along their momenta
    assert len(run["energy"]) == 21 and run["energySummary"]["relativeDrift"] < 1e-6
    assert run["sigma"] == 0.5 and run["warnings"] == []


def test_each_particles_jacobian_comes_back_when_asked(api):
    body = {"scene": PAIR, "duration": 0.2, "steps": 20}
    assert api.post("/api/dynamics", json=body).json()["Q"] is None
    r = api.post("/api/dynamics", json=dict(body, includeQ=True))
    assert r.status_code == 200, r.text
    Q = np.array(r.json()["Q"])
    assert Q.shape == (21, 2, 2, 2)
    assert np.array_equal(Q[0], [np.eye(2), np.eye(2)])
    assert np.abs(Q[-1] - np.eye(2)).max() > 1e-3  # the pair's field deformed them
    assert np.abs(np.linalg.det(Q) - 1.0).max() < 1e-6  # a = 1: divergence-free


def test_full_blend_holds_the_designed_momenta(api):
    body = {"scene": PAIR, "duration": 0.5, "steps": 10, "blend": 1}
    p = np.array(api.post("/api/dynamics", json=body).json()["p"])
    assert np.array_equal(p[1:], np.broadcast_to(p[0], p[1:].shape))


@pytest.mark.parametrize(
    ("change", "path", "words"),
    [
        ({"steps": 0}, "/steps", "greater than or equal to 1"),
        ({"steps": 100_000}, "/steps", "less than or equal to"),
        ({"duration": -1}, "/duration", "greater than 0"),
        ({"blend": 2}, "/blend", "less than or equal to 1"),
        ({"speed": 1}, "/speed", "Extra inputs"),
    ],
)
def test_bad_runs_are_refused_naming_the_field(api, change, path, words):
    r = api.post("/api/dynamics", json={"scene": PAIR, "duration": 1, "steps": 10, **change})
    assert r.status_code == 422
    assert r.json()["detail"]["path"] == path and words in r.json()["detail"]["message"]


def test_scenes_that_cannot_move_are_refused_naming_the_field(api):
    mixed = dict(PAIR, particles=[PAIR["particles"][0], dict(PAIR["particles"][1], sigma=0.3)])
    r = api.post("/api/dynamics", json={"scene": mixed, "duration": 1, "steps": 10})
    assert r.status_code == 422 and r.json()["detail"]["path"] == "/scene/particles"
    assert "one shared sigma" in r.json()["detail"]["message"]
    bad = dict(PAIR, particles=[dict(PAIR["particles"][0], sigma=-1)])
    r = api.post("/api/dynamics", json={"scene": bad, "duration": 1, "steps": 10})
    assert r.status_code == 422 and r.json()["detail"]["path"] == "/scene/particles/0/sigma"


def test_a_run_too_large_to_answer_is_refused_at_steps(api, monkeypatch):
    from app.services import dynamics as dynamics_service

    monkeypatch.setattr(dynamics_service, "MAX_PARTICLE_FRAMES", 20)
    r = api.post("/api/dynamics", json={"scene": PAIR, "duration": 1, "steps": 10})
    assert r.status_code == 422 and r.json()["detail"]["path"] == "/steps"
    assert "at most 9 steps" in r.json()["detail"]["message"]


def _keyed(loop=False):
    def key(time, momentum):
        state = {"id": "w", "position": [0, 0], "momentum": momentum, "sigma": 100.0}
        return {"time": time, "particles": [state]}

    timeline = {"interpolation": "linear", "loop": loop,
                "keys": [key(0.0, [1.0, 0.0]), key(1.0, [0.0, 1.0])]}  # fmt: skip
    return dict(PAIR, particles=PAIR["particles"][:1], timeline=timeline)


def _done(api, jobs, body):
    r = api.post("/api/sequences", json=body)
    assert r.status_code == 202, r.text
    job = r.json()
    assert jobs.wait(job["id"], timeout=DEADLINE).status == "done"
    done = api.get(f"/api/jobs/{job['id']}").json()
    assert done["progress"] == 1.0
    return done, api.get(done["resultUrl"])


def test_a_keyed_scene_becomes_a_zip_of_named_frames(api, jobs):
    body = {"scene": _keyed(), "format": "npz", "resolution": [4, 4], "first": 1, "last": 5,
            "fps": 4}  # fmt: skip
    job, result = _done(api, jobs, body)
    assert job["report"]["files"] == [f"pair_{k:04d}.npz" for k in range(1, 6)]
    assert job["report"]["times"] == [0.0, 0.25, 0.5, 0.75, 1.0]
    with zipfile.ZipFile(io.BytesIO(result.content)) as archive:
        assert sorted(archive.namelist()) == job["report"]["files"]
        with np.load(io.BytesIO(archive.read("pair_0003.npz"))) as frame:
            assert np.allclose(frame["velocity"].mean(axis=(0, 1)), [0.5, 0.5], atol=1e-3)


def test_a_stacked_sequence_has_a_time_axis(api, jobs):
    body = {"scene": _keyed(), "format": "npz", "resolution": [4, 3], "first": 1, "last": 3,
            "fps": 2, "packaging": "stack"}  # fmt: skip
    job, result = _done(api, jobs, body)
    with np.load(io.BytesIO(result.content)) as z:
        assert z["velocity"].shape == (3, 4, 3, 2) and np.allclose(z["times"], [0, 0.5, 1])
        assert np.allclose(z["velocity"][2].mean(axis=(0, 1)), [0, 1], atol=1e-3)


def test_a_simulated_sequence_moves(api, jobs):
    body = {"scene": PAIR, "format": "npz", "resolution": [8, 8], "first": 1, "last": 3,
            "fps": 4, "motion": "dynamics", "packaging": "stack"}  # fmt: skip
    _, result = _done(api, jobs, body)
    with np.load(io.BytesIO(result.content)) as z:
        assert not np.allclose(z["velocity"][0], z["velocity"][2])


def test_cancel_a_running_sequence(api, jobs, monkeypatch):
    real = sequences_service.export_sequence
    writing, cancelled = threading.Event(), threading.Event()

    def held(*args, progress, **kwargs):  # the first progress waits for the cancel: mid-run
        def report(fraction):
            progress(fraction)
            writing.set()
            cancelled.wait(DEADLINE)

        return real(*args, progress=report, **kwargs)

    monkeypatch.setattr(sequences_service, "export_sequence", held)
    body = {"scene": _keyed(), "format": "npz", "resolution": [4, 4], "first": 1, "last": 40}
    job = api.post("/api/sequences", json=body).json()
    assert writing.wait(DEADLINE), "the sequence job never reported progress"
    r = api.delete(f"/api/jobs/{job['id']}")
    cancelled.set()
    assert r.status_code == 200 and r.json()["cancelRequested"] is True
    assert jobs.wait(job["id"], timeout=DEADLINE).status == "cancelled"


@pytest.mark.parametrize(
    ("change", "path", "words"),
    [
        ({"resolution": [4, 4, 4]}, "/resolution", "needs 2 resolution entries"),
        ({"first": 5, "last": 2}, "/last", "before the first"),
        ({"last": 5000}, "/last", "at most 1000 frames"),
        ({"packaging": "stack", "format": "vti"}, "/packaging", "format npz"),
        ({"format": "gif"}, "/format", "Input should be"),
        ({"format": "fga"}, "/format", "3D fields"),
        ({"fps": 0}, "/fps", "greater than 0"),
        ({"bounds": {"min": [1, 1], "max": [0, 0]}}, "/bounds/max/0", ""),
        ({"resolution": [1024, 1024], "last": 300}, "/resolution", "voxels in all"),
    ],
)
def test_bad_sequences_are_refused_naming_the_field(api, change, path, words):
    body = {"scene": _keyed(), "format": "npz", "resolution": [4, 4], **change}
    r = api.post("/api/sequences", json=body)
    assert r.status_code == 422, r.text
    assert r.json()["detail"]["path"] == path and words in r.json()["detail"]["message"]


def test_a_simulated_sequence_too_large_is_refused_before_the_job(api, monkeypatch):
    monkeypatch.setattr(sequences_service, "MAX_PAIR_STEPS", 100)
    body = {"scene": PAIR, "format": "npz", "resolution": [4, 4], "motion": "dynamics"}
    r = api.post("/api/sequences", json=body)
    assert r.status_code == 422 and r.json()["detail"]["path"] == "/stepsPerFrame"
    assert "too much work" in r.json()["detail"]["message"]
