"""The .jetz particle file: round trips, stated errors, size prediction and refusals."""

import hashlib
import io
import json
import zipfile

import numpy as np
import pytest

from jetsolve.field.jet_field import JetField
from jetsolve.formats.jetz import (
    JETZ_VERSION,
    JetzParticles,
    Lattice,
    find_lattice,
    jetz_size,
    read_jetz,
    write_jetz,
)
from jetsolve.formats.jetz_numbers import MIN_MANTISSA_BITS, round_mantissa


def _trace_free(rng, n, d):
    mu = rng.normal(size=(n, d, d))
    return mu - np.trace(mu, axis1=1, axis2=2)[:, None, None] / d * np.eye(d)


def lattice_record(d=3, order=1, shape=None, seed=0) -> JetzParticles:
    rng = np.random.default_rng(seed)
    shape = shape or ((6, 5, 4) if d == 3 else (9, 7))
    lattice = Lattice(rng.uniform(-1, 0, d), rng.uniform(0.1, 0.3, d), shape)
    n = lattice.count
    mu = _trace_free(rng, n, d) if order == 1 else None
    meta = {"source": "plume.vti", "bounds": [[-1.0] * d, [1.0] * d], "report": {"rel": 0.01}}
    return JetzParticles(rng.normal(size=(n, d)), 1.0, 0.37, mu, lattice, None, meta)


def scattered_record(d=2, order=1, n=300, seed=1) -> JetzParticles:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-2, 3, size=(n, d))
    mu = _trace_free(rng, n, d) if order == 1 else None
    return JetzParticles.from_arrays(
        q, 5 * rng.normal(size=(n, d)), mu, rng.uniform(0.05, 0.4, n), 0.5, lattice=None
    )


def _bytes(record, **options) -> bytes:
    buffer = io.BytesIO()
    written = write_jetz(buffer, record, **options)
    assert written.nbytes == len(buffer.getvalue())
    return buffer.getvalue()


def _f32(x):
    return np.asarray(x, dtype=np.float32).astype(float)


# --- round trips -------------------------------------------------------------------------


@pytest.mark.parametrize("d, order", [(2, 0), (2, 1), (3, 0), (3, 1)])
@pytest.mark.parametrize("compress", [True, False])
def test_lattice_round_trip_is_exact_in_float32(d, order, compress):
    record = lattice_record(d, order)
    back = read_jetz(_bytes(record, compress=compress))
    assert back.layout == "lattice" and back.order == order and back.dim == d
    np.testing.assert_array_equal(back.lattice.origin, record.lattice.origin)
    np.testing.assert_array_equal(back.lattice.spacing, record.lattice.spacing)
    assert back.lattice.shape == record.lattice.shape
    np.testing.assert_array_equal(back.particle_positions(), record.particle_positions())
    np.testing.assert_array_equal(back.momenta, _f32(record.momenta))
    assert back.sigma == record.sigma and back.a == record.a
    assert back.metadata == record.metadata
    if order == 1:
        n = record.count
        kept = record.mu.reshape(n, d * d)[:, :-1]  # the last diagonal entry is the trace's
        np.testing.assert_array_equal(back.mu.reshape(n, d * d)[:, :-1], _f32(kept))
        np.testing.assert_allclose(np.trace(back.mu, axis1=1, axis2=2), 0, atol=1e-12)
        np.testing.assert_allclose(back.mu, record.mu, rtol=0, atol=1e-6)


@pytest.mark.parametrize("precision", ["float32", "float16"])
def test_writing_what_was_read_stores_the_same_arrays(precision):
    for record in (lattice_record(), scattered_record()):
        data = _bytes(record, precision=precision)
        first, again = _members(data), _members(_bytes(read_jetz(data), precision=precision))
        assert {k: v for k, v in again.items() if k.endswith(".bin")} == {
            k: v for k, v in first.items() if k.endswith(".bin")
        }
        header, header_again = (json.loads(m.pop("header.json")) for m in (first, again))
        assert all(e == 0 for e in header_again.pop("errors").values())  # nothing more is lost
        header.pop("errors")
        assert header_again == header


