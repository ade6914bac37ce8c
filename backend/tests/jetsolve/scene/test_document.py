"""Tests of the scene format: schema, examples, validation messages, conversion, versions."""

from __future__ import annotations

import copy
import itertools
import json
import math
import pickle
import random

import numpy as np
import pytest
from jsonschema import Draft202012Validator

from jetsolve.errors import SceneError, json_pointer
from jetsolve.scene import checks as checks_mod
from jetsolve.scene.document import (
    ELEMENT_TYPES,
    MIGRATIONS,
    SCHEMA_PATH,
    SCHEMA_VERSION,
    TEMPLATE_NAMES,
    ParticleSpec,
    Scene,
    load_scene,
    load_schema,
    migrate,
    parse_scene,
    read_scene_file,
    scene_to_dict,
    validate_scene,
)

EXAMPLES = SCHEMA_PATH.parent / "examples"
VALID = sorted((EXAMPLES / "valid").glob("*.json"))
INVALID = sorted(
    p for p in (EXAMPLES / "invalid").glob("*.json") if not p.name.endswith(".expected.json")
)


def _load(path):
    return json.loads(path.read_text(encoding="utf-8"))


def _expected(path):
    return _load(path.with_name(path.stem + ".expected.json"))


def _minimal(dim=2):
    return {
        "schemaVersion": 1,
        "dim": dim,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-1.0] * dim, "max": [1.0] * dim},
        "particles": [
            {
                "position": [0.0] * dim,
                "sigma": 0.5,
                "order": 0,
                "momentum": [1.0] + [0.0] * (dim - 1),
            }
        ],
        "elements": [],
    }


def _raw_schema_paths(doc) -> set[str]:
    """Paths of every error of a plain whole-document jsonschema run (no fast path).

    Missing and unexpected properties map to the property's own path, as ajv's
    instancePath + missingProperty / additionalProperty do.
    """
    schema = load_schema()
    paths = set()
    for err in Draft202012Validator(schema).iter_errors(doc):
        base = list(err.absolute_path)
        if err.validator == "required":
            paths.update(
                json_pointer(base + [k]) for k in err.validator_value if k not in err.instance
            )
        elif err.validator == "additionalProperties":
            allowed = err.schema.get("properties", {})
            paths.update(json_pointer(base + [k]) for k in err.instance if k not in allowed)
        else:
            paths.add(json_pointer(base))
    return paths


def _raises(doc) -> SceneError:
    with pytest.raises(SceneError) as info:
        validate_scene(doc)
    return info.value


# --------------------------------------------------------------------------- the schema itself


def test_schema_is_a_valid_2020_12_schema():
    schema = load_schema()
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    Draft202012Validator.check_schema(schema)


def test_every_property_and_definition_has_title_and_description():
    schema = load_schema()
    missing = []

    def walk(node, where):
        if isinstance(node, dict):
            for name, sub in node.get("properties", {}).items():
                if not ("title" in sub and "description" in sub):
                    missing.append(f"{where}/properties/{name}")
            for key, sub in node.items():
                if key != "if":  # conditions test properties, they do not declare them
                    walk(sub, f"{where}/{key}")
        elif isinstance(node, list):
            for i, sub in enumerate(node):
                walk(sub, f"{where}/{i}")

    walk(schema, "#")
    missing += [
        f"#/$defs/{k}"
        for k, v in schema["$defs"].items()
        if not ("title" in v and "description" in v)
    ]
    assert missing == []


def test_module_constants_match_the_schema():
    schema = load_schema()
    defs = schema["$defs"]
    assert schema["properties"]["schemaVersion"]["const"] == SCHEMA_VERSION
    assert tuple(defs["element"]["properties"]["type"]["enum"]) == ELEMENT_TYPES
    names = defs["gradientTerm"]["properties"]["name"]["enum"]
    assert sorted(names) == sorted(TEMPLATE_NAMES[2] + TEMPLATE_NAMES[3])
    assert not set(TEMPLATE_NAMES[2]) & set(TEMPLATE_NAMES[3])
    # The fast path validates particles one by one: the array itself must carry no
    # constraint beyond its items.
    assert set(schema["properties"]["particles"]) <= {"title", "description", "type", "items"}


def test_load_schema_returns_an_independent_copy():
    first = load_schema()
    first["properties"].clear()
    assert "dim" in load_schema()["properties"]
    validate_scene(_minimal())


