"""The scene-in-the-URL codec spec (shared/schema/share-url.md): its vector and limits hold."""

import base64
import json
import re
import zlib

from app.core.settings import REPO_ROOT, Settings
from jetsolve import validate_scene

SPEC = (REPO_ROOT / "shared" / "schema" / "share-url.md").read_text()
PREFIX = "1."


def _encode(document: dict) -> str:
    deflate = zlib.compressobj(9, zlib.DEFLATED, -15)
    raw = deflate.compress(json.dumps(document, separators=(",", ":")).encode()) + deflate.flush()
    return PREFIX + base64.urlsafe_b64encode(raw).decode().rstrip("=")


def _decode(payload: str) -> dict:
    assert payload.startswith(PREFIX)
    data = payload[len(PREFIX) :]
    raw = base64.urlsafe_b64decode(data + "=" * (-len(data) % 4))
    return json.loads(zlib.decompress(raw, -15))


def test_the_test_vector_is_a_valid_scene_and_round_trips() -> None:
    vector = json.loads(re.search(r"^    (\{\"schemaVersion\".*\})$", SPEC, re.MULTILINE).group(1))
    validate_scene(vector)
    payload = _encode(vector)
    assert re.fullmatch(r"1\.[A-Za-z0-9_-]+", payload)
    assert _decode(payload) == vector


def test_the_limits_are_stated_and_match_the_server() -> None:
    assert "at most **8000 characters**" in SPEC
    inflate_limit = int(
        re.search(r"\*\*([\d,]+) bytes\*\* of JSON", SPEC).group(1).replace(",", "")
    )
    (decoder,) = (REPO_ROOT / "frontend" / "src").rglob("shareUrl.ts")  # wherever dialogs keep it
    frontend = decoder.read_text(encoding="utf-8")
    assert f"MAX_INFLATED_BYTES = {inflate_limit:_}" in frontend
    # any link the decoder accepts can be saved as a preset
    assert inflate_limit <= Settings.model_fields["max_preset_bytes"].default
