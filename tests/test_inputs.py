"""What a user may hand in: NumPy scalars, overrides in several forms, case files by path."""

import dataclasses
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import ttbis_core as tt
from ttbis_core.cases import DATA_DIR, describe, provenance
from ttbis_core.params import flatten


# --------------------------------------------------------------------------- NumPy scalars
def test_numpy_scalars_are_accepted_as_python_values(paper):
    sc = tt.with_overrides(
        paper,
        {
            "speed": np.int64(50),
            "cars": np.int64(2),
            "modes": np.uint8(6),
            "bridge.EI": np.float32(3e10),
            "track.kp": np.float64(1.5e8),
            "with_track": np.bool_(False),
            "method": np.str_("newmark"),
        },
    )
    assert sc.speed == 50.0 and type(sc.speed) is float
    assert sc.vehicle.cars == 2 and type(sc.vehicle.cars) is int
    assert sc.bridge.modes == 6 and type(sc.bridge.modes) is int
    assert sc.bridge.right.EI == pytest.approx(3e10, rel=1e-7) and type(sc.bridge.left.EI) is float
    assert sc.with_track is False and sc.method == "newmark" and type(sc.method) is str
    plain = tt.with_overrides(
        paper,
        {
            "speed": 50,
            "cars": 2,
            "modes": 6,
            "bridge.EI": float(np.float32(3e10)),
            "track.kp": 1.5e8,
            "with_track": False,
            "method": "newmark",
        },
    )
    assert sc == plain and tt.scenario_hash(sc) == tt.scenario_hash(plain)


def test_numpy_scalars_through_replace(paper):
    sc = dataclasses.replace(paper, speed=np.float32(20.0), gravity=np.bool_(True))
    assert type(sc.speed) is float and sc.gravity is True
    beam = dataclasses.replace(paper.bridge.right, damping=np.float64(0.02))
    assert type(beam.damping) is float


@pytest.mark.parametrize(
    ("name", "value", "expected"),
    [
        ("speed", True, "must be a number"),
        ("speed", np.bool_(True), "must be a number"),
        ("cars", np.bool_(False), "must be a number"),
        ("with_track", 1, "true or false"),
        ("with_track", np.int64(1), "true or false"),
        ("with_track", np.float64(0.0), "true or false"),
        ("modes", np.float64(2.5), "must be an integer"),
        ("method", np.int64(4), "not allowed"),
        ("speed", np.float32("nan"), "finite"),
    ],
)
def test_bool_for_number_and_number_for_bool_stay_refused(paper, name, value, expected):
    with pytest.raises(tt.ParameterError, match=expected):
        tt.with_overrides(paper, {name: value})


@pytest.mark.parametrize(
    ("name", "value", "expected"),
    [
        ("modes", math.inf, "out of range"),
        ("modes", math.nan, "out of range"),
        ("cars", 2**63, "too large"),
        ("modes", 1e300, "too large"),
        ("speed", 10**400, "out of range"),
        ("seed", -1, "out of range"),
    ],
)
def test_extreme_numbers_give_a_parameter_error(paper, name, value, expected):
    # inf and nan for an integer used to raise OverflowError and ValueError
    with pytest.raises(tt.ParameterError, match=expected) as info:
        tt.with_overrides(paper, {name: value})
    assert "\n" not in str(info.value) and len(str(info.value)) < 300


# --------------------------------------------------------------------------- forms of overrides
class _MappingLike:
    """Only ``keys`` and ``__getitem__``, like many configuration objects."""

    def __init__(self, data):
        self._data = dict(data)

    def keys(self):
        return self._data.keys()

    def __getitem__(self, key):
        return self._data[key]


OVERRIDES = {"speed": 50.0, "cars": 2}


@pytest.mark.parametrize(
    "given",
    [
        list(OVERRIDES.items()),
        tuple(OVERRIDES.items()),
        [list(pair) for pair in OVERRIDES.items()],
        _MappingLike(OVERRIDES),
        None,
    ],
    ids=["list", "tuple", "list-of-lists", "mapping-like", "none"],
)
def test_overrides_as_pairs_or_mapping_like(paper, given):
    expected = paper if given is None else tt.with_overrides(paper, OVERRIDES)
    assert tt.with_overrides(paper, given) == expected
    assert tt.load_case("paper", given) == expected


@pytest.mark.parametrize(
    ("given", "expected"),
    [
        (5, "mapping"),
        ("speed=50", "mapping"),
        ({"speed", "cars"}, "mapping"),
        ([("speed",)], "(name, value) pair"),
        ([("speed", 1.0, 2.0)], "(name, value) pair"),
        (["speed"], "(name, value) pair"),
        ({1: 2.0}, "names must be strings"),
    ],
)
def test_other_overrides_give_one_line_parameter_errors(paper, given, expected):
    # these used to end in an AttributeError traceback
    with pytest.raises(tt.ParameterError) as info:
        tt.with_overrides(paper, given)
    assert expected in str(info.value) and "\n" not in str(info.value)


def test_a_name_given_twice_in_pairs_is_refused(paper):
    with pytest.raises(tt.ParameterError) as info:
        tt.with_overrides(paper, [("speed", 50.0), ("speed", 60.0)])
    assert "speed is given twice (50.0 and 60.0)" in str(info.value)


def test_parts_a_case_lacks_have_no_override_names():
    biggs = tt.load_case("biggs")
    names = tt.override_names(biggs)
    assert not {"track", "contact", "irregularity", "seed"} & set(names)
    for name in names:
        assert name in {row["name"] for row in describe(biggs)}


