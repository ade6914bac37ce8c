"""``/api/gallery``: built-in presets from ``examples/`` and their streamline thumbnails."""

import json
import shutil
import struct
import zlib
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.core.settings import REPO_ROOT, Settings
from app.main import create_app
from app.services import gallery
from app.services.gallery import ThumbnailCache, load_gallery
from app.services.streamline_png import BACKGROUND, THUMBNAIL_SIZE, encode_png, render_streamlines

EXAMPLES = REPO_ROOT / "examples"
NEW_EXAMPLES = ("vortex-pair-2d", "ring-vortex-3d", "uniform-wind-2d", "shear-layer-2d")


def decode_png(data: bytes) -> np.ndarray:
    """(h, w, 3) uint8 pixels of an 8-bit RGB PNG, each row with filter 0 (as encode_png writes)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length : pos + 12 + length])
        assert crc == zlib.crc32(kind + body)
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, *_ = header
    assert (depth, colour) == (8, 2)
    rows = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(height, 1 + 3 * width)
    assert np.all(rows[:, 0] == 0)
    return rows[:, 1:].reshape(height, width, 3)


@pytest.fixture
def examples_copy(tmp_path: Path) -> Path:
    folder = tmp_path / "examples"
    folder.mkdir()
    for name in ("spin-2d", "ring-vortex-3d"):
        shutil.copy(EXAMPLES / f"{name}.json", folder)
    return folder


@pytest.fixture
def client(dist: Path, examples_copy: Path, tmp_path: Path) -> Iterator[TestClient]:
    settings = Settings(
        frontend_dist=dist,
        examples_dir=examples_copy,
        database_url=f"sqlite:///{tmp_path / 'g.db'}",
    )
    with TestClient(create_app(settings)) as test_client:
        yield test_client


def test_png_encoding_round_trips_pixels() -> None:
    rng = np.random.default_rng(1)
    image = rng.integers(0, 256, size=(7, 5, 3), dtype=np.uint8)
    assert np.array_equal(decode_png(encode_png(image)), image)
    with pytest.raises(ValueError, match="image must be"):
        encode_png(np.zeros((4, 4), np.uint8))


def test_a_horizontal_line_lands_on_the_middle_row() -> None:
    points = np.array([[-0.9, 0.0], [0.9, 0.0]])
    image = decode_png(render_streamlines([(points, np.ones(2))], [-1, -1], [1, 1], size=(16, 16)))
    touched = np.any(image != np.array(BACKGROUND, np.uint8), axis=2)
    rows = np.flatnonzero(touched.any(axis=1))
    assert rows.tolist() == [8]
    assert touched[8].sum() >= 13  # 1.8 of 2 units across 16 pixels
    with pytest.raises(ValueError, match="size"):
        render_streamlines([], [-1, -1], [1, 1], size=(4, 4))


def test_gallery_lists_every_example_with_its_metadata() -> None:
    entries = load_gallery(EXAMPLES)
    assert {e.slug for e in entries} == {p.stem for p in EXAMPLES.glob("*.json")}
    assert set(NEW_EXAMPLES) <= {e.slug for e in entries}
    names = [e.name.casefold() for e in entries]
    assert names == sorted(names)
    for entry in entries:
        document = json.loads((EXAMPLES / f"{entry.slug}.json").read_text())
        assert (entry.name, entry.description) == (document["name"], document["description"])
        assert entry.dim == document["dim"]
        assert f"{entry.dim}d" in entry.tags
    by_slug = {e.slug: e for e in entries}
    assert {"1-jets", "helix", "3d", "constrained"} <= set(by_slug["tornado"].tags)
    assert {"grid", "poisson", "wind"} <= set(by_slug["uniform-wind-2d"].tags)


def test_invalid_files_are_left_out(examples_copy: Path) -> None:
    (examples_copy / "broken.json").write_text('{"schemaVersion": 1, "dim": 4}')
    (examples_copy / "notjson.json").write_text("{")
    assert [e.slug for e in load_gallery(examples_copy)] == ["ring-vortex-3d", "spin-2d"]


def test_api_lists_and_opens_built_in_presets(client: TestClient) -> None:
    items = client.get("/api/gallery").json()["items"]
    assert [i["slug"] for i in items] == ["ring-vortex-3d", "spin-2d"]
    ring = items[0]
    assert ring["dim"] == 3 and ring["sceneUrl"] == "/api/gallery/ring-vortex-3d"
    opened = client.get(ring["sceneUrl"]).json()
    assert opened["scene"] == json.loads((EXAMPLES / "ring-vortex-3d.json").read_text())
    missing = client.get("/api/gallery/nothing")
    assert (
        missing.status_code == 404
        and missing.json()["detail"]["message"] == "no built-in preset named 'nothing'"
    )


@pytest.mark.parametrize("slug", ["spin-2d", "ring-vortex-3d"])
def test_thumbnail_is_a_png_of_streamlines(client: TestClient, slug: str) -> None:
    item = next(i for i in client.get("/api/gallery").json()["items"] if i["slug"] == slug)
    response = client.get(item["thumbnailUrl"])
    assert response.status_code == 200 and response.headers["content-type"] == "image/png"
    image = decode_png(response.content)
    assert image.shape == (THUMBNAIL_SIZE[1], THUMBNAIL_SIZE[0], 3)
    drawn = np.any(image != np.array(BACKGROUND, np.uint8), axis=2).mean()
    assert 0.03 < drawn < 0.9
    again = client.get(item["thumbnailUrl"], headers={"if-none-match": response.headers["etag"]})
    assert again.status_code == 304


def test_thumbnails_are_rendered_once_per_file_content(
    monkeypatch: pytest.MonkeyPatch, examples_copy: Path
) -> None:
    calls: list[str] = []
    monkeypatch.setattr(
        gallery, "render_thumbnail", lambda entry: calls.append(entry.slug) or b"png"
    )
    cache = ThumbnailCache()
    entry = next(e for e in load_gallery(examples_copy) if e.slug == "spin-2d")
    assert cache.get(entry) == cache.get(entry) == b"png"
    assert calls == ["spin-2d"]
    path = examples_copy / "spin-2d.json"
    path.write_text(path.read_text().replace('"sigma": 0.5', '"sigma": 0.55'))
    changed = next(e for e in load_gallery(examples_copy) if e.slug == "spin-2d")
    assert changed.digest != entry.digest
    cache.get(changed)
    assert calls == ["spin-2d", "spin-2d"]
