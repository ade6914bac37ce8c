"""The committed field fixture (shared/fixtures/field-reference.json) still matches jetsolve.

The browser's evaluator is tested against that file; regenerating it here keeps it from rotting
when jetsolve's field changes.
"""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "gen_field_fixture.py"


@pytest.fixture(scope="module")
def generator():
    spec = importlib.util.spec_from_file_location("gen_field_fixture", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_fixture_matches_a_fresh_build(generator):
    committed = json.loads(generator.FIXTURE.read_text())
    fresh = generator.build()
    assert [c["name"] for c in committed["cases"]] == [c["name"] for c in fresh["cases"]]
    for old, new in zip(committed["cases"], fresh["cases"]):
        # inputs are identical; outputs agree to rounding (BLAS or numpy may move the last bits)
        for key in ("dim", "a", "particles", "points"):
            assert old[key] == new[key], (
                f"{old['name']}: {key} changed: run scripts/gen_field_fixture.py"
            )
        for key in ("velocity", "gradient"):
            want, got = np.asarray(new[key]), np.asarray(old[key])
            scale = np.abs(want).max()
            assert np.abs(got - want).max() <= 1e-13 * scale, (
                f"{old['name']}: {key} changed: run scripts/gen_field_fixture.py"
            )


def test_fixture_covers_what_the_browser_must_get_right(generator):
    cases = generator.build()["cases"]
    assert {c["dim"] for c in cases} == {2, 3}
    assert {c["a"] for c in cases} >= {0.0, 1.0} and any(0 < c["a"] < 1 for c in cases)
    for case in cases:
        particles = case["particles"]
        assert len({p["sigma"] for p in particles}) == len(particles), "per-particle sigma"
        jets = [p for p in particles if "mu" in p]
        assert 0 < len(jets) < len(particles), "mixed orders"
        for p in jets:
            mu = np.asarray(p["mu"])
            assert np.abs(mu - mu.T).max() > 0.1, "non-symmetric mu (a transposed mu must show)"
        if case["a"] == 1.0:
            div = np.trace(np.asarray(case["gradient"]), axis1=1, axis2=2)
            assert np.abs(div).max() <= 1e-12 * np.abs(case["gradient"]).max()


def test_check_flag_reports_up_to_date(generator, capsys):
    assert generator.main(["--check"]) == 0
    assert "up to date" in capsys.readouterr().out


def test_check_tells_rounding_from_a_real_change(generator):
    fresh = generator.build()
    nudged = json.loads(json.dumps(fresh))
    case = nudged["cases"][0]
    case["velocity"][0][0] *= 1 + 1e-15  # rounding: still up to date
    assert generator.matches(nudged, fresh)
    case["velocity"][0][0] += 1e-6  # a real change
    assert not generator.matches(nudged, fresh)