# --------------------------------------------------------------------------- case files by path
MY_CASE = """\
title = "A user's bridge"
method = "rk4"
gravity = true
with_track = true
speed = { value = 60.0, unit = "m/s", source = "reconstructed: my study" }
duration = { value = 2.0, unit = "s", source = "reconstructed: my study" }
dt = { value = 2.5e-4, unit = "s", source = "reconstructed: my study" }
output_every = { value = 4, unit = "-", source = "reconstructed: my study" }

bridge = { file = "my_span.toml" }
track = { file = "track.toml" }
vehicle = { file = "train.toml" }
contact = { file = "contact.toml" }
irregularity = { file = "irregularity.toml" }
"""

MY_SPAN = """\
kind = "two-beams"
length = { value = 24.0, unit = "m", source = "reconstructed: my drawing" }
modes = { value = 6, unit = "-", source = "reconstructed: my choice" }

[right]
EI = { value = 1.2e10, unit = "N m^2", source = "reconstructed: my drawing" }
mu = { value = 8.0e3, unit = "kg/m", source = "reconstructed: my drawing" }
damping = { value = 0.02, unit = "-", source = "reconstructed: my guess" }

[left]
EI = { value = 1.2e10, unit = "N m^2", source = "reconstructed: my drawing" }
mu = { value = 8.0e3, unit = "kg/m", source = "reconstructed: my drawing" }
damping = { value = 0.02, unit = "-", source = "reconstructed: my guess" }
"""

MY_CONTACT = """\
hertz_G = { value = 4.57e-8, unit = "m/N^(2/3)", source = "published: Zhai" }
wheel_radius = { value = 0.46, unit = "m", source = "reconstructed: my wheels" }
stiffness = { value = 0.0, unit = "N/m", source = "reconstructed: Hertz" }
lateral_stiffness = { value = 2.0e7, unit = "N/m", source = "reconstructed: mine" }
"""


@pytest.fixture
def my_case(tmp_path, monkeypatch):
    """A case file in its own folder, referencing its own span and contact and built-in files."""
    folder = tmp_path / "project"
    folder.mkdir()
    (folder / "my_bridge.toml").write_text(MY_CASE, encoding="utf-8")
    (folder / "my_span.toml").write_text(MY_SPAN, encoding="utf-8")
    (folder / "contact.toml").write_text(MY_CONTACT, encoding="utf-8")  # shadows the built-in
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    return folder / "my_bridge.toml"


def test_case_file_by_path_from_another_directory(my_case):
    paper = tt.load_case("paper")
    for name in (str(my_case), my_case, os.path.relpath(my_case)):
        sc = tt.load_case(name, {"speed": 70.0})
        assert sc.case == "my_bridge"  # no case key: named after the file
        assert sc.speed == 70.0 and sc.bridge.length == 24.0 and sc.bridge.modes == 6
        assert sc.vehicle == paper.vehicle and sc.track == paper.track  # built-in files
        assert sc.contact.lateral_stiffness == 2.0e7  # the file next to it comes first
        assert sc.bridge.right.damping_model == "constant"  # an optional field: its default


def test_case_file_provenance_reads_local_and_built_in_files(my_case):
    sources = provenance(my_case)
    assert sources["bridge.length"] == "reconstructed: my drawing"
    assert sources["contact.lateral_stiffness"] == "reconstructed: mine"
    assert sources["vehicle.car.body.mass"] == "published: Wu & Yang 2003"
    assert sources["speed"] == "reconstructed: my study"
    assert "bridge.right.rayleigh_f1" not in sources  # left to its default
    rows = {row["name"]: row for row in describe(tt.load_case(my_case), sources)}
    assert rows["bridge.right.rayleigh_f1"]["source"] == "default"
    assert rows["car.body.mass"]["source"] == "published: Wu & Yang 2003"


def test_missing_reference_names_the_file_and_where_it_was_looked_for(my_case):
    text = my_case.read_text(encoding="utf-8").replace("train.toml", "my_train.toml")
    my_case.write_text(text, encoding="utf-8")
    with pytest.raises(tt.ParameterError) as info:
        tt.load_case(my_case)
    message = str(info.value)
    assert "'my_train.toml'" in message and str(my_case.parent) in message
    assert str(DATA_DIR) in message and "\n" not in message


def test_a_bare_file_name_of_the_data_directory_is_found(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert tt.load_case("yang_wu.toml") == tt.load_case("yang-wu")


def test_unknown_case_names_cases_and_files():
    with pytest.raises(tt.ParameterError) as info:
        tt.load_case(42)
    assert "paper" in str(info.value) and ".toml" in str(info.value)


def test_data_directory_from_the_environment(tmp_path):
    for path in DATA_DIR.glob("*.toml"):
        text = path.read_text(encoding="utf-8")
        if path.name == "bridge.toml":
            text = text.replace("length = { value = 50.0", "length = { value = 42.0")
        (tmp_path / path.name).write_text(text, encoding="utf-8")
    code = textwrap.dedent(
        """
        import ttbis_core as tt
        print(tt.load_case("paper").bridge.length)
        """
    )
    env = {**os.environ, "TTBIS_DATA": str(tmp_path)}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "42.0"


def test_flatten_of_a_user_case_has_plain_values(my_case):
    for value in flatten(tt.load_case(my_case)).values():
        assert type(value) in (bool, int, float, str)