# --------------------------------------------------------------------------- examples


def test_the_example_folders_cover_the_required_cases():
    names = {p.stem for p in INVALID}
    assert len(INVALID) >= 12 and len(VALID) >= 5
    required = {
        "missing_schema_version",
        "newer_schema_version",
        "dim_4",
        "sigma_zero",
        "sigma_negative",
        "position_wrong_length",
        "momentum_and_target_velocity",
        "mu_on_order_0",
        "mu_3x3_in_2d",
        "unknown_element_type",
        "helix_in_2d",
        "duplicate_element_id",
        "bounds_min_not_less_than_max",
        "string_for_number",
        "extra_top_level_key",
    }
    assert required <= names
    orphans = [
        p
        for p in (EXAMPLES / "invalid").glob("*.expected.json")
        if not p.with_name(p.name.replace(".expected.json", ".json")).exists()
    ]
    assert orphans == []
    # valid examples cover both dims, every element type, free and constrained 1-jets
    docs = [_load(p) for p in VALID]
    assert {d["dim"] for d in docs} == {2, 3}
    assert {e["type"] for d in docs for e in d["elements"]} == set(ELEMENT_TYPES)
    assert any(d["particles"] == [] and d["elements"] for d in docs)
    particles = [p for d in docs for p in d["particles"]]
    assert any("mu" in p for p in particles) and any("targetGradient" in p for p in particles)


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.stem)
def test_valid_example_passes_and_round_trips(path):
    doc = _load(path)
    validate_scene(doc)
    assert _raw_schema_paths(doc) == set()
    scene = parse_scene(doc)
    assert scene.dim == doc["dim"]
    assert len(scene.particles) == len(doc["particles"])
    for spec, raw in zip(scene.particles, doc["particles"]):
        assert spec.position.shape == (scene.dim,)
        assert spec.is_free == ("momentum" in raw)
        if spec.order == 1:
            matrix = spec.mu if spec.is_free else spec.target_gradient
            np.testing.assert_array_equal(
                matrix, np.array(raw["mu" if spec.is_free else "targetGradient"])
            )
    out = scene_to_dict(scene)
    assert out == doc  # examples are canonical: nothing lost, nothing added
    text = json.dumps(out, allow_nan=False)
    again = scene_to_dict(parse_scene(json.loads(text)))
    assert again == out


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_invalid_example_fails_at_its_recorded_path(path):
    doc = _load(path)
    expected = _expected(path)
    error = _raises(doc)
    assert error.path == expected["path"], str(error)
    assert str(error) == (f"{error.path}: {error.message}" if error.path else error.message)
    with pytest.raises(SceneError) as info:
        parse_scene(doc)
    assert info.value.path == expected["path"]
    raw = _raw_schema_paths(doc)
    if expected["schemaOnly"]:
        assert raw == {expected["path"]}
    else:
        assert raw == set()


def test_load_scene_reads_an_example_file():
    scene = load_scene(EXAMPLES / "valid" / "mixed_orders_3d.json")
    assert scene.dim == 3 and scene.kernel_a == 0.75
    sigmas = [p.sigma for p in scene.particles]
    assert len(set(sigmas)) == len(sigmas)  # per-particle sigma
    free_one_jet = scene.particles[1]
    assert free_one_jet.order == 1 and free_one_jet.is_free
    assert not np.allclose(free_one_jet.mu, free_one_jet.mu.T)  # non-symmetric mu kept as is


# --------------------------------------------------------------------------- messages and order