def test_scattered_positions_are_within_the_stated_quantisation_step():
    record = scattered_record(d=3, n=500)
    for precision, bits in (("float32", 32), ("float16", 16)):
        data = _bytes(record, precision=precision)
        header = json.loads(zipfile.ZipFile(io.BytesIO(data)).read("header.json"))
        step = np.array(header["positions"]["step"])
        assert header["positions"]["bits"] == bits
        np.testing.assert_allclose(step, np.ptp(record.positions, axis=0) / (2**bits - 1))
        err = np.abs(read_jetz(data).positions - record.positions)
        assert np.all(err <= 0.5 * step * (1 + 1e-6) + 1e-12)
        assert header["errors"]["positions"] == pytest.approx(err.max(), rel=1e-9, abs=1e-15)
    back = read_jetz(_bytes(record))
    np.testing.assert_array_equal(back.momenta, _f32(record.momenta))
    np.testing.assert_array_equal(back.sigma, _f32(record.sigma))


@pytest.mark.parametrize("layout", ["lattice", "scattered"])
def test_float16_adds_at_most_the_stated_error_and_reports_it(layout):
    record = lattice_record() if layout == "lattice" else scattered_record(d=3)
    buffer = io.BytesIO()
    written = write_jetz(buffer, record, precision="float16")
    back = read_jetz(buffer.getvalue())
    got = {"momenta": back.momenta, "mu": back.mu}
    want = {"momenta": record.momenta, "mu": record.mu}
    if layout == "scattered":
        got["sigma"], want["sigma"] = back.sigma, record.sigma
    assert set(written.errors) == set(got) | ({"positions"} if layout == "scattered" else set())
    for name in got:
        err = float(np.abs(got[name] - want[name]).max())
        # float16 keeps 11 significant bits of each array scaled by a power of two; mu's derived
        # entry sums d - 1 stored ones
        bound = 2.0**-11 * float(np.abs(want[name]).max()) * (3 if name == "mu" else 1)
        assert 0 < err <= bound, name
        assert written.errors[name] == pytest.approx(err, rel=1e-12), name


@pytest.mark.parametrize("bits", [10, 16, 22])
def test_mantissa_rounding_is_to_nearest_within_the_stated_step(bits):
    rng = np.random.default_rng(bits)
    x = (rng.normal(size=5000) * 10.0 ** rng.uniform(-6, 6, 5000)).astype(np.float32)
    got = round_mantissa(x, bits)
    rel = np.abs(got.astype(float) - x) / np.abs(x.astype(float))
    assert rel.max() <= 2.0 ** -(bits + 1) * (1 + 1e-6)
    assert np.all(np.sign(got) == np.sign(x))
    # nothing below the kept bits is left, and rounding twice changes nothing
    assert np.all(got.view(np.uint32) & np.uint32((1 << (23 - bits)) - 1) == 0)
    np.testing.assert_array_equal(round_mantissa(got, bits), got)
    # to the nearest representable value: never farther than the value truncated
    truncated = (x.view(np.uint32) & np.uint32((0xFFFFFFFF << (23 - bits)) & 0xFFFFFFFF)).view(
        np.float32
    )
    assert np.all(np.abs(got - x) <= np.abs(truncated - x))
    np.testing.assert_array_equal(round_mantissa(x, 23), x)


