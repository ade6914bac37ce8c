"""The binary batch codec against its layout and the shared examples."""

import json
import struct

import numpy as np
import pytest

from app.session.binary import HEADER_BYTES, MAGIC, decode_batch, encode_batch, encoded_size

from .session_helpers import EXAMPLES

BIN_EXAMPLES = sorted(EXAMPLES.glob("*.bin"))


def _lines_of(description: dict) -> list:
    return [(line["points"], line["speeds"]) for line in description["lines"]]


def test_there_are_binary_examples() -> None:
    assert {p.name for p in BIN_EXAMPLES} >= {"batch_2d.bin", "batch_3d_coarse.bin"}


@pytest.mark.parametrize("path", BIN_EXAMPLES, ids=lambda p: p.name)
def test_example_decodes_to_its_description(path) -> None:
    data = path.read_bytes()
    expected = json.loads(path.with_suffix(".json").read_text())
    batch = decode_batch(data)
    assert len(data) == expected["byteLength"] and len(data) % 4 == 0
    assert (batch.version, batch.dim, batch.kind) == (
        expected["version"],
        expected["dim"],
        expected["pass"],
    )
    assert (batch.revision, batch.batch, batch.first_line) == (
        expected["revision"],
        expected["batch"],
        expected["firstLine"],
    )
    assert len(batch.lines) == len(expected["lines"])
    for (points, speeds), want in zip(batch.lines, expected["lines"]):
        # the examples hold float32-exact numbers: equality, not closeness
        np.testing.assert_array_equal(points, np.array(want["points"], dtype=np.float32))
        np.testing.assert_array_equal(speeds, np.array(want["speeds"], dtype=np.float32))


@pytest.mark.parametrize("path", BIN_EXAMPLES, ids=lambda p: p.name)
def test_encoding_the_description_gives_the_example_bytes(path) -> None:
    d = json.loads(path.with_suffix(".json").read_text())
    data = encode_batch(
        revision=d["revision"],
        batch=d["batch"],
        first_line=d["firstLine"],
        kind=d["pass"],
        dim=d["dim"],
        lines=_lines_of(d),
    )
    assert data == path.read_bytes()


@pytest.mark.parametrize("dim", [2, 3])
def test_round_trip_keeps_float32_values_and_layout(dim: int) -> None:
    rng = np.random.default_rng(dim)
    lines = [(rng.normal(size=(k, dim)), rng.uniform(0, 3, size=k)) for k in (2, 7, 1, 30)]
    data = encode_batch(
        revision=2**32 - 1, batch=4, first_line=64, kind="coarse", dim=dim, lines=lines
    )
    assert (
        len(data) == encoded_size([2, 7, 1, 30], dim) == HEADER_BYTES + 4 * 4 + 4 * 40 * (dim + 1)
    )
    assert data[:4] == MAGIC and struct.unpack_from("<HBB", data, 4) == (1, dim, 0)
    batch = decode_batch(data)
    assert (batch.revision, batch.batch, batch.first_line, batch.kind) == (
        2**32 - 1,
        4,
        64,
        "coarse",
    )
    for (p, s), (p0, s0) in zip(batch.lines, lines):
        np.testing.assert_array_equal(p, p0.astype(np.float32))
        np.testing.assert_array_equal(s, s0.astype(np.float32))


def test_empty_batch_is_the_bare_header() -> None:
    data = encode_batch(revision=1, batch=0, first_line=0, kind="full", dim=2, lines=[])
    assert len(data) == HEADER_BYTES
    assert decode_batch(data).lines == []


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda b: b[:-4], "the header says"),
        (lambda b: b + b"\0\0\0\0", "the header says"),
        (lambda b: b"XXXX" + b[4:], "must start with"),
        (lambda b: b[:4] + struct.pack("<H", 2) + b[6:], "unsupported batch version 2"),
        (lambda b: b[:6] + bytes([4]) + b[7:], "bad header: dim 4"),
        (lambda b: b[:10], "at least 24 bytes"),
    ],
)
def test_decoder_refuses_malformed_frames(mutate, message: str) -> None:
    good = (EXAMPLES / "batch_2d.bin").read_bytes()
    with pytest.raises(ValueError, match=message):
        decode_batch(mutate(good))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"kind": "medium"}, "kind must be one of"),
        ({"dim": 4}, "dim must be 2 or 3"),
        ({"revision": -1}, "revision must be an integer"),
        ({"revision": 2**32}, "revision must be an integer"),
        ({"lines": [([[0, 0], [1, 1]], [1.0])]}, r"lines\[0\] has 2 points but 1 speeds"),
    ],
)
def test_encoder_names_bad_arguments(kwargs: dict, message: str) -> None:
    args = {"revision": 1, "batch": 0, "first_line": 0, "kind": "full", "dim": 2, "lines": []}
    with pytest.raises(ValueError, match=message):
        encode_batch(**(args | kwargs))
