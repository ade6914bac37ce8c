"""POST /api/jetz/scene: a .jetz particle file opens as a scene of free particles."""

import io
import zipfile

import numpy as np
import pytest

from jetsolve import JetzParticles, validate_scene, write_jetz
from jetsolve.formats.jetz import Lattice


def jetz_bytes(**kwargs) -> bytes:
    out = io.BytesIO()
    write_jetz(out, JetzParticles(**kwargs))
    return out.getvalue()


def lattice_file(n=3) -> bytes:
    rng = np.random.default_rng(1)
    return jetz_bytes(
        momenta=rng.normal(size=(n * n, 2)),
        a=0.0,
        sigma=0.4,
        lattice=Lattice(origin=[-1.0, -1.0], spacing=[1.0, 1.0], shape=[n, n]),
        metadata={"bounds": {"min": [-2, -2], "max": [2, 2]}},
    )


def test_a_lattice_file_opens_as_free_particles_in_its_box(client):
    r = client.post("/api/jetz/scene?name=fit.jetz", content=lattice_file())
    assert r.status_code == 200, r.text
    scene = r.json()
    validate_scene(scene)
    assert len(scene["particles"]) == 9
    assert scene["bounds"] == {"min": [-2, -2], "max": [2, 2]}
    assert {p["order"] for p in scene["particles"]} == {0}
    xs = sorted({p["position"][0] for p in scene["particles"]})
    assert xs == pytest.approx([-1.0, 0.0, 1.0], abs=1e-6)


def test_a_scattered_1_jet_file_keeps_mu(client):
    mu = [[[0.0, -1.0], [1.0, 0.0]], [[0.5, 0.0], [0.0, -0.5]]]
    body = jetz_bytes(
        momenta=[[0.1, 0.2], [0.0, -0.3]],
        a=0.0,
        sigma=[0.3, 0.5],
        mu=mu,
        positions=[[0.0, 0.0], [0.5, -0.25]],
    )
    r = client.post("/api/jetz/scene", content=body)
    assert r.status_code == 200, r.text
    got = r.json()["particles"]
    assert [p["order"] for p in got] == [1, 1]
    assert np.allclose([p["mu"] for p in got], mu, atol=1e-6)
    assert [p["sigma"] for p in got] == pytest.approx([0.3, 0.5], rel=1e-6)


@pytest.mark.parametrize(
    ("body", "cause"),
    [
        (b"not a zip archive", "not a zip archive"),
        (lattice_file()[:200], "truncated"),
    ],
)
def test_an_unreadable_file_is_refused_naming_the_cause(client, body, cause):
    r = client.post("/api/jetz/scene?name=bad.jetz", content=body)
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert detail["path"] == "/body"
    assert detail["message"].startswith("cannot read the .jetz file: ")
    assert cause in detail["message"]


def test_a_corrupted_member_is_refused(client):
    src = zipfile.ZipFile(io.BytesIO(lattice_file()))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename != "header.json":
                data = bytes([data[0] ^ 0xFF]) + data[1:]
            dst.writestr(info.filename, data)
    r = client.post("/api/jetz/scene", content=out.getvalue())
    assert r.status_code == 422 and "corrupted" in r.text, r.text


def test_a_zip_that_would_inflate_past_the_limit_is_refused_before_reading(client):
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        dst.writestr("header.json", b"{}")
        with dst.open("momenta.bin", "w") as member:  # 300 MiB of zeros, a few KiB deflated
            for _ in range(300):
                member.write(bytes(1024 * 1024))
    r = client.post("/api/jetz/scene", content=out.getvalue())
    assert r.status_code == 413 and "inflates to" in r.text, r.text


def test_more_particles_than_a_scene_holds_are_refused(client, settings):
    n = int(np.ceil(np.sqrt(settings.max_free_particles + 1)))
    r = client.post("/api/jetz/scene", content=lattice_file(n))
    assert r.status_code == 422, r.text
    assert f"holds {n * n:,} particles" in r.text
    assert r.json()["detail"]["path"] == "/particles"