def test_rounded_mantissas_shrink_the_file_and_read_back_within_the_stated_error():
    record = lattice_record(d=3, order=1)
    full = _bytes(record)
    sizes = []
    for bits in (20, 14, MIN_MANTISSA_BITS):
        buffer = io.BytesIO()
        written = write_jetz(buffer, record, mantissa_bits=bits)
        data = buffer.getvalue()
        sizes.append(len(data))
        back = read_jetz(data)
        assert written.mantissa_bits == bits
        with zipfile.ZipFile(io.BytesIO(data)) as zf:
            assert json.loads(zf.read("header.json"))["mantissaBits"] == bits
        for name in ("momenta", "mu"):
            want, got = getattr(record, name), getattr(back, name)
            # mu's derived diagonal entry sums d - 1 rounded ones
            bound = 2.0 ** -(bits + 1) * float(np.abs(want).max()) * (3 if name == "mu" else 1)
            err = float(np.abs(got - want).max())
            assert 0 < err <= bound * (1 + 1e-6), name
            assert written.errors[name] == pytest.approx(err, rel=1e-12), name
    assert len(full) > sizes[0] > sizes[1] > sizes[2]


@pytest.mark.parametrize("bits", [9, 24])
def test_mantissa_bits_outside_the_range_or_without_float32_are_refused(bits):
    with pytest.raises(ValueError, match=r"mantissa_bits must be in \[10, 23\], got " + str(bits)):
        write_jetz(io.BytesIO(), lattice_record(), mantissa_bits=bits)
    with pytest.raises(ValueError, match="mantissa_bits needs float32"):
        write_jetz(io.BytesIO(), lattice_record(), precision="float16", mantissa_bits=16)


def test_compression_shrinks_a_smooth_particle_set_and_reads_back_the_same():
    lattice = Lattice([0.0, 0.0, 0.0], [0.05, 0.05, 0.05], (20, 20, 20))
    q = lattice.positions()
    p = np.stack([np.sin(3 * q[:, 1]), np.cos(2 * q[:, 0]), 0 * q[:, 2]], axis=1)
    record = JetzParticles(p, 1.0, 0.1, None, lattice)
    packed, raw = _bytes(record, compress=True), _bytes(record, compress=False)
    assert len(packed) < 0.8 * len(raw)
    np.testing.assert_array_equal(read_jetz(packed).momenta, read_jetz(raw).momenta)


def test_paths_file_objects_and_bytes_read_alike(tmp_path):
    record = scattered_record()
    path = tmp_path / "fit.jetz"
    write_jetz(path, record)
    data = path.read_bytes()
    with open(path, "rb") as fh:
        from_file = read_jetz(fh)
    for back in (read_jetz(path), read_jetz(str(path)), from_file, read_jetz(bytearray(data))):
        np.testing.assert_array_equal(back.positions, read_jetz(data).positions)


def test_mu_with_a_trace_is_stored_whole():
    record = scattered_record(d=2, n=20)
    traced = JetzParticles(record.momenta, 0.0, 0.2, record.mu + np.eye(2), None, record.positions)
    data = _bytes(traced)
    assert json.loads(zipfile.ZipFile(io.BytesIO(data)).read("header.json"))["mu"] == "full"
    np.testing.assert_array_equal(read_jetz(data).mu, _f32(traced.mu))


def test_the_field_of_the_read_particles_is_the_written_one():
    record = lattice_record(d=2, order=1)
    field = JetField(**record.field_arrays()._asdict())
    back = JetField(**read_jetz(_bytes(record)).field_arrays()._asdict())
    pts = np.random.default_rng(3).uniform(-1, 1, size=(50, 2))
    want = field.velocity(pts)
    np.testing.assert_allclose(back.velocity(pts), want, rtol=0, atol=1e-6 * np.abs(want).max())
    again = JetzParticles.from_field(back)
    assert again.layout == "lattice" and again.lattice.shape == record.lattice.shape


# --- lattices ------------------------------------------------------------------------------


def test_find_lattice_recognises_ij_lattices_only():
    lattice = Lattice([-1.0, 0.5, 2.0], [0.1, 0.25, 1.0 / 3.0], (4, 3, 5))
    q = lattice.positions()
    found = find_lattice(q)
    assert found is not None and found.shape == (4, 3, 5)
    np.testing.assert_allclose(found.positions(), q, rtol=0, atol=1e-12)
    rng = np.random.default_rng(0)
    assert find_lattice(q[rng.permutation(len(q))]) is None  # not in 'ij' order
    assert find_lattice(q[:-1]) is None
    assert find_lattice(rng.uniform(size=(60, 3))) is None
    assert JetzParticles.from_arrays(q, np.zeros_like(q)).layout == "lattice"
    assert JetzParticles.from_arrays(q, np.zeros_like(q), lattice=None).layout == "scattered"


