import numpy as np
import pytest

from tasktune.errors import ParameterError
from tasktune.spec.params import Parameter, ParameterSpace


def space():
    return ParameterSpace([Parameter("a", 0.0, -1.0, 1.0, 0.1), Parameter("b", 0.5, 0.0, 2.0, 0.2)])


def test_dict_vector_round_trip_keeps_order():
    s = space()
    v = s.to_vector({"b": 1.5, "a": -0.25})
    assert v.tolist() == [-0.25, 1.5]
    assert s.to_dict(v) == {"a": -0.25, "b": 1.5}
    assert s.delta_max.tolist() == [0.1, 0.2]


def test_user_value_out_of_bounds_is_an_error_naming_it():
    with pytest.raises(ParameterError, match=r"--set: b=3 is outside its bounds \[0, 2\]"):
        space().check({"b": 3.0}, where="--set")


def test_unknown_and_missing_names_are_errors():
    with pytest.raises(ParameterError, match="unknown parameter 'c'"):
        space().check({"c": 0.0})
    with pytest.raises(ParameterError, match="missing parameter values: b"):
        space().to_vector({"a": 0.0})


def test_optimizer_proposals_are_clipped_and_reported():
    clipped, names = space().clip(np.array([1.5, 1.0]))
    assert clipped.tolist() == [1.0, 1.0]
    assert names == ["a"]


def test_parameter_rejects_default_outside_bounds():
    with pytest.raises(ParameterError, match="default 2 is outside its bounds"):
        Parameter("x", 2.0, 0.0, 1.0, 0.1)
