import pytest

from app.core.errors import json_pointer


@pytest.mark.parametrize(
    ("parts", "pointer"),
    [
        ((), ""),
        (("scene", "particles", 0, "sigma"), "/scene/particles/0/sigma"),
        (("a/b", "m~n"), "/a~1b/m~0n"),
    ],
)
def test_json_pointer_escapes_per_rfc_6901(parts: tuple, pointer: str) -> None:
    assert json_pointer(parts) == pointer