# --- size prediction -----------------------------------------------------------------------


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("order", [0, 1])
@pytest.mark.parametrize("layout", ["lattice", "scattered"])
@pytest.mark.parametrize("precision", ["float32", "float16"])
@pytest.mark.parametrize("per_particle_sigma", [False, True])
def test_size_prediction_matches_an_uncompressed_file(
    d, order, layout, precision, per_particle_sigma
):
    rng = np.random.default_rng(7)
    for side in (4, 16) if d == 3 else (8, 64):
        lattice = Lattice(rng.uniform(-1, 1, d), rng.uniform(0.01, 0.1, d), (side,) * d)
        n = lattice.count
        sigma = rng.uniform(0.1, 0.2, n) if per_particle_sigma else float(rng.uniform(0.1, 0.2))
        mu = _trace_free(rng, n, d) if order == 1 else None
        meta = {"source": "field.npz", "bounds": [[0.0] * d, [1.0] * d]}
        where = (lattice, None) if layout == "lattice" else (None, lattice.positions())
        record = JetzParticles(rng.normal(size=(n, d)), 1.0, sigma, mu, *where, meta)
        real = len(_bytes(record, precision=precision, compress=False))
        predicted = jetz_size(
            n, d, order, layout, precision, per_particle_sigma=per_particle_sigma, metadata=meta
        )
        # only the lengths of the header's numbers are guessed
        assert abs(predicted - real) <= min(64, 0.01 * real), (n, predicted, real)
        assert len(_bytes(record, precision=precision)) < predicted + 64


# --- refusals ------------------------------------------------------------------------------


def _members(data: bytes) -> dict:
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        return {name: zf.read(name) for name in zf.namelist()}


def _rezip(members: dict, header_edit=None, rehash=()) -> bytes:
    """A .jetz rebuilt from members, its header edited, sha256 recomputed for ``rehash``."""
    header = json.loads(members["header.json"])
    for name in rehash:
        header["arrays"][name]["sha256"] = hashlib.sha256(members[f"{name}.bin"]).hexdigest()
    if header_edit:
        header_edit(header)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as zf:
        for name, raw in {**members, "header.json": json.dumps(header).encode()}.items():
            zf.writestr(name, raw)
    return buffer.getvalue()


@pytest.fixture
def good() -> bytes:
    return _bytes(scattered_record(d=3, n=40), compress=False)


def test_refuses_what_is_not_a_zip(good):
    for data in (b"", b"x" * 100, b"\x89PNG\r\n\x1a\n" + bytes(50)):
        with pytest.raises(ValueError, match="not a .jetz file: not a zip archive"):
            read_jetz(data)


