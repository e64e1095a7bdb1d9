"""qvm.vehicle.parameters: the paper's data, vehicle files and their validation."""

import re

import numpy as np
import pytest

from qvm import schemas
from qvm.road import ROAD_KEYS
from qvm.vehicle.parameters import (
    LAJQI2012,
    PARAMETER_NAMES,
    PARAMETER_UNITS,
    Vehicle,
    VehicleFileError,
    as_batch,
    load_vehicle,
    vehicle_from_mapping,
)

# Table 1 and Table 3 of the paper, typed in again here (SI units)
TABLE1 = {"k_s": 55227.0, "c_d": 5230.0, "k_t": 201441.0, "m_s": 295.0, "m_u": 39.0}
TABLE3 = {
    "k_s": (35000.0, 120000.0),
    "c_d": (1000.0, 8000.0),
    "k_t": (120000.0, 320000.0),
    "m_s": (200.0, 350.0),
    "m_u": (30.0, 59.0),
}


def test_parameter_order_is_the_papers():
    assert PARAMETER_NAMES == ("k_s", "c_d", "k_t", "m_s", "m_u")


def test_lajqi2012_is_table1_and_table3():
    assert LAJQI2012.parameters.as_dict() == TABLE1
    assert LAJQI2012.ranges == TABLE3
    np.testing.assert_array_equal(LAJQI2012.bounds, np.array([TABLE3[name] for name in PARAMETER_NAMES]))


def test_vehicle_file_in_config_equals_lajqi2012(repo_root):
    path = repo_root / "config" / "vehicles" / "lajqi2012.yaml"
    spec = load_vehicle(path)
    assert spec.path == path
    assert spec.name == LAJQI2012.name
    assert spec.source == LAJQI2012.source
    assert spec.parameters == LAJQI2012.parameters
    assert spec.ranges == LAJQI2012.ranges


def test_valid_file_loads(vehicle_file):
    path = vehicle_file([("m_u: 39", "m_u: 45.5")])
    spec = load_vehicle(path)
    assert spec.parameters == Vehicle(**{**TABLE1, "m_u": 45.5})
    assert spec.ranges == TABLE3
    assert spec.path == path


def test_ranges_are_optional(vehicle_file):
    # plausible magnitudes: implausible ones load too, with a PlausibilityWarning (test_bad_inputs.py)
    text = "name: no ranges\nparameters: {k_s: 20000, c_d: 2000, k_t: 200000, m_s: 300, m_u: 40}\n"
    spec = load_vehicle(vehicle_file(text=text))
    assert spec.parameters.as_array().tolist() == [20000, 2000, 200000, 300, 40]
    assert spec.ranges == {}


# (replacements in the valid file, parts the message must contain besides the file path)
BAD_FILES = {
    "negative mass": ([("m_s: 295", "m_s: -295")], ["'parameters.m_s'", "must be > 0", "-295"]),
    "zero stiffness": ([("k_t: 201441", "k_t: 0")], ["'parameters.k_t'", "must be > 0"]),
    "nan value": ([("c_d: 5230", "c_d: .nan")], ["'parameters.c_d'", "finite"]),
    "infinite value": ([("k_s: 55227", "k_s: .inf")], ["'parameters.k_s'", "finite"]),
    "string value": ([("k_t: 201441", "k_t: stiff")], ["'parameters.k_t'", "must be a number", "stiff"]),
    "boolean value": ([("m_u: 39", "m_u: true")], ["'parameters.m_u'", "must be a number"]),
    "range misses reference": (
        [("k_s: [35000, 120000]", "k_s: [60000, 120000]")],
        ["'ranges.k_s'", "must contain the reference", "parameters.k_s = 55227"],
    ),
    "reversed range": ([("c_d: [1000, 8000]", "c_d: [8000, 1000]")], ["'ranges.c_d'", "strictly increasing"]),
    "range not a pair": ([("m_s: [200, 350]", "m_s: [200, 300, 350]")], ["'ranges.m_s'", "pair"]),
    "negative range limit": ([("m_u: [30, 59]", "m_u: [-30, 59]")], ["'ranges.m_u[0]'", "must be > 0"]),
    "unknown top-level key": (
        [("source: tests", "source: tests\nwheelbase: 2.5")],
        ["wheelbase", "unknown key"],
    ),
    "unknown parameter key": (
        [("m_u: 39}", "m_u: 39, k_x: 1}")],
        ["unknown key", "'k_x'", "'parameters'"],
    ),
    "missing parameter": ([(", m_u: 39}", "}")], ["'parameters'", "missing", "'m_u'"]),
    "missing ranges entry": ([("  m_u: [30, 59]\n", "")], ["'ranges'", "missing", "'m_u'"]),
    "missing name": ([("name: test vehicle\n", "")], ["missing key 'name'"]),
    "parameters not a mapping": (
        [("parameters: {k_s: 55227, c_d: 5230, k_t: 201441, m_s: 295, m_u: 39}", "parameters: [1, 2]")],
        ["'parameters' must be a mapping"],
    ),
    "invalid yaml": ([("m_u: 39}", "m_u: 39")], ["not valid YAML"]),
}