@pytest.mark.parametrize(
    "mutate, path, message",
    [
        (
            lambda d: d["particles"][0].update(sigma=-1),
            "/particles/0/sigma",
            "-1 is not greater than 0",
        ),
        (
            lambda d: d["particles"][0].update(sigma="abc"),
            "/particles/0/sigma",
            '"abc" is not a number',
        ),
        (lambda d: d["kernel"].update(a=1.5), "/kernel/a", "1.5 is greater than the maximum 1"),
        (lambda d: d.update(dim=4), "/dim", "4 is not one of 2, 3"),
        (lambda d: d["particles"][0].update(order=2), "/particles/0/order", "2 is not one of 0, 1"),
        (
            lambda d: d["particles"][0].update(position=[0, 0, 0]),
            "/particles/0/position",
            "[0, 0, 0] has 3 numbers; a 2D scene needs 2",
        ),
        (
            lambda d: d["particles"][0].update(order=1, mu=[[0, 1, 0], [1, 0, 0], [0, 0, 0]]),
            "/particles/0/mu",
            "3x3 matrix [[0, 1, 0], [1, 0, 0], [0, 0, 0]] in a 2D scene; expected 2x2",
        ),
        (lambda d: d.update(extra=1), "/extra", 'unknown property "extra"'),
        (
            lambda d: d["particles"][0].pop("sigma"),
            "/particles/0/sigma",
            'missing required property "sigma"',
        ),
        (
            lambda d: d.update(bounds={"min": [0, 2], "max": [1, 1]}),
            "/bounds/max/1",
            "max 1 is not greater than min 2 on axis 1",
        ),
        (
            lambda d: d["particles"][0].update(element="nowhere"),
            "/particles/0/element",
            'unknown element "nowhere" (no element has this id)',
        ),
    ],
)
def test_messages_name_the_offending_value(mutate, path, message):
    doc = _minimal()
    mutate(doc)
    error = _raises(doc)
    assert error.path == path
    assert error.message.startswith(message), error.message
    assert str(error).startswith(f"{path}: {message}")


@pytest.mark.parametrize(
    "bad, shown", [(float("nan"), "NaN"), (float("inf"), "Infinity"), (-float("inf"), "-Infinity")]
)
@pytest.mark.parametrize(
    "where", [("particles", 0, "sigma"), ("bounds", "max", 1), ("particles", 0, "momentum", 0)]
)
def test_non_finite_numbers_are_rejected_with_their_path(bad, shown, where):
    doc = _minimal()
    node = doc
    for key in where[:-1]:
        node = node[key]
    node[where[-1]] = bad
    error = _raises(doc)
    assert error.path == json_pointer(where)
    assert error.message == f"{shown} is not a finite number"


def test_non_finite_numbers_in_meta_and_huge_integers_are_rejected():
    doc = _minimal()
    doc["meta"] = {"camera": {"zoom": [1.0, float("nan")]}}
    assert _raises(doc).path == "/meta/camera/zoom/1"
    doc = _minimal()
    doc["particles"][0]["momentum"][1] = 10**400
    error = _raises(doc)
    assert error.path == "/particles/0/momentum/1" and "too large" in error.message


def test_nan_from_a_file_is_rejected_with_its_path(tmp_path):
    text = json.dumps(_minimal()).replace('"sigma": 0.5', '"sigma": NaN')
    file = tmp_path / "nan.json"
    file.write_text(text)
    doc = read_scene_file(file)  # Python's json accepts NaN; validation must not
    with pytest.raises(SceneError) as info:
        load_scene(file)
    assert info.value.path == "/particles/0/sigma"
    assert np.isnan(doc["particles"][0]["sigma"])


def test_first_error_is_first_in_document_order_and_schema_before_semantics():
    doc = _minimal()
    doc["particles"] = [copy.deepcopy(doc["particles"][0]) for _ in range(4)]
    doc["particles"][0]["position"] = [0, 0, 0]  # semantic error, earlier in the document
    doc["particles"][3]["sigma"] = 0  # schema error
    doc["particles"][1]["sigma"] = -2  # schema error, earlier
    assert _raises(doc).path == "/particles/1/sigma"
    assert _raises(doc).path == "/particles/1/sigma"  # deterministic
    doc["particles"][1]["sigma"] = doc["particles"][3]["sigma"] = 0.5
    assert _raises(doc).path == "/particles/0/position"
    # key order decides between siblings
    doc = _minimal()
    doc["dim"], doc["kernel"]["a"] = 4, 2
    assert _raises(doc).path == "/dim"
    reordered = {"kernel": doc.pop("kernel"), **doc}
    assert _raises(reordered).path == "/kernel/a"


def test_json_pointer_escapes_slash_and_tilde():
    assert json_pointer([]) == ""
    assert json_pointer(["a/b~c", 0]) == "/a~1b~0c/0"
    doc = _minimal()
    doc["x/y"] = 1
    assert _raises(doc).path == "/x~1y"


def test_a_non_object_document_is_rejected_at_the_root():
    error = _raises([1, 2])
    assert error.path == "" and str(error) == error.message
    with pytest.raises(SceneError):
        parse_scene("scene")


# --------------------------------------------------------------------------- the fast path


