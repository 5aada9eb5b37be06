"""Fuzzing the override space: any name and value builds a scenario or raises a one-line error.

No simulation runs: building the scenario (validation, conversion, cross-field rules) is what
is fuzzed. The examples are derandomized, so every run of the suite tries the same ones.
"""

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import ttbis_core as tt
from ttbis_core.cases import CASES, describe
from ttbis_core.errors import UnusualValueWarning
from ttbis_core.params import flatten

BASES = {case: tt.load_case(case) for case in sorted(CASES)}
NAMES = sorted({(case, name) for case, sc in BASES.items() for name in tt.override_names(sc)})
PLAIN = (bool, int, float, str, type(None))

FUZZ = settings(
    max_examples=400,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(),
    st.integers(min_value=-(10**400), max_value=10**400),
    st.sampled_from([0, 1, -1, 0.5, 1e-300, 1e300, 2**63, 2**63 - 1, -0.0, math.pi]),
)
numpy_scalars = st.one_of(
    st.integers(-(2**63), 2**63 - 1).map(np.int64),
    st.integers(0, 255).map(np.uint8),
    st.floats(width=32, allow_nan=True, allow_infinity=True).map(np.float32),
    st.floats(allow_nan=True, allow_infinity=True).map(np.float64),
    st.booleans().map(np.bool_),
    st.sampled_from(["rk4", "newmark", "mass", "constant"]).map(np.str_),
)
scalars = st.one_of(
    numbers,
    numpy_scalars,
    st.booleans(),
    st.none(),
    st.text(max_size=20),
    st.sampled_from(["rk4", "newmark", "constant", "mass", "rayleigh", "true", "50", "\n"]),
)
values = st.one_of(scalars, st.lists(scalars, max_size=3), st.tuples(scalars, scalars))


def _check_built(sc):
    """A built scenario holds plain Python values, hashes and has a stable hash."""
    for name, value in flatten(sc).items():
        assert type(value) in PLAIN, (name, type(value))
    hash(sc)
    assert len(tt.scenario_hash(sc)) == 16


def _try(build):
    """Build; a refusal must be a TTBISError with a one-line, non-empty message."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnusualValueWarning)
        try:
            sc = build()
        except tt.TTBISError as exc:
            message = str(exc)
            assert message and "\n" not in message, message
            event(f"refused: {type(exc).__name__}")
            return None
    _check_built(sc)
    event("built")
    return sc


@FUZZ
@given(target=st.sampled_from(NAMES), value=values)
def test_any_value_builds_or_raises_one_line(target, value):
    case, name = target
    _try(lambda: tt.with_overrides(BASES[case], {name: value}))


CURRENT = {(case, row["name"]): row["value"] for case, sc in BASES.items() for row in describe(sc)}


def _current(case, name):
    """The value an override name has in the case as shipped (the right girder's for both)."""
    value = CURRENT[(case, name)]
    return value["right"] if isinstance(value, dict) else value


@FUZZ
@given(
    target=st.sampled_from(NAMES),
    factor=st.one_of(st.sampled_from([0.0, 0.5, 1.0, 2.0, 10.0, -1.0, 1e6]), st.floats(-100, 100)),
    kind=st.sampled_from([float, int, np.float32, np.int64, str]),
)
def test_scaled_shipped_values(target, factor, kind):
    case, name = target
    current = _current(case, name)
    if isinstance(current, bool | str):
        value = kind(not current) if kind is not str else str(current)
    else:
        scaled = current * factor
        value = kind(scaled) if kind is not int and kind is not np.int64 else kind(round(scaled))
    _try(lambda: tt.with_overrides(BASES[case], {name: value}))


@FUZZ
@given(
    case=st.sampled_from(sorted(CASES)),
    pairs=st.lists(
        st.tuples(st.one_of(st.sampled_from([n for _, n in NAMES]), st.text(max_size=12)), values),
        max_size=4,
    ),
    form=st.sampled_from([dict, list, tuple]),
)
def test_several_overrides_in_any_form(case, pairs, form):
    overrides = dict(pairs) if form is dict else form(pairs)
    _try(lambda: tt.load_case(case, overrides))


@settings(FUZZ, max_examples=100)
@given(overrides=st.one_of(scalars, st.lists(scalars, max_size=3), st.sets(st.integers())))
def test_overrides_that_are_no_mapping_give_a_parameter_error(overrides):
    if overrides is None or (isinstance(overrides, list) and not overrides):
        return  # nothing to override: the scenario as it is
    with pytest.raises(tt.ParameterError) as info:
        tt.with_overrides(BASES["paper"], overrides)
    assert "\n" not in str(info.value)