@pytest.mark.parametrize(("replacements", "parts"), list(BAD_FILES.values()), ids=list(BAD_FILES))
def test_bad_vehicle_file_is_refused_naming_file_key_and_rule(
    vehicle_file, message_with, replacements, parts
):
    path = vehicle_file(replacements)
    with pytest.raises(VehicleFileError, match=message_with(path, *parts)):
        load_vehicle(path)


def test_missing_vehicle_file(tmp_path, message_with):
    path = tmp_path / "nowhere" / "vehicle.yaml"
    with pytest.raises(VehicleFileError, match=message_with(path, "not found")):
        load_vehicle(path)


@pytest.mark.parametrize("text", ["", "- 1\n- 2\n"], ids=["empty file", "a list"])
def test_vehicle_file_that_is_not_a_mapping(vehicle_file, message_with, text):
    path = vehicle_file(text=text)
    with pytest.raises(VehicleFileError, match=message_with(path, "expected a mapping")):
        load_vehicle(path)


def test_vehicle_file_error_is_a_value_error():
    assert issubclass(VehicleFileError, ValueError)


@pytest.mark.parametrize("name", PARAMETER_NAMES)
@pytest.mark.parametrize("value", [-1.0, 0.0, np.nan, np.inf], ids=["negative", "zero", "nan", "inf"])
def test_vehicle_refuses_non_positive_or_non_finite(name, value, message_with):
    with pytest.raises(VehicleFileError, match=message_with(f"'{name}'")):
        Vehicle(**{**TABLE1, name: value})


def test_replace_changes_one_parameter_and_refuses_unknown_names():
    v = LAJQI2012.parameters.replace(c_d=8000.0)
    assert v.as_dict() == {**TABLE1, "c_d": 8000.0}
    with pytest.raises(KeyError, match="damping.*valid"):
        LAJQI2012.parameters.replace(damping=1.0)


def test_as_batch_accepts_the_documented_forms():
    expected = np.array([list(TABLE1.values())])
    v = LAJQI2012.parameters
    forms = {
        "spec": LAJQI2012,
        "vehicle": v,
        "list of vehicles": [v, v],
        "mapping": {name: [value] for name, value in TABLE1.items()},
        "array (5,)": list(TABLE1.values()),
        "array (n, 5)": [list(TABLE1.values())] * 3,
    }
    for label, form in forms.items():
        batch = as_batch(form)
        assert batch.dtype == float and batch.flags.c_contiguous, label
        assert batch.shape[1] == 5, label
        np.testing.assert_array_equal(batch, np.repeat(expected, batch.shape[0], axis=0), err_msg=label)


def test_as_batch_refuses_bad_shapes_and_values():
    with pytest.raises(ValueError, match=r"wrong shape.*\(n_runs, 5\).*\(2, 4\)"):
        as_batch(np.ones((2, 4)))
    bad = np.ones((3, 5))
    bad[2, 3] = -1.0
    with pytest.raises(ValueError, match="parameter set 2 has m_s = .*-1.0.*positive and finite"):
        as_batch(bad)
    with pytest.raises(KeyError, match="missing.*'m_u'"):
        as_batch({name: [1.0] for name in PARAMETER_NAMES[:4]})


def test_as_batch_message_shows_the_value_as_a_plain_number():
    bad = np.ones((1, 5))
    bad[0, 3] = -1.0
    with pytest.raises(ValueError, match=r"has m_s = -1\.0;"):
        as_batch(bad)


def test_vehicle_file_reads_exponent_floats_the_yaml_1_2_way(tmp_path):
    # PyYAML (YAML 1.1) reads 2.0e5 as the string '2.0e5'; users write it, so qvm reads floats
    path = tmp_path / "v.yaml"
    path.write_text(
        "name: x\nparameters: {k_s: 5.5227e4, c_d: 5230, k_t: 2.01441e5, m_s: 295, m_u: 39}\n"
        "suspension: {bump_stop: {gap: 0.06, stiffness: 2.0e5, cubic: 1e7}}\n"
    )
    spec = load_vehicle(path)
    assert spec.parameters.k_t == 201441.0
    assert spec.suspension.bump_stop.stiffness == 2.0e5 and spec.suspension.bump_stop.cubic == 1e7


def _numbers(schema, key=""):
    """(key, sub-schema) of every number in a schema, through properties, items and $defs."""
    if schema.get("type") in ("number", "integer"):
        yield key, schema
    for name, sub in {**schema.get("properties", {}), **schema.get("$defs", {})}.items():
        yield from _numbers(sub, f"{key}.{name}".lstrip("."))
    if isinstance(schema.get("items"), dict):
        yield from _numbers(schema["items"], f"{key}[]")