def _particle_variants():
    """Random particle dicts around valid ones: removed, added and replaced keys."""
    rng = random.Random(1234)
    values = [
        0,
        -1,
        0.5,
        1,
        1.0,
        2,
        True,
        None,
        "",
        "x",
        [],
        {},
        [0, 0],
        [0.0, 1.5, 2],
        [0, 0, 0, 0],
        [[0, 1], [1, 0]],
        [[0, 1, 0], [1, 0, 0], [0, 0, 0]],
        [[0, 1], [1, 0, 0]],
        [[0, 1]],
        ["a", 1],
    ]
    keys = [
        "position",
        "sigma",
        "order",
        "momentum",
        "mu",
        "targetVelocity",
        "targetGradient",
        "id",
        "element",
        "name",
        "extra",
    ]
    bases = [
        {"position": [0, 0], "sigma": 0.5, "order": 0, "momentum": [1, 0]},
        {
            "position": [0, 0, 1],
            "sigma": 1,
            "order": 1,
            "momentum": [1, 0, 0],
            "mu": [[0, 1, 0], [1, 0, 0], [0, 0, 0]],
        },
        {"position": [0, 0], "sigma": 0.5, "order": 0, "targetVelocity": [1, 0], "id": "a"},
        {
            "position": [0, 0],
            "sigma": 0.5,
            "order": 1,
            "targetVelocity": [1, 0],
            "targetGradient": [[0, 1], [1, 0]],
            "element": "e",
            "name": "n",
        },
    ]
    yield from bases
    for _ in range(3000):
        p = copy.deepcopy(rng.choice(bases))
        for _ in range(rng.randint(1, 2)):
            key = rng.choice(keys)
            if key in p and rng.random() < 0.3:
                del p[key]
            else:
                p[key] = copy.deepcopy(rng.choice(values))
        yield p


def test_fast_path_accepts_only_schema_valid_particles():
    validator = checks_mod._particle_validator()
    accepted = rejected_valid = 0
    for p in _particle_variants():
        valid = not any(True for _ in validator.iter_errors(p))
        if checks_mod._particle_fast_ok(p):
            assert valid, p
            accepted += 1
        elif valid:
            rejected_valid += 1
    # the fast path is really taken: almost every valid particle skips jsonschema
    assert accepted > 100 and rejected_valid <= 0.1 * accepted
    examples = [p for path in VALID for p in _load(path)["particles"]]
    assert examples and all(checks_mod._particle_fast_ok(p) for p in examples)


def test_validation_agrees_with_a_whole_document_schema_run():
    # Mutated copies of every valid example: the fast path must find an error exactly
    # when plain jsonschema does, at one of the same paths.
    rng = random.Random(99)
    variants = list(itertools.islice(_particle_variants(), 4, None))
    checked = 0
    for path in VALID:
        base = _load(path)
        if not base["particles"]:
            continue
        for _ in range(15):
            doc = copy.deepcopy(base)
            doc["particles"][rng.randrange(len(doc["particles"]))] = copy.deepcopy(
                rng.choice(variants)
            )
            raw = _raw_schema_paths(doc)
            found = list(checks_mod._schema_errors(doc))
            assert bool(raw) == bool(found)
            assert {json_pointer(parts) for parts, _ in found} == raw
            checked += bool(raw)
    assert checked > 20


def _odd_particle_variants():
    """The particle variants, plus copies with a non-finite, huge or wrongly typed number in."""
    rng = random.Random(4321)
    odd = [math.nan, math.inf, -math.inf, 10**400, 1e308, True, "1", None]
    for p in _particle_variants():
        yield p
        if isinstance(p, dict) and rng.random() < 0.5:
            q = copy.deepcopy(p)
            key = rng.choice(
                [
                    k
                    for k in (
                        "position",
                        "momentum",
                        "targetVelocity",
                        "mu",
                        "targetGradient",
                        "sigma",
                    )
                    if k in q
                ]
                or ["sigma"]
            )
            if isinstance(q.get(key), list) and q[key]:
                row = q[key]
                if isinstance(row[0], list):
                    row = rng.choice(row)
                if row:
                    row[rng.randrange(len(row))] = rng.choice(odd)
            else:
                q[key] = rng.choice(odd)
            yield q


