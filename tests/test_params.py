"""ParamSpec: typing, ranges, choices, one-line errors."""
import pytest

from pwc_msgs_py.params import ParamSpec, ParameterError, validate_all, datum_specs


def test_float_accepts_int_and_checks_range():
    s = ParamSpec('leash_distance', 30.0, 'gap setpoint', 'm', min=5.0, max=200.0)
    assert s.coerce(30) == 30.0 and isinstance(s.coerce(30), float)
    with pytest.raises(ParameterError) as e:
        s.coerce(500.0)
    msg = str(e.value)
    assert "leash_distance" in msg and 'maximum 200.0' in msg and '\n' not in msg
    with pytest.raises(ParameterError, match='expected a number'):
        s.coerce('thirty')
    with pytest.raises(ParameterError, match='finite'):
        s.coerce(float('nan'))


def test_bool_is_not_a_number():
    s = ParamSpec('rate', 20.0, 'rate', 'Hz', min=1.0, max=100.0)
    with pytest.raises(ParameterError):
        s.coerce(True)
    b = ParamSpec('autostart', False, 'engage at start')
    with pytest.raises(ParameterError):
        b.coerce(1)


def test_choices():
    s = ParamSpec('waves.model', 'none', 'wave model', choices=('none', 'pulse', 'irregular'))
    assert s.coerce('pulse') == 'pulse'
    with pytest.raises(ParameterError, match="'swell' is not one of"):
        s.coerce('swell')


def test_arrays_and_length():
    s = ParamSpec('initial_pose', [0.0, 0.0, 0.0], 'x y yaw', length=3)
    assert s.coerce([1, 2, 3]) == [1.0, 2.0, 3.0]
    with pytest.raises(ParameterError, match='expected 3 elements'):
        s.coerce([1.0, 2.0])
    w = ParamSpec('waypoints', [], 'flat list', kind='float_array', check=lambda v: None if len(v) % 2 == 0 else 'odd')
    assert w.coerce([]) == []
    with pytest.raises(ParameterError, match='odd'):
        w.coerce([1.0, 2.0, 3.0])


def test_bad_default_is_a_spec_bug():
    with pytest.raises(ParameterError):
        ParamSpec('x', 5.0, 'x', min=0.0, max=1.0)


def test_validate_all_fills_defaults():
    specs = datum_specs()
    v = validate_all(specs, {'datum_lat': 10})
    assert v == {'datum_lat': 10.0, 'datum_lon': 11.6}