@pytest.mark.parametrize("name", schemas.SCHEMA_NAMES)
def test_every_number_in_the_schemas_has_a_unit_and_a_bound(name):
    found = list(_numbers(schemas.load(name)))
    assert len(found) >= 10
    for key, schema in found:
        assert re.search(r"\[[^\]]+\]", schema.get("description", "")), f"{name}: {key} has no [unit]"
        assert (
            {"minimum", "exclusiveMinimum"} & set(schema)
            or "enum" in schema
            or key.endswith(("velocity[]", "force[]"))
        ), f"{name}: {key} has no lower bound"


def test_the_vehicle_schemas_units_are_the_parameter_units():
    defs = schemas.load("vehicle")["$defs"]
    for name in PARAMETER_NAMES:
        assert defs[name]["description"].endswith(f"[{PARAMETER_UNITS[name]}]")


# a section whose absence is its default: without `fleet` the config is one study (qvm.stages.fleet), and
# a default filled in would put a fleet key into every study's resolved config and manifest
ABSENT_MEANS_OFF = {"fleet", "roads"}
# the road keys of one road type only (qvm.road.ROAD_KEYS): a default filled in would be a key of
# another type on every other road; absent, the type's own default applies (qvm.road.road_from_config)
ONE_TYPE_ROAD_KEYS = {key for keys in ROAD_KEYS.values() for key in keys} - {"length", "bumps"}


def test_every_config_key_but_study_and_vehicle_has_a_type_a_description_and_a_default():
    schema = schemas.load("config")
    assert schema["required"] == ["study", "vehicle"]
    for key, sub in schema["properties"].items():
        assert "type" in sub and sub.get("description"), key
        assert ("default" in sub) == (key not in schema["required"] and key not in ABSENT_MEANS_OFF), key
        for inner, leaf in sub.get("properties", {}).items():
            alternatives = leaf.get("oneOf", [])
            typed = "type" in leaf or (bool(alternatives) and all("type" in one for one in alternatives))
            assert typed and leaf.get("description"), f"{key}.{inner}"  # a type, or a type per alternative
            # a key the section requires has no default; every other one has
            required = inner in sub.get("required", []) or (key == "road" and inner in ONE_TYPE_ROAD_KEYS)
            assert ("default" in leaf) != required, f"{key}.{inner}"


def test_a_mapping_is_not_modified_by_validation():
    data = {"name": "x", "parameters": dict(TABLE1)}
    spec = vehicle_from_mapping(data)
    assert data == {"name": "x", "parameters": TABLE1}  # the schema's defaults went into a copy
    assert spec.source == "" and spec.ranges == {} and spec.suspension.is_linear


def _with_stroke(stroke, suspension=None):
    from qvm.vehicle.parameters import vehicle_from_mapping

    data = {"name": "x", "parameters": {"k_s": 55227, "c_d": 5230, "k_t": 201441, "m_s": 295, "m_u": 39}}
    data["stroke"] = stroke
    if suspension is not None:
        data["suspension"] = suspension
    return vehicle_from_mapping(data, where="v.yaml")


def test_stroke_splits_into_compression_to_the_bump_stop_and_extension():
    from qvm.vehicle.parameters import Stroke

    assert _with_stroke({"total": 0.16, "bump_stop_gap": 0.06}).stroke == Stroke(0.06, 0.10)
    assert _with_stroke({"total": 0.16}).stroke == Stroke(0.08, 0.08)  # mid-stroke without a gap
    stop = {"bump_stop": {"gap": 0.05, "stiffness": 2e5}}
    assert _with_stroke({"total": 0.16}, stop).stroke == Stroke(0.05, 0.11)  # the bump stop's gap
    assert _with_stroke(None).stroke is None
    used = Stroke(0.06, 0.10).used([0.03, 0.09], [0.05, 0.02])
    np.testing.assert_allclose(used, [0.5, 1.5])


@pytest.mark.parametrize(
    ("stroke", "message"),
    [
        (
            {"total": 0.16, "bump_stop_gap": 0.2},
            "'stroke.bump_stop_gap' = 0.2 m must be less than 'stroke.total' = 0.16 m",
        ),
        ({"total": -0.1}, "'stroke.total' must be > 0"),
        ({"total": float("inf")}, "'stroke.total' must be finite"),
        ({"total": 0.16, "bump_stop_gap": float("nan")}, "'stroke.bump_stop_gap' must be finite"),
        ({"bump_stop_gap": 0.05}, "'stroke' is missing ['total']"),
    ],
)
def test_stroke_must_be_positive_finite_and_the_gap_below_the_total(stroke, message):
    from qvm.vehicle.parameters import VehicleFileError

    with pytest.raises(VehicleFileError) as info:
        _with_stroke(stroke)
    assert str(info.value).startswith("v.yaml: ") and message in str(info.value)