def test_clean_particles_are_those_every_stage_accepts():
    # A clean particle must pass the schema, hold only finite numbers and have the
    # lengths of its scene's dimension: the stages skip it, so it must have no problem.
    # Element ids involve the rest of the document: not the particle's own problem.
    class AnyElement:
        def __contains__(self, _):
            return True

    validator = checks_mod._particle_validator()
    clean_count = unclean_valid = 0
    for p in _odd_particle_variants():
        for d in (2, 3):
            ok = (
                not any(True for _ in validator.iter_errors(p))
                and checks_mod._all_finite(p)
                and not any(True for _ in checks_mod._particle_errors(p, (), d, AnyElement()))
            )
            if checks_mod._particle_clean(p, d):
                assert ok, (d, p)
                clean_count += 1
            elif ok:
                unclean_valid += 1
    assert clean_count > 100 and unclean_valid <= 0.1 * clean_count


def test_stand_ins_for_clean_particles_change_no_error():
    # first_problem with clean particles stood in reports what the full stages report.
    def unshortened(doc):
        stages = (
            checks_mod._nonfinite_errors(doc),
            checks_mod._schema_errors(doc),
            checks_mod._semantic_errors(doc),
        )
        for errors in stages:
            error = checks_mod._first(doc, errors)
            if error is not None:
                return error
        return None

    rng = random.Random(5)
    variants = list(_odd_particle_variants())
    checked = failing = 0
    for path in VALID:
        base = _load(path)
        if not base["particles"]:
            continue
        for _ in range(20):
            doc = copy.deepcopy(base)
            particles = doc["particles"]
            for _ in range(
                rng.randint(0, 2)
            ):  # a planted variant, or another particle of the document
                planted = (
                    rng.choice(variants) if rng.random() < 0.5 else rng.choice(base["particles"])
                )
                particles[rng.randrange(len(particles))] = copy.deepcopy(planted)
            want, got = unshortened(doc), checks_mod.first_problem(doc)
            assert (want is None) == (got is None), (path, doc["particles"])
            if want is not None:
                assert (got.path, got.message) == (want.path, want.message)
                failing += 1
            checked += 1
    assert checked > 50 and 0 < failing < checked


# --------------------------------------------------------------------------- versions


def test_migrate_leaves_a_current_document_alone():
    doc = _minimal()
    assert migrate(doc) is doc


@pytest.mark.parametrize(
    "version, message",
    [
        (7, "schemaVersion 7 is newer than this Jetfield supports (1)"),
        (0, "schemaVersion 0 is not a known version (supported: 1)"),
        ("1", '"1" is not an integer schema version'),
        (True, "true is not an integer schema version"),
    ],
)
def test_migrate_refuses_unknown_versions(version, message):
    doc = _minimal()
    doc["schemaVersion"] = version
    for call in (migrate, validate_scene, parse_scene):
        with pytest.raises(SceneError) as info:
            call(doc)
        assert info.value.path == "/schemaVersion"
        assert info.value.message == message


def test_missing_schema_version_is_reported_at_its_path():
    doc = _minimal()
    del doc["schemaVersion"]
    for call in (migrate, validate_scene, parse_scene):
        with pytest.raises(SceneError) as info:
            call(doc)
        assert info.value.path == "/schemaVersion"


def test_registered_migrations_run_in_order(monkeypatch):
    # A hypothetical version 0 stored the kernel blend as a bare number.
    def from_v0(doc):
        doc["kernel"] = {"a": doc.pop("kernelBlend")}
        return doc

    monkeypatch.setitem(MIGRATIONS, 0, from_v0)
    old = _minimal()
    old["schemaVersion"] = 0
    old["kernelBlend"] = old.pop("kernel")["a"] * 0.5
    before = copy.deepcopy(old)
    new = migrate(old)
    assert old == before  # input untouched
    assert new["schemaVersion"] == 1 and new["kernel"] == {"a": 0.5} and "kernelBlend" not in new
    validate_scene(new)
    assert parse_scene(old).kernel_a == 0.5
    with pytest.raises(SceneError) as info:
        validate_scene(old)
    assert info.value.path == "/schemaVersion" and "older" in info.value.message
    with pytest.raises(SceneError) as info:
        migrate({**old, "schemaVersion": -1})
    assert info.value.message == "schemaVersion -1 is not a known version (supported: 0, 1)"


# --------------------------------------------------------------------------- files