def test_refuses_a_truncated_file(good):
    for cut in (len(good) // 3, len(good) // 2, len(good) - 10):
        with pytest.raises(ValueError, match="truncated"):
            read_jetz(good[:cut])


def test_refuses_a_corrupted_member(good):
    members = _members(good)
    offset = good.index(members["momenta.bin"][:16])  # stored raw: its bytes are in the file
    flipped = bytearray(good)
    flipped[offset + 5] ^= 0x40
    with pytest.raises(ValueError, match="momenta.bin is corrupted"):
        read_jetz(bytes(flipped))
    packed = bytearray(_bytes(scattered_record(d=3, n=40)))  # deflated
    info = zipfile.ZipFile(io.BytesIO(bytes(packed))).getinfo("momenta.bin")
    packed[info.header_offset + 30 + len("momenta.bin") + info.compress_size // 2] ^= 0x10
    with pytest.raises(ValueError, match="momenta.bin is corrupted"):
        read_jetz(bytes(packed))
    # a member replaced with a consistent zip CRC is caught by the header's sha256
    members["momenta.bin"] = bytes(len(members["momenta.bin"]))
    with pytest.raises(ValueError, match=r"momenta.bin is corrupted \(its sha256"):
        read_jetz(_rezip(members))


def test_refuses_a_newer_version_naming_both(good):
    data = _rezip(_members(good), lambda h: h.update(version=JETZ_VERSION + 1, minor=3))
    with pytest.raises(ValueError) as info:
        read_jetz(data)
    assert str(info.value) == "written by a newer Jetfield: version 2, this one reads 1"
    newer_minor = _rezip(_members(good), lambda h: h.update(minor=9, future_field=[1, 2]))
    assert read_jetz(newer_minor).count == 40  # additive changes are read


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda h: h.update(format="zip"), "format 'zip'"),
        (lambda h: h.update(version="one"), "no valid version"),
        (lambda h: h.update(dim=4), "dim 4"),
        (lambda h: h.update(layout="spiral"), "unknown layout"),
        (lambda h: h.update(count=41), r"momenta has shape \[40, 3\], expected \[41, 3\]"),
        (lambda h: h["arrays"]["momenta"].update(dtype="<f8"), "dtype '<f8'"),
        (lambda h: h["arrays"]["momenta"].update(shape=[40, 2]), "momenta.bin has 480 bytes"),
        (lambda h: h["arrays"]["momenta"].update(member="gone.bin"), "gone.bin is missing"),
        (lambda h: h["arrays"].pop("mu"), "lists no mu array"),
        (lambda h: h.update(positions=None), "scattered layout has no positions"),
    ],
)
def test_refuses_a_header_that_disagrees_with_the_members(good, edit, message):
    with pytest.raises(ValueError, match=message):
        read_jetz(_rezip(_members(good), edit))


def test_refuses_missing_header(good):
    members = _members(good)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as zf:
        zf.writestr("momenta.bin", members["momenta.bin"])
    with pytest.raises(ValueError, match="header.json is missing"):
        read_jetz(buffer.getvalue())
    members["header.json"] = b"{not json"
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as zf:
        for name, raw in members.items():
            zf.writestr(name, raw)
    with pytest.raises(ValueError, match="header.json is not valid JSON"):
        read_jetz(buffer.getvalue())


def test_refuses_nan_and_nonpositive_sigma(good):
    members = _members(good)
    momenta = np.frombuffer(members["momenta.bin"], "<f4").copy()
    momenta[7] = np.nan
    members["momenta.bin"] = momenta.tobytes()
    with pytest.raises(ValueError, match="momenta contains NaN or Inf"):
        read_jetz(_rezip(members, rehash=["momenta"]))
    members = _members(good)
    sigma = np.frombuffer(members["sigma.bin"], "<f4").copy()
    sigma[3] = -0.5
    members["sigma.bin"] = sigma.tobytes()
    with pytest.raises(ValueError, match="sigma must be > 0"):
        read_jetz(_rezip(members, rehash=["sigma"]))


def test_refuses_to_write_what_it_cannot_store():
    record = scattered_record(n=10)
    with pytest.raises(ValueError, match="precision must be one of"):
        write_jetz(io.BytesIO(), record, precision="float64")
    huge = JetzParticles(np.full((4, 2), 1e300), 1.0, 1.0, None, None, np.zeros((4, 2)))
    with pytest.raises(ValueError, match="do not fit in float32"):
        write_jetz(io.BytesIO(), huge)
    with pytest.raises(ValueError, match="sigma must be > 0"):
        JetzParticles(np.zeros((4, 2)), 1.0, 0.0, None, None, np.zeros((4, 2)))
    with pytest.raises(ValueError, match="metadata is not JSON"):
        write_jetz(io.BytesIO(), JetzParticles(**{**record.__dict__, "metadata": {"x": {1j}}}))
