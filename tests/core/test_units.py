import astropy.units as u
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pyltpda.errors import UnitsError
from pyltpda.units import format_unit, parse_unit


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("m s^-2 Hz^-1/2", u.m / u.s**2 / u.Hz**0.5),
        ("m^2 Hz^-1", u.m**2 / u.Hz),
        ("", u.dimensionless_unscaled),
        ("V", u.V),
        ("m/s", u.m / u.s),
        ("N m", u.N * u.m),
        ("Hz^(-1/2)", u.Hz**-0.5),
        ("kg s^-2", u.kg / u.s**2),
        ("rad", u.rad),
        ("m s^-2 Hz^-0.5", u.m / u.s**2 / u.Hz**0.5),
    ],
)
def test_parse_ltpda_and_astropy_spellings(text, expected):
    assert parse_unit(text) == expected


@pytest.mark.parametrize("text", ["m s^-2 Hz^-1/2", "m^2 Hz^-1", "V", "N m", "kg s^-2", "rad s^-1", "ct"])
def test_format_round_trip(text):
    unit = parse_unit(text)
    assert parse_unit(format_unit(unit)) == unit


def test_format_examples():
    assert format_unit(u.m * u.m) == "m^2"
    assert format_unit(u.m / u.s**2) == "m s^-2"
    assert format_unit(u.dimensionless_unscaled) == ""


def test_unknown_unit_names_the_string():
    with pytest.raises(UnitsError, match="furlong_per_fortnight"):
        parse_unit("furlong_per_fortnight")


def test_units_error_is_astropy_and_value_error():
    with pytest.raises(u.UnitsError):
        parse_unit("notaunit^2")
    with pytest.raises(ValueError):
        parse_unit("notaunit^2")


def test_non_string_rejected():
    with pytest.raises(UnitsError, match="42"):
        parse_unit(42)


_BASES = [u.m, u.s, u.kg, u.Hz, u.V, u.N, u.rad]


@given(st.lists(st.tuples(st.sampled_from(_BASES), st.sampled_from([-2, -1, -0.5, 0.5, 1, 2, 3])),
                min_size=1, max_size=4))
def test_property_format_parse_round_trip(factors):
    unit = u.dimensionless_unscaled
    for base, power in factors:
        unit = unit * base**power
    assert parse_unit(format_unit(unit)) == unit