def test_read_scene_file_errors_name_the_file(tmp_path):
    missing = tmp_path / "nope.json"
    with pytest.raises(SceneError) as info:
        read_scene_file(missing)
    assert info.value.path == "" and str(missing) in info.value.message

    broken = tmp_path / "broken.json"
    lines = ["{", '  "dim": 2,', '  "kernel": {"a": 1.0,}', "}"]
    broken.write_text("\n".join(lines))
    with pytest.raises(SceneError) as info:
        read_scene_file(broken)
    column = lines[2].index(",}") + 2  # 1-based column of the stray "}"
    assert str(broken) in str(info.value) and f"line 3, column {column}" in str(info.value)

    array = tmp_path / "array.json"
    array.write_text("[1, 2]")
    with pytest.raises(SceneError, match="must hold a JSON object"):
        read_scene_file(array)

    binary = tmp_path / "binary.json"
    binary.write_bytes(b'{"name": "\xff"}')
    with pytest.raises(SceneError, match="not UTF-8"):
        read_scene_file(binary)

    with pytest.raises(SceneError, match="cannot read scene file"):
        read_scene_file(tmp_path)  # a directory


def test_read_scene_file_accepts_a_byte_order_mark(tmp_path):
    file = tmp_path / "bom.json"
    file.write_bytes(b"\xef\xbb\xbf" + json.dumps(_minimal()).encode())
    assert read_scene_file(file) == _minimal()


# --------------------------------------------------------------------------- errors


def test_scene_error_attributes_string_and_pickling():
    error = SceneError("/particles/3/sigma", "-1 is not greater than 0")
    assert isinstance(error, ValueError)
    assert (error.path, error.message) == ("/particles/3/sigma", "-1 is not greater than 0")
    assert str(error) == "/particles/3/sigma: -1 is not greater than 0"
    clone = pickle.loads(pickle.dumps(error))
    assert (clone.path, clone.message, str(clone)) == (error.path, error.message, str(error))
    assert str(SceneError("", "cannot read scene file x.json")) == "cannot read scene file x.json"
    with pytest.raises(ValueError, match="JSON pointer"):
        SceneError("particles/0", "no leading slash")


# --------------------------------------------------------------------------- data classes


def test_parsed_arrays_are_read_only_float64():
    scene = parse_scene(_load(EXAMPLES / "valid" / "constrained_1jets_2d.json"))
    arrays = [scene.bounds_min, scene.bounds_max]
    for p in scene.particles:
        arrays += [
            a
            for a in (p.position, p.momentum, p.mu, p.target_velocity, p.target_gradient)
            if a is not None
        ]
    for a in arrays:
        assert a.dtype == np.float64 and not a.flags.writeable
    assert scene.particles[0].target_gradient.shape == (2, 2)
    assert scene.particles[0].momentum is None and scene.particles[0].mu is None


def test_parse_scene_shares_no_mutable_state_with_the_document():
    doc = _load(EXAMPLES / "valid" / "solved_circle_2d.json")
    scene = parse_scene(doc)
    expected = scene_to_dict(scene)
    doc["elements"][0]["radius"] = 99
    doc["meta"]["tags"].append("changed")
    doc["particles"][0]["position"][0] = 99
    assert scene_to_dict(scene) == expected


@pytest.mark.parametrize(
    "name, constrained",
    [
        ("free_0jets_2d", False),
        ("constrained_1jets_2d", True),
        ("mixed_orders_3d", True),
        ("all_elements_3d", True),
        ("elements_2d", True),
        ("solved_circle_2d", False),
    ],
)
def test_is_constrained_tells_whether_a_solve_is_needed(name, constrained):
    assert parse_scene(_load(EXAMPLES / "valid" / f"{name}.json")).is_constrained is constrained


def test_a_scene_built_in_code_serialises_to_a_valid_document():
    rng = np.random.default_rng(5)
    mu = rng.normal(size=(3, 3))
    particles = (
        ParticleSpec(
            position=rng.normal(size=3),
            sigma=0.3,
            order=1,
            momentum=rng.normal(size=3),
            mu=mu,
            element="h",
        ),
        ParticleSpec(
            position=np.zeros(3), sigma=np.float64(0.2), order=0, target_velocity=[0, 0, 1]
        ),
    )
    helix = {
        "id": "h",
        "type": "helix",
        "center": [0, 0, 0],
        "radius": 1,
        "pitch": 1,
        "turns": 1,
        "sigma": 0.3,
    }
    scene = Scene(
        dim=3,
        kernel_a=1,
        bounds_min=[-2, -2, -2],
        bounds_max=[2, 2, 2],
        particles=particles,
        elements=(helix,),
        meta={"k": [1, 2]},
    )
    doc = scene_to_dict(scene)
    validate_scene(doc)
    back = parse_scene(json.loads(json.dumps(doc, allow_nan=False)))
    np.testing.assert_array_equal(back.particles[0].mu, mu)  # exact: JSON floats round trip
    assert scene_to_dict(back) == doc


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(sigma=0.0), "sigma"),
        (dict(sigma=float("nan")), "sigma"),
        (dict(sigma="big"), "sigma must be a finite number > 0, got 'big'"),
        (dict(order=2), "order"),
        (dict(position=[0, 0, 0, 0]), "position"),
        (dict(position=[[0, 0], [1]]), "position"),
        (dict(target_velocity=[1, 0]), "exactly one of momentum"),
        (dict(mu=[[0, 1], [1, 0]]), "mu is not allowed"),
        (dict(order=1), "mu is required"),
        (dict(order=1, mu=np.zeros((3, 3))), r"mu must have shape \(2, 2\)"),
        (dict(momentum=[1, 0, 0]), r"momentum must have shape \(2,\)"),
        (dict(id=3), "id must be a string"),
    ],
)
def test_particle_spec_validates_its_arguments(kwargs, match):
    args = dict(position=[0, 0], sigma=0.5, order=0, momentum=[1, 0])
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        ParticleSpec(**args)


def test_scene_validates_its_arguments():
    p2 = ParticleSpec(position=[0, 0], sigma=0.5, order=0, momentum=[1, 0])
    base = dict(dim=3, kernel_a=1.0, bounds_min=[0, 0, 0], bounds_max=[1, 1, 1])
    with pytest.raises(ValueError, match="particles\\[0\\] has dimension 2"):
        Scene(**base, particles=(p2,))
    with pytest.raises(ValueError, match="bounds_min must be < bounds_max"):
        Scene(**{**base, "bounds_max": [1, 0, 1]})
    for a in (1.5, -0.1, None, float("nan")):
        with pytest.raises(ValueError, match="kernel_a"):
            Scene(**{**base, "kernel_a": a})
    with pytest.raises(ValueError, match="dim"):
        Scene(**{**base, "dim": 4})


def test_the_quick_finiteness_scan_agrees_with_the_locating_walk():
    rng = random.Random(7)
    odd = [math.nan, math.inf, -math.inf, 10**400, -(10**400), 1e308, 0.5, 3, True, None, "x"]
    agreed = flagged = 0
    for path in VALID:
        base = _load(path)
        for _ in range(40):
            doc = copy.deepcopy(base)
            node = doc
            while True:  # walk to a random leaf container and plant an odd value
                items = list(node.items()) if isinstance(node, dict) else list(enumerate(node))
                if not items:
                    break
                key, child = rng.choice(items)
                if not isinstance(child, (dict, list)) or rng.random() < 0.3:
                    node[key] = rng.choice(odd)
                    break
                node = child
            located = any(True for _ in checks_mod._nonfinite_errors(doc))
            assert checks_mod._all_finite(doc) == (not located)
            agreed += 1
            flagged += located
    assert agreed > 100 and 0 < flagged < agreed


def test_parsed_particles_equal_checked_construction():
    for path in VALID:
        doc = _load(path)
        for parsed, raw in zip(parse_scene(doc).particles, doc["particles"]):
            checked = ParticleSpec(
                position=raw["position"],
                sigma=raw["sigma"],
                order=raw["order"],
                momentum=raw.get("momentum"),
                mu=raw.get("mu"),
                target_velocity=raw.get("targetVelocity"),
                target_gradient=raw.get("targetGradient"),
                id=raw.get("id"),
                element=raw.get("element"),
                name=raw.get("name"),
            )
            for attr in ("position", "momentum", "mu", "target_velocity", "target_gradient"):
                got, want = getattr(parsed, attr), getattr(checked, attr)
                assert (got is None) == (want is None)
                if got is not None:
                    assert (
                        got.dtype == np.float64
                        and not got.flags.writeable
                        and np.array_equal(got, want)
                    )
            assert (parsed.sigma, parsed.order, parsed.id, parsed.element, parsed.name) == (
                checked.sigma,
                checked.order,
                checked.id,
                checked.element,
                checked.name,
            )
            assert type(parsed.sigma) is float
